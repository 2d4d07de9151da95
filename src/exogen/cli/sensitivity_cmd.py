"""``exogen sensitivity``: the study over a grid of evaluation choices (does the published
result hold?), every variant a normal study sharing one unit store."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from exogen.cli import common as flags
from exogen.cli.common import command, console, err_console, study_overrides
from exogen.cli.progress import NO_PROGRESS_FLAG, ProgressBars, announce


@command(resumable=True)
def sensitivity(
    out: Path | None = typer.Option(
        None,
        "--out",
        "-o",
        metavar="PATH",
        help="Output directory: the default variant's study directory.",
    ),
    config: Path | None = typer.Option(
        None,
        "--config",
        "-c",
        metavar="FILE",
        help="Sensitivity config (YAML or TOML: base, grid, restrictions); see "
        "docs/sensitivity.md.",
    ),
    dataset: str | None = flags.DATASET_FLAG,
    data: Path | None = flags.DATA_FLAG,
    algorithms: list[str] | None = flags.ALGORITHMS_FLAG,
    participants: list[str] | None = flags.PARTICIPANTS_FLAG,
    tasks: list[str] | None = flags.TASKS_FLAG,
    n_jobs: int | None = flags.N_JOBS_FLAG,
    no_progress: bool = NO_PROGRESS_FLAG,
) -> None:
    """Run every variant of the grid (default: the choices the paper leaves open, around
    preset paper), then write OUT/sensitivity/ (table, diagnosis). Reruns compute only
    what is missing. Flags override the config's study fields."""
    announce("sensitivity")
    from exogen.config.sensitivity import build_sensitivity_config, load_sensitivity_config
    from exogen.experiments.sensitivity import run_sensitivity

    overrides = study_overrides(
        dataset=dataset,
        data=data,
        algorithms=algorithms,
        participants=participants,
        tasks=tasks,
        out=out,
        n_jobs=n_jobs,
    )
    if config is not None:
        resolved = load_sensitivity_config(config, overrides)
    else:
        resolved = build_sensitivity_config({}, overrides, source="command line")
    for note in resolved.notes:
        err_console.print(f"note: {note}", highlight=False, markup=False, soft_wrap=True)
    with ProgressBars(err_console, not no_progress) as bars:
        outcome = run_sensitivity(resolved, progress=bars)
    print_outcome(outcome)


def print_outcome(outcome: Any) -> None:
    """One line per variant (restricted ones marked *), the closest variant and the unit
    counts; the full table is OUT/sensitivity/sensitivity.csv."""
    console.print(
        "Per variant: algorithms below zero across tasks, best cross-task score, Kendall tau "
        "and mean |difference| (points) against the paper's scores",
        highlight=False,
        markup=False,
        soft_wrap=True,
    )
    for row in outcome.summary.itertuples(index=False):
        mark = ("*" if row.restricted != "none" else "") + (" (default)" if row.default else "")
        console.print(
            f"  {row.variant}{mark}: below 0 {row.below_zero}/{row.algorithms}; best "
            f"{row.best_algorithm} {row.best_cross_task_r2:.1f}%; tau {row.kendall_tau:.2f}; "
            f"mean |diff| {row.mean_abs_difference:.1f}",
            highlight=False,
            markup=False,
            soft_wrap=True,
        )
    restricted = outcome.summary[outcome.summary["restricted"] != "none"]
    for how in dict.fromkeys(restricted["restricted"]):
        console.print(f"* restricted: {how}", highlight=False, markup=False, soft_wrap=True)
    for sentence in outcome.closest:
        console.print(sentence, highlight=False, markup=False, soft_wrap=True)
    units = outcome.record["units"]
    console.print(
        f"Units: {units['computed']} computed, {units['reused']} reused; wall time "
        f"{outcome.record['wall_seconds']:.1f} s; tables in {outcome.out / 'sensitivity'}",
        highlight=False,
        markup=False,
        soft_wrap=True,
    )
