"""Hand-made results tables of training subsets, for the planner's tests.

``coverage_table`` scores a fold model trained on subset S on an unrecorded task t as
``covered`` when some task of S covers t (``COVERS``) and ``uncovered`` otherwise, plus a
small per-fold offset, so that the best subsets follow from ``COVERS`` by hand."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from itertools import combinations

import pandas as pd

TASKS = ("A", "B", "C", "D")
#: A covers B and C, B covers D: the best single task is A, the best pair A+B
COVERS: dict[str, set[str]] = {"A": {"B", "C"}, "B": {"D"}, "C": set(), "D": set()}
FOLD_OFFSETS = (-1.0, 0.0, 1.0)

Score = Callable[[int, tuple[str, ...], str, int], float]


def coverage_score(covers: Mapping[str, set[str]]) -> Score:
    def score(participant: int, subset: tuple[str, ...], test: str, fold: int) -> float:
        covered = any(test in covers[task] for task in subset)
        return (90.0 if covered else 10.0) + FOLD_OFFSETS[fold]

    return score


def subsets_table(
    score: Score,
    *,
    tasks: Sequence[str] = TASKS,
    participants: Sequence[int] = (1, 2, 3),
    sizes: Sequence[int] = (1, 2, 3),
    algorithm: str = "knn",
    metric: str = "r2",
    folds: int = len(FOLD_OFFSETS),
) -> pd.DataFrame:
    """Every fold model of every subset of ``sizes``, scored on the unrecorded tasks (and,
    as the study does, on its held-out fold of the recorded tasks, which the planner must
    ignore: those rows hold a value that would change every choice)."""
    rows = []
    for participant in participants:
        for size in sizes:
            for subset in combinations(tasks, size):
                name = "+".join(subset)
                for fold in range(folds):
                    for test in tasks:
                        value = -500.0 if test in subset else score(participant, subset, test, fold)
                        rows.append(_row(participant, algorithm, name, fold, test, metric, value))
    return pd.DataFrame(rows)


def _row(participant, algorithm, name, fold, test, metric, value) -> dict[str, object]:
    return {
        "participant": participant,
        "algorithm": algorithm,
        "home_task": name,
        "fold": fold,
        "test_task": test,
        "horizon": 1,
        "prediction": "direct",
        "output": "all",
        "metric": metric,
        "value": value,
        "train_tasks": name,
        "train_participants": str(participant),
    }
