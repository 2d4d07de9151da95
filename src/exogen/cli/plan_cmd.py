"""``exogen plan``: which tasks should a new patient record? Runs the study of every
training subset the budgets need, then the task-subset planner (``docs/plan.md``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from exogen.cli import common as flags
from exogen.cli.common import command, console, err_console, split_ints, study_overrides
from exogen.cli.progress import NO_PROGRESS_FLAG, ProgressBars, announce

OUT_FLAG = typer.Option(
    None,
    "--out",
    "-o",
    metavar="PATH",
    help="Output directory: the study's folder, the plan in OUT/plan.",
)
CONFIG_FLAG = typer.Option(
    None, "--config", "-c", metavar="FILE", help="Plan config (YAML or TOML); see docs/plan.md."
)
ALGORITHMS_FLAG = typer.Option(
    None,
    "--algorithms",
    "-a",
    metavar="NAME,...",
    help="Algorithms, comma-separated or repeated (default: ridge; docs/plan.md).",
)
METRIC_FLAG = typer.Option(
    None,
    "--metric",
    metavar="skill_vs_same_step|r2",
    help="The score a choice maximizes (default skill_vs_same_step).",
)
BUDGET_FLAG = typer.Option(
    None,
    "--budget",
    "-k",
    metavar="N,...",
    help="Numbers of recorded tasks, comma-separated or repeated.",
)
SEARCH_FLAG = typer.Option(
    None,
    "--search",
    metavar="exhaustive|greedy|auto",
    help="How the subsets are searched (default auto).",
)


@command(resumable=True)
def plan(
    out: str | None = OUT_FLAG,
    config: Path | None = CONFIG_FLAG,
    dataset: str | None = flags.DATASET_FLAG,
    algorithms: list[str] | None = ALGORITHMS_FLAG,
    participants: list[str] | None = flags.PARTICIPANTS_FLAG,
    tasks: list[str] | None = flags.TASKS_FLAG,
    n_jobs: int | None = flags.N_JOBS_FLAG,
    metric: str | None = METRIC_FLAG,
    budget: list[str] | None = BUDGET_FLAG,
    search: str | None = SEARCH_FLAG,
    no_progress: bool = NO_PROGRESS_FLAG,
) -> None:
    """For each budget k and algorithm: the k tasks whose recording gives the best score on
    the others, chosen on every participant and on all but one (scored on the held-out
    one). Reruns compute only what is missing. Flags override the config file."""
    announce("plan")
    from exogen.config.files import read_config_file
    from exogen.config.planning import build_plan_config
    from exogen.experiments.planning import run_plan

    overrides = study_overrides(
        dataset=dataset,
        algorithms=algorithms,
        participants=participants,
        tasks=tasks,
        out=out,
        n_jobs=n_jobs,
        metric=metric,
        budget=split_ints(budget, "--budget"),
        search=search,
    )
    raw = read_config_file(config) if config is not None else {}
    source = f"config file {config}" if config is not None else "command line"
    resolved = build_plan_config(raw, overrides, source=source)
    for note in resolved.notes:
        err_console.print(f"note: {note}", highlight=False, markup=False, soft_wrap=True)
    with ProgressBars(err_console, not no_progress) as bars:
        outcome = run_plan(resolved, progress=bars)
    print_plan(outcome)


def print_plan(outcome: Any) -> None:
    """The in-sample and held-out choice per algorithm and budget, then the conclusion."""
    table = outcome.table
    rows = table[table["objective"] == "mean"]
    held = rows[rows["scope"] == "held_out_pooled"].set_index(["algorithm", "budget"])
    for row in rows[rows["scope"] == "pooled"].itertuples():
        line = f"  {row.algorithm} k={row.budget} ({row.search}): {row.chosen} {row.score:.3g}"
        if (row.algorithm, row.budget) in held.index:
            other = held.loc[(row.algorithm, row.budget)]
            line += f"; held out {other['chosen']} {other['score']:.3g}"
        console.print(line, highlight=False, markup=False, soft_wrap=True)
    for sentence in outcome.conclusion:
        console.print(sentence, highlight=False, markup=False, soft_wrap=True)
    console.print(f"Plan in {outcome.folder.path}", highlight=False, markup=False, soft_wrap=True)
