"""``exogen study``: run the cross-validation and cross-task study from one config."""

from __future__ import annotations

from pathlib import Path

import typer

from exogen.cli.common import (
    ALGORITHMS_FLAG,
    DATASET_FLAG,
    N_JOBS_FLAG,
    PARTICIPANTS_FLAG,
    TASKS_FLAG,
    console,
    err_console,
    study_overrides,
    user_errors,
)


@user_errors
def study(
    config: Path | None = typer.Option(
        None, "--config", "-c", help="Study config file (YAML or TOML); see docs/study.md."
    ),
    out: Path | None = typer.Option(None, "--out", "-o", help="Output directory."),
    preset: str | None = typer.Option(None, "--preset", help="paper (default) or full."),
    dataset: str | None = DATASET_FLAG,
    algorithms: str | None = ALGORITHMS_FLAG,
    participants: str | None = PARTICIPANTS_FLAG,
    tasks: str | None = TASKS_FLAG,
    n_jobs: int | None = N_JOBS_FLAG,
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
