"""The main job: a study, and beside it the answer to the question the study's own
protocol may not ask: does a model trained on the other tasks beat constant velocity on
a task it never saw?

``run_main_job`` runs the study (``run_study``) and, when its config asks for it
(``unseen_answer``, on in preset ``paper``), a quick choice in ``OUT/unseen``
(``exogen.experiments.choice``): every valid sample, the study's dataset, participants,
tasks, seed and statistics, the candidates of ``config.choice.QUICK_CANDIDATES`` chosen
per held-out task without it, sharing the study's unit store. Its summary then joins the
study's ``summary.json`` (``unseen_task_answer``) and ``summary.md``, so that the study's
closing lines and report state it; ``exogen choose`` runs the full search.
"""

from __future__ import annotations

import json
from typing import Any

from exogen.analysis.summary import summary_markdown
from exogen.atomic import write_atomic
from exogen.config.choice import (
    BLOCK,
    QUICK_CANDIDATES,
    ChoiceConfig,
    build_choice_config,
    default_choice_raw,
)
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig
from exogen.data.registry import DatasetSource, ReadOnce
from exogen.datasets import resolve_dataset
from exogen.evaluation.resolved import ModelRegistry
from exogen.execution.execute import ProgressCallback
from exogen.experiments.choice import ChoiceOutcome, answer_record, run_choice
from exogen.experiments.study import StudyOutcome, run_study
from exogen.layout import StudyDir

#: the study fields the answer takes from the study it stands beside
TAKEN = ("dataset", "participants", "tasks", "seed", "statistics")
#: the fewest tasks a choice without the held-out task needs
FEWEST_TASKS = 3


def answer_config(config: StudyConfig, options: RunOptions, out: StudyDir) -> ChoiceConfig:
    """The quick choice beside ``config``: its dataset, participants, tasks, seed and
    statistics, the default choice's study and the quick candidates, written to
    ``OUT/unseen`` with the study's unit store and workers."""
    raw = default_choice_raw()
    study = config.model_dump(mode="json")
    raw.update({name: study[name] for name in TAKEN if study[name] is not None})
    raw[BLOCK] = {"candidates": QUICK_CANDIDATES}
    run = {
        "out": str(out.unseen.path),
        "unit_store": str(options.unit_store_dir(config)),
        "n_jobs": options.n_jobs,
        "backend": options.backend,
    }
    return build_choice_config({**raw, **run}, source="the study's unseen-task answer")


def run_main_job(
    config: StudyConfig,
    options: RunOptions | None = None,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    progress: ProgressCallback | None = None,
) -> StudyOutcome:
    """``run_study``, then its unseen-task answer when ``config.unseen_answer`` (and the
    study has at least three tasks); the outcome's summary holds the answer."""
    options = options if options is not None else RunOptions()
    if dataset is None:
        dataset = resolve_dataset(config.dataset.name, config.dataset.params)
    dataset = ReadOnce(dataset)  # the study and its answer read each recording once
    outcome = run_study(config, options, dataset=dataset, registry=registry, progress=progress)
    tasks = {str(task) for task in outcome.results["test_task"].unique()}
    if not config.unseen_answer or len(tasks) < FEWEST_TASKS:
        return outcome
    folder = StudyDir(outcome.out)
    choice = answer_config(config, options, folder)
    answer = run_choice(choice, dataset=dataset, registry=registry, progress=progress)
    return _with_answer(outcome, folder, answer)


def _with_answer(outcome: StudyOutcome, folder: StudyDir, answer: ChoiceOutcome) -> StudyOutcome:
    """The study's summary (its files and the outcome's) with the answer added."""
    summary: dict[str, Any] = {**outcome.summary, "unseen_task_answer": answer_record(answer)}
    write_atomic(folder.summary_json, json.dumps(summary, indent=2).encode("utf-8"))
    write_atomic(folder.summary_md, summary_markdown(summary).encode("utf-8"))
    return StudyOutcome(outcome.results, outcome.tuning, summary, outcome.out)
