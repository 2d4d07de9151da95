"""``exogen study``: run the cross-validation and cross-task study from one config."""

from __future__ import annotations

import shlex
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from exogen.cli import common as flags
from exogen.cli import field_flags
from exogen.cli.common import (
    EXIT_CHECK_FAILED,
    command,
    console,
    err_console,
    print_json,
    study_overrides,
)
from exogen.cli.progress import NO_PROGRESS_FLAG, ProgressBars, announce

CONFIG_FLAG = typer.Option(
    None,
    "--config",
    "-c",
    metavar="FILE",
    help="Study config file (YAML or TOML); see docs/study.md.",
)
UNIT_STORE_FLAG = typer.Option(
    None, "--unit-store", metavar="DIR", help="Directory of finished units (default OUT/units)."
)
VERIFY_UNITS_FLAG = typer.Option(
    False,
    "--verify-units",
    help="Only check the unit store: one line per bad unit file; exit 4 if any, else 0.",
)


@command(resumable=True)
def study(
    config: Path | None = CONFIG_FLAG,
    out: str | None = typer.Option(None, "--out", "-o", metavar="PATH", help="Output directory."),
    preset: str | None = typer.Option(
        None, "--preset", metavar=flags.PRESETS, help="The preset (default paper)."
    ),
    dataset: str | None = flags.DATASET_FLAG,
    data: Path | None = flags.DATA_FLAG,
    algorithms: list[str] | None = flags.ALGORITHMS_FLAG,
    participants: list[str] | None = flags.PARTICIPANTS_FLAG,
    tasks: list[str] | None = flags.TASKS_FLAG,
    n_jobs: int | None = flags.N_JOBS_FLAG,
    history: int | None = field_flags.HISTORY_FLAG,
    horizons: list[str] | None = field_flags.HORIZONS_FLAG,
    references: list[str] | None = field_flags.REFERENCES_FLAG,
    training: str | None = field_flags.TRAINING_FLAG,
    backend: str | None = field_flags.BACKEND_FLAG,
    seed: int | None = typer.Option(
        None, "--seed", metavar="N", help="Seed of every random choice."
    ),
    unit_store: Path | None = UNIT_STORE_FLAG,
    csv: bool = typer.Option(False, "--csv", help="Also write OUT/results.csv."),
    no_progress: bool = NO_PROGRESS_FLAG,
    report: bool = typer.Option(
        False, "--report", help="Also write the report (OUT/report/index.html, report.md)."
    ),
    as_json: bool = typer.Option(
        False, "--json", help="Print the summary (OUT/summary.json) as JSON, not as a table."
    ),
    force: bool = typer.Option(False, "--force", help="Replace a study of another config in OUT."),
    verify_units: bool = VERIFY_UNITS_FLAG,
) -> None:
    """Run the study (default: preset paper on the PeARL data, all available algorithms).

    A study that was interrupted resumes where it stopped when run again."""
    started = time.perf_counter()
    announce("study")
    overrides = study_overrides(
        dataset=dataset,
        data=data,
        algorithms=algorithms,
        participants=participants,
        tasks=tasks,
        out=out,
        preset=preset,
        n_jobs=n_jobs,
        seed=seed,
        unit_store=unit_store,
        csv=True if csv else None,
        force=True if force else None,
        **field_flags.field_overrides(history, horizons, references, training, backend),
    )
    resolved, options = _study_config(config, overrides)
    if verify_units:
        raise typer.Exit(verify_store(options.unit_store_dir(resolved)))
    summary, folder = _run_or_reuse(resolved, options, started, no_progress)
    _print_outcome(summary, folder, as_json=as_json, report=report)


def _run_or_reuse(
    config: Any, options: Any, started: float, no_progress: bool
) -> tuple[dict[str, Any], Path]:
    """The main job's summary and folder: the folder's own when it holds this job
    finished (``exogen.experiments.finished_job``: the same key, every output intact),
    else from running it, after which the folder records it finished."""
    from exogen.datasets import resolve_dataset
    from exogen.experiments import finished_job

    source = resolve_dataset(config.dataset.name, config.dataset.params)
    key = finished_job.job_key(config, options, source)
    out = options.output_dir(config)
    summary = finished_job.finished_summary(out, key)
    if summary is not None:
        err_console.print(
            f"Finished already: {out} holds this job's outputs for this config, data and "
            f"code ({finished_job.RECORD}); nothing recomputed",
            highlight=False,
            soft_wrap=True,
        )
        return finished_job.as_rerun(summary, time.perf_counter() - started), out
    from exogen.experiments.unseen_answer import run_main_job

    with ProgressBars(err_console, not no_progress) as bars:
        outcome = run_main_job(config, options, dataset=source, progress=bars)
    finished_job.record_finished(outcome.out, key)
    return dict(outcome.summary), outcome.out


def _study_config(config: Path | None, overrides: dict[str, Any]) -> tuple[Any, Any]:
    """The study config and run options: from the file (flags winning), else the flags."""
    from exogen.config.study import (
        build_config,
        build_run_options,
        load_config,
        load_run_options,
    )

    if config is not None:
        return load_config(config, overrides), load_run_options(config, overrides)
    return (
        build_config(overrides, source="command line"),
        build_run_options(overrides, source="command line"),
    )


def _print_outcome(summary: Mapping[str, Any], out: Path, *, as_json: bool, report: bool) -> None:
    """The summary as a table or JSON; the report's path (on stderr beside JSON, so that
    stdout holds the JSON alone)."""
    if as_json:
        print_json(summary)
    else:
        print_summary(summary)
    if report:
        from exogen.report import build_report

        where = err_console if as_json else console
        where.print(f"Report: {build_report(out)}", highlight=False, soft_wrap=True)
    else:
        print_report_hint(out, err_console if as_json else console)


def print_report_hint(out: Path, where: Console) -> None:
    """The one command that turns the study into its report, and the page it writes: the
    table above does not say how to read its numbers; the report does."""
    from exogen.layout import StudyDir

    index = StudyDir(out).report / "index.html"
    where.print(
        f"Next: exogen report {shlex.quote(str(out))}   then open {index}",
        highlight=False,
        markup=False,
        soft_wrap=True,
    )


def verify_store(directory: Path) -> int:
    """Print one line per unit file of the store that fails verification; the exit status
    (0 if none, else that of a failed check)."""
    from exogen.store.unit_store import UnitStore

    bad = UnitStore(directory).verify()
    for rejected in bad:
        console.print(f"{rejected.path}: {rejected.reason}", highlight=False, soft_wrap=True)
    console.print(f"{len(bad)} bad unit file(s) in {directory}", highlight=False, soft_wrap=True)
    return EXIT_CHECK_FAILED if bad else 0


def print_summary(summary: Mapping[str, Any]) -> None:
    """The summary table and the notes that say how to read it."""
    from exogen.analysis.summary import (
        SUMMARY_HEADERS,
        headline_lines,
        summary_cells,
        summary_lines,
    )

    table = Table(title="exogen study")
    for key, header in SUMMARY_HEADERS:
        table.add_column(header, justify="left" if key == "algorithm" else "right")
    for row in summary["algorithms"]:
        table.add_row(*summary_cells(row))
    console.print(table)
    for line in [*summary_lines(summary), *headline_lines(summary)]:
        console.print(line, highlight=False, markup=False, soft_wrap=True)
