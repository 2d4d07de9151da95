"""``exogen plan``: which tasks should a new patient record?

Runs the study of the plan config with training subsets of the sizes the search needs
(``training: {kind: subsets, sizes: [...]}``; a normal study, sharing its unit store, so
a rerun or another plan computes only what is missing), then the planner analysis
(``exogen.analysis.planner``) on its results table, and writes ``OUT/plan/``
(``exogen.layout.PlanDir``): the plan table as Parquet and CSV, the figure of score
against the number of recorded tasks, and ``plan.json`` last (its presence: complete).
``OUT`` itself is the study's folder, so ``exogen report OUT`` shows the plan beside the
study. Every config value is checked, the budget against the study's tasks included,
before anything is written.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Any

import pandas as pd

from exogen.analysis.plan_summary import plan_conclusion, plan_record
from exogen.analysis.planner import plan_table, search_used
from exogen.atomic import replace_folder_atomically, write_atomic
from exogen.config.planning import PlanConfig, PlanQuestion
from exogen.config.study import StudyConfig
from exogen.data.outputs import check_replaced_folder
from exogen.data.registry import DatasetSource
from exogen.errors import ConfigError
from exogen.evaluation.resolved import ModelRegistry, resolve_study
from exogen.execution.execute import ProgressCallback
from exogen.experiments.study import run_study
from exogen.layout import PlanDir, StudyDir
from exogen.parquet import write_parquet
from exogen.report.figures.files import FIGURES_DIR, save_figure
from exogen.report.figures.planning import plan_figure
from exogen.training.kinds.subsets import MAX_TRAINING_SETS, subset_count


@dataclass(frozen=True)
class PlanOutcome:
    """What a finished plan produced (also on disk in ``OUT/plan``)."""

    table: pd.DataFrame
    record: dict[str, Any]
    conclusion: list[str]
    folder: PlanDir


def subset_sizes(question: PlanQuestion, n_tasks: int) -> list[int]:
    """The training-set sizes the search visits: each budget enumerated, and every size
    up to a budget searched greedily (which grows its set one task at a time)."""
    sizes: set[int] = set()
    for budget in question.budgets:
        search = search_used(question.search, n_tasks, budget, question.max_exhaustive)
        sizes |= {budget} if search == "exhaustive" else set(range(1, budget + 1))
    return sorted(sizes)


def study_config(config: PlanConfig, sizes: list[int]) -> StudyConfig:
    """The plan's study, trained on every subset of ``sizes`` tasks."""
    values = config.study.model_dump()
    values["training"] = {"kind": "subsets", "sizes": sizes}
    return StudyConfig(**values)


def _check_subsets(question: PlanQuestion, n_tasks: int, sizes: list[int]) -> None:
    """The study of the training subsets a plan needs, within the bound of a subsets
    study (``training.kinds.subsets``): named by the plan's own fields, which set its
    sizes (its study's ``training.sizes`` is not in the plan file)."""
    count = subset_count(n_tasks, sizes)
    if count > MAX_TRAINING_SETS:
        raise ConfigError(
            f"field 'plan.budget': budget(s) {list(question.budgets)} of {n_tasks} tasks "
            f"(search {question.search}) need a study of every subset of size(s) {sizes}: "
            f"{count:,} training sets per participant, above the bound of "
            f"{MAX_TRAINING_SETS:,}; choose smaller budgets, or fewer tasks"
        )


def run_plan(
    config: PlanConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    progress: ProgressCallback | None = None,
) -> PlanOutcome:
    """Run (or finish) the study the plan needs, then plan and write ``OUT/plan``."""
    started = time.perf_counter()
    plan_dir = StudyDir(config.run.output_dir(config.study)).plan
    check_replaced_folder(plan_dir.path, (*(p.name for p in plan_dir.derived()), FIGURES_DIR))
    resolved = resolve_study(config.study, dataset=dataset, registry=registry)
    tasks = list(resolved.tasks)
    question = config.question(len(tasks))
    sizes = subset_sizes(question, len(tasks))
    _check_subsets(question, len(tasks), sizes)
    study = study_config(config, sizes)
    outcome = run_study(
        study,
        config.run,
        dataset=resolved.dataset,
        registry=registry,
        progress=progress,
        stage="plan: study of the training subsets",
    )
    table = plan_table(outcome.results, tasks, question)
    record = plan_record(table, question, tasks)
    conclusion = plan_conclusion(table, question.metric)
    record |= {
        "label": study.label(),
        "study": str(outcome.out),
        # the identity of the study it was computed from (``exogen.config.identity``)
        "study_id": outcome.summary["study"],
        "participants": list(resolved.participants),
        "held_out": len(resolved.participants) >= 2,
        "conclusion": conclusion,
        "units": outcome.summary["units"],
        "wall_seconds": time.perf_counter() - started,
    }
    folder = StudyDir(outcome.out).plan
    write_plan(folder, table, record)
    return PlanOutcome(table, record, conclusion, folder)


def write_plan(folder: PlanDir, table: pd.DataFrame, record: dict[str, Any]) -> None:
    """The plan's files, built beside the old plan folder and swapped in whole
    (``replace_folder_atomically``): an interrupted run leaves the previous plan."""
    with replace_folder_atomically(folder.path) as building:
        new = PlanDir(building)
        write_parquet(table, new.table)
        table.to_csv(new.table_csv, index=False)
        save_figure(plan_figure(table, str(record["metric"])), new.path, new.figure_name)
        write_atomic(new.record, json.dumps(record, indent=2).encode("utf-8"))
