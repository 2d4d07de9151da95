"""``exogen study``: run the cross-validation and cross-task study from one config."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from exogen.cli import common as flags
from exogen.cli.common import console, err_console, study_overrides, user_errors
from exogen.cli.progress import ProgressBars


@user_errors
def study(
    config: Path | None = typer.Option(
        None, "--config", "-c", help="Study config file (YAML or TOML); see docs/study.md."
    ),
    out: Path | None = typer.Option(None, "--out", "-o", help="Output directory."),
    preset: str | None = typer.Option(None, "--preset", help="paper (default), full or forecast."),
    dataset: str | None = flags.DATASET_FLAG,
    algorithms: str | None = flags.ALGORITHMS_FLAG,
    participants: str | None = flags.PARTICIPANTS_FLAG,
    tasks: str | None = flags.TASKS_FLAG,
    n_jobs: int | None = flags.N_JOBS_FLAG,
    seed: int | None = typer.Option(None, "--seed", help="Seed of every random choice."),
    unit_store: Path | None = typer.Option(
        None, "--unit-store", help="Directory of finished units (default OUT/units)."
    ),
    csv: bool = typer.Option(False, "--csv", help="Also write OUT/results.csv."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar."),
    report: bool = typer.Option(
        False, "--report", help="Also write the report (OUT/report/index.html, report.md)."
    ),
) -> None:
    """Run the study (default: preset paper on the PeARL data, all available algorithms).

    A study that was interrupted resumes where it stopped when run again."""
    from exogen.evaluation.config import (
        build_config,
        build_run_options,
        load_config,
        load_run_options,
    )
    from exogen.experiments.study import run_study

    overrides = study_overrides(
        dataset=dataset,
        algorithms=algorithms,
        participants=participants,
        tasks=tasks,
        out=out,
        preset=preset,
        n_jobs=n_jobs,
        seed=seed,
        unit_store=unit_store,
        csv=True if csv else None,
    )
    if config is not None:
        resolved, options = load_config(config, overrides), load_run_options(config, overrides)
    else:
        resolved = build_config(overrides, source="command line")
        options = build_run_options(overrides, source="command line")
    with ProgressBars(err_console, progress) as bars:
        outcome = run_study(resolved, options, progress=bars)
    print_summary(outcome.summary)
    if report:
        from exogen.report import build_report

        console.print(f"Report: {build_report(outcome.out)}", highlight=False, soft_wrap=True)


def print_summary(summary: Mapping[str, Any]) -> None:
    """The summary table and the notes that say how to read it."""
    from exogen.analysis.summary import SUMMARY_HEADERS, summary_cells, summary_lines

    table = Table(title="exogen study")
    for key, header in SUMMARY_HEADERS:
        table.add_column(header, justify="left" if key == "algorithm" else "right")
    for row in summary["algorithms"]:
        table.add_row(*summary_cells(row))
    console.print(table)
    for line in summary_lines(summary):
        console.print(line, highlight=False, markup=False, soft_wrap=True)
