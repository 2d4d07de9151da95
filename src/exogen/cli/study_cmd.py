"""``exogen study``: run the cross-validation and cross-task study from one config."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from exogen.cli.common import console, err_console, user_errors


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [part.strip() for part in text.split(",") if part.strip()]


@user_errors
def study(
    config: Path | None = typer.Option(
        None, "--config", "-c", help="Study config file (YAML or TOML); see docs/study.md."
    ),
    out: Path | None = typer.Option(None, "--out", "-o", help="Output directory."),
    preset: str | None = typer.Option(None, "--preset", help="paper (default) or full."),
    dataset: str | None = typer.Option(None, "--dataset", "-d", help="Dataset name."),
    algorithms: str | None = typer.Option(
        None, "--algorithms", "-a", help="Comma-separated algorithms (default: all available)."
    ),
    participants: str | None = typer.Option(
        None, "--participants", "-p", help="Comma-separated participants (default: all)."
    ),
    tasks: str | None = typer.Option(
        None, "--tasks", "-t", help="Comma-separated task codes (default: all)."
    ),
    n_jobs: int | None = typer.Option(None, "--n-jobs", "-j", help="Parallel workers (-1: all)."),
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
    from exogen.evaluation.config import build_config, load_config
    from exogen.evaluation.runner import print_summary, run_study

    overrides: dict[str, Any] = {
        "out": out,
        "preset": preset,
        "algorithms": _names(algorithms),
        "tasks": _names(tasks),
        "n_jobs": n_jobs,
        "seed": seed,
        "unit_store": unit_store,
    }
    if dataset is not None:
        overrides["dataset"] = {"name": dataset}
    if participants is not None:
        overrides["participants"] = _names(participants)
    if csv:
        overrides["csv"] = True
    overrides = {key: value for key, value in overrides.items() if value is not None}
    source = "command line"
    if config is not None:
        resolved = load_config(config, overrides)
    else:
        resolved = build_config(overrides, source=source)
    outcome = run_study(resolved, console=err_console, show_progress=progress)
    print_summary(outcome.summary, console)
    if report:
        from exogen.report import build_report

        console.print(f"Report: {build_report(outcome.out)}", highlight=False, soft_wrap=True)
