"""What is fitted on what: the study's work units and their keys.

For each participant, algorithm and home task, the home task's selected samples are cut
into ``n_folds`` folds. A *fit unit* is one fold: the model is fitted on the other folds,
scored on its held-out fold (the diagonal of the transfer matrix) and on the whole of
every other task of the participant (the off-diagonal cells), each test task selected
like the home task. A *tuning unit* comes first where a model's registry entry has a
``tune_grid`` (LWPR's ``init_D``): it chooses those parameters once per participant and
home task by inner contiguous cross-validation on the home task only, and the fit units
of that home task use the choice for every fold and test task.

A unit's key hashes everything that decides its numbers (dataset provenance, participant,
algorithm and resolved parameters, home task, fold, folds, selection, target, inputs,
seed, training restriction, tuned parameters, test tasks, test-set cap if any, exogen
version) and nothing else: the output directory and the R^2 averaging are not in it,
since a unit stores sufficient statistics from which every score is computed
(``exogen.evaluation.metrics``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import exogen
from exogen.evaluation.plan import StudyPlan
from exogen.evaluation.store import unit_key


@dataclass(frozen=True)
class TuneUnit:
    key: str
    participant: int
    algorithm: str
    home_task: str
    params: dict[str, Any]
    grid: dict[str, list[Any]]
    inner_folds: int
    seed: int
    max_train: int | None
    description: dict[str, Any] = field(repr=False)


@dataclass(frozen=True)
class FitUnit:
    key: str
    participant: int
    algorithm: str
    home_task: str
    fold: int
    n_folds: int
    fold_mode: str
    params: dict[str, Any]
    tuned: dict[str, Any]
    test_tasks: tuple[str, ...]
    seed: int
    max_train: int | None
    max_test: int | None
    description: dict[str, Any] = field(repr=False)


# ---- units ------------------------------------------------------------------------------


def _base_description(plan: StudyPlan, participant: int, algorithm: str, home: str) -> dict:
    config = plan.config
    return {
        "exogen": exogen.__version__,
        "dataset": {
            "name": config.dataset.name,
            "params": config.dataset.params,
            "provenance": unit_key(plan.provenance),
        },
        "participant": participant,
        "algorithm": algorithm,
        "params": plan.resolved_params[algorithm],
        "home_task": home,
        "selection": config.selection.key_params(),
        "target": config.target,
        "inputs": list(config.input_columns),
        "seed": config.seed,
        "max_train_samples": plan.max_train(algorithm),
    }


def tuning_units(plan: StudyPlan) -> list[TuneUnit]:
    """One unit per participant, home task and algorithm that has parameters to tune."""
    units = []
    inner = plan.config.tuning.inner_folds
    for participant, algorithm, home in itertools.product(
        plan.participants, plan.algorithms, plan.tasks
    ):
        grid = plan.grids[algorithm]
        if not grid:
            continue
        description = {
            **_base_description(plan, participant, algorithm, home),
            "kind": "tune",
            "grid": grid,
            "inner_folds": inner,
        }
        units.append(
            TuneUnit(
                key=unit_key(description),
                participant=participant,
                algorithm=algorithm,
                home_task=home,
                params=plan.params[algorithm],
                grid=grid,
                inner_folds=inner,
                seed=plan.config.seed,
                max_train=plan.max_train(algorithm),
                description=description,
            )
        )
    return units


def fit_units(plan: StudyPlan, tuned: Mapping[tuple[int, str, str], Mapping[str, Any]]) -> list:
    """Every fold of every (participant, algorithm, home task), in table order.

    ``tuned`` maps (participant, algorithm, home task) to the parameters chosen by its
    tuning unit; combinations without tuning are absent."""
    config = plan.config
    units = []
    for participant, algorithm, home in itertools.product(
        plan.participants, plan.algorithms, plan.tasks
    ):
        chosen = dict(tuned.get((participant, algorithm, home), {}))
        for fold in range(config.n_folds):
            description = {
                **_base_description(plan, participant, algorithm, home),
                "kind": "fit",
                "fold": fold,
                "n_folds": config.n_folds,
                "folds": config.folds,
                "tuned": chosen,
                "test_tasks": sorted(plan.tasks),
            }
            if config.max_test_samples is not None:
                # only when set: keys of uncapped units (stores written before the field
                # existed) stay what they were
                description["max_test_samples"] = config.max_test_samples
            units.append(
                FitUnit(
                    key=unit_key(description),
                    participant=participant,
                    algorithm=algorithm,
                    home_task=home,
                    fold=fold,
                    n_folds=config.n_folds,
                    fold_mode=config.folds,
                    params=plan.params[algorithm],
                    tuned=chosen,
                    test_tasks=plan.tasks,
                    seed=config.seed,
                    max_train=plan.max_train(algorithm),
                    max_test=config.max_test_samples,
                    description=description,
                )
            )
    return units
