"""``exogen choose``: a model chosen without the task it is scored on.

Runs each candidate of the choice config as a study (the base study with the
candidate's changes, trained on every subset of n-2 and n-1 of the n tasks, the candidate
named as its algorithm), all sharing one unit store, then ``exogen.analysis.choice`` on
their results: per participant and held-out task, the candidate with the best inner
leave-one-training-task-out skill, scored once on the held-out task. Writes
``OUT/choice.parquet`` and ``.csv``, then ``OUT/choice.json`` last (``exogen.layout.ChoiceDir``).
Every config value and the number of tasks are checked before anything is written.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Any

import pandas as pd

from exogen.analysis.choice import (
    choice_sentences,
    chosen_by,
    chosen_summary,
    training_domain_choice,
)
from exogen.atomic import replace_folder_atomically, write_atomic
from exogen.config.choice import ChoiceConfig
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig
from exogen.data.outputs import check_output_folder
from exogen.data.registry import DatasetSource, ReadOnce
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError
from exogen.evaluation.resolved import ModelRegistry, resolve_study
from exogen.execution.execute import ProgressCallback
from exogen.experiments.study import run_study
from exogen.layout import ChoiceDir
from exogen.parquet import write_parquet


@dataclass(frozen=True)
class ChoiceOutcome:
    """What a finished choice produced (also on disk in ``OUT``)."""

    table: pd.DataFrame
    summary: pd.DataFrame
    conclusion: list[str]
    folder: ChoiceDir


def candidate_study(config: StudyConfig, n_tasks: int) -> StudyConfig:
    """A candidate's study trained on every subset of n-2 and n-1 of its n tasks."""
    values = config.model_dump()
    values["training"] = {"kind": "subsets", "sizes": [n_tasks - 2, n_tasks - 1]}
    return StudyConfig(**values)


def run_choice(
    config: ChoiceConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    progress: ProgressCallback | None = None,
) -> ChoiceOutcome:
    """Run (or finish) every candidate's study, then choose and write ``OUT``."""
    started = time.perf_counter()
    folder = ChoiceDir(config.run.output_dir(config.study))
    check_output_folder(folder.path)
    if dataset is None:
        dataset = resolve_dataset(config.study.dataset.name, config.study.dataset.params)
    if not isinstance(dataset, ReadOnce):  # every candidate's study reads the same recordings
        dataset = ReadOnce(dataset)
    studies = _studies(config, dataset, registry)
    tables = []
    for name, study in studies.items():
        options = _options(config.run, folder, name)
        outcome = run_study(
            study, options, dataset=dataset, registry=registry, progress=progress, stage=name
        )
        tables.append(outcome.results.assign(algorithm=name))
    results = pd.concat(tables, ignore_index=True)
    table = training_domain_choice(results, config.choice.reference, config.choice.rule)
    summary = chosen_summary(table, config.choice.baseline_name, config.study.statistics)
    conclusion = choice_sentences(summary, config.choice.reference)
    record = _record(config, summary, conclusion, time.perf_counter() - started)
    write_choice(folder, table, record)
    return ChoiceOutcome(table, summary, conclusion, folder)


def _studies(
    config: ChoiceConfig, dataset: DatasetSource | None, registry: ModelRegistry | None
) -> dict[str, StudyConfig]:
    """Each candidate's study, checked against the dataset and the registry (every one
    before any runs)."""
    studies = {}
    for name, study in config.candidates.items():
        resolved = resolve_study(study, dataset=dataset, registry=registry)
        n_tasks = len(resolved.tasks)
        if n_tasks < 3:
            raise ConfigError(
                f"field 'tasks': a choice without the held-out task needs at least 3 tasks "
                f"(two to train the inner models, one to score them); the study has {n_tasks}"
            )
        studies[name] = candidate_study(study, n_tasks)
        resolve_study(studies[name], dataset=resolved.dataset, registry=registry)
    return studies


def _options(run: RunOptions, folder: ChoiceDir, name: str) -> RunOptions:
    """A candidate's study writes its own folder and shares the choice's unit store."""
    store = run.unit_store if run.unit_store is not None else folder.units
    return run.model_copy(update={"out": folder.candidate(name).path, "unit_store": store})


def _record(
    config: ChoiceConfig, summary: pd.DataFrame, conclusion: list[str], seconds: float
) -> dict[str, Any]:
    return {
        "chosen_by": chosen_by(config.choice.rule),
        "rule": config.choice.rule,
        "folds": config.choice.folds,
        "reference": config.choice.reference,
        "baseline": config.choice.baseline_name,
        "candidates": [candidate.model_dump() for candidate in config.choice.candidates],
        "summary": json.loads(summary.to_json(orient="records")),
        "conclusion": conclusion,
        "wall_seconds": seconds,
    }


def answer_record(outcome: ChoiceOutcome) -> dict[str, Any]:
    """What a study's summary says of the choice made beside it: where it is, how it
    chose, its summary rows and its sentences (``summary.json``'s ``unseen_task_answer``)."""
    record = json.loads(outcome.folder.record.read_text(encoding="utf-8"))
    keep = ("chosen_by", "rule", "folds", "reference", "baseline", "summary", "conclusion")
    return {"folder": str(outcome.folder.path), **{key: record[key] for key in keep}}


def write_choice(folder: ChoiceDir, table: pd.DataFrame, record: dict[str, Any]) -> None:
    """The choice's files, built beside the old ones and moved onto them together at the
    end (the candidates' study folders stay): until then the previous choice stays whole."""
    with replace_folder_atomically(folder.path, whole=False) as building:
        staged = ChoiceDir(building)
        write_parquet(table, staged.table)
        table.to_csv(staged.table_csv, index=False)
        write_atomic(staged.record, json.dumps(record, indent=2).encode("utf-8"))
