"""A results table of forecast skills constructed cell by cell, so that every mean,
median and share of ``skill_table`` can be computed by hand (``tests/analysis/test_forecast.py``)
and the forecast report section has a table whose numbers are known."""

from __future__ import annotations

import pandas as pd

TASKS = ("H", "V", "LR")
PARTICIPANTS = (1, 2, 3)
FOLD_OFFSETS = (-0.02, 0.02)  # cancel in a fold mean
#: (algorithm, prediction, horizon, reference) -> (within-task level, cross-task level)
LEVELS = {
    ("knn", "direct", 1, "same_step"): (0.50, 0.05),
    ("knn", "direct", 5, "same_step"): (0.40, 0.30),
    ("ridge", "direct", 1, "same_step"): (0.60, 0.12),
    ("ridge", "direct", 5, "same_step"): (0.20, -0.30),
    ("knn", "direct", 1, "zero_delta"): (0.70, 0.50),
    ("knn", "direct", 5, "zero_delta"): (0.60, 0.40),
    ("ridge", "direct", 1, "zero_delta"): (0.80, 0.60),
    ("ridge", "direct", 5, "zero_delta"): (0.50, 0.20),
    ("knn", "rollout", 5, "same_step"): (0.10, -0.50),
    ("same_step", "direct", 1, "zero_delta"): (0.45, 0.40),
    ("same_step", "direct", 5, "zero_delta"): (-0.40, -0.50),
    ("zero_delta", "direct", 1, "same_step"): (-0.45, -0.40),
    ("zero_delta", "direct", 5, "same_step"): (0.40, 0.50),
}
#: one destination whose output barely varies: a cell of -10^4
OUTLIER = ("knn", "direct", 5, "same_step", 2, "H", "V")


def cell_skill(key: tuple[str, str, int, str], participant: int, home: str, test: str) -> float:
    """The constructed fold-mean skill of one cell."""
    if (*key, participant, home, test) == OUTLIER:
        return -1.0e4
    within, cross = LEVELS[key]
    if home == test:
        return within + 0.01 * participant
    return cross + 0.01 * participant + 0.1 * (TASKS.index(test) - TASKS.index(home))


def skill_results() -> pd.DataFrame:
    """The long results table, with per-output and r2 rows that must not be used."""
    records = []
    for key, p, home, test, fold in (
        (key, p, home, test, fold)
        for key in LEVELS
        for p in PARTICIPANTS
        for home in TASKS
        for test in TASKS
        for fold in range(len(FOLD_OFFSETS))
    ):
        algorithm, prediction, horizon, reference = key
        row = {"participant": p, "algorithm": algorithm, "home_task": home, "fold": fold}
        row |= {"test_task": test, "horizon": horizon, "prediction": prediction}
        value = cell_skill(key, p, home, test) + FOLD_OFFSETS[fold]
        metric = f"skill_vs_{reference}"
        records.append(row | {"output": "all", "metric": metric, "value": value})
        records.append(row | {"output": "elbow_angle", "metric": metric, "value": 100.0})
        records.append(row | {"output": "all", "metric": "r2", "value": 93.0})
    return pd.DataFrame.from_records(records)
