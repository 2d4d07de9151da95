"""A model chosen without the task it is scored on: training-domain validation.

Domain-generalization practice chooses among candidate models by validating on the
training domains only: for each held-out task ``u`` of a participant, every candidate is
scored by inner leave-one-training-task-out, the mean over the training tasks ``t`` of its
unseen-task skill when trained on every task but ``u`` and ``t`` and scored on ``t``; the
candidate with the best inner score is then scored once on ``u``, trained on every task
but ``u``. Nothing of ``u`` enters the choice: the inner sets leave it out and are scored
on other tasks, so changing ``u``'s recordings cannot change which candidate is chosen.

The input is one results table whose ``algorithm`` labels the candidates (a study of
training subsets of sizes n-2 and n-1 of its n tasks holds every cell the choice reads),
and the output a row per (participant, held-out task, horizon, prediction, candidate)
with its inner and outer score and whether it was chosen (``chosen_by`` names the rule).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from exogen.analysis.forecast import skill_cells
from exogen.analysis.uncertainty import bootstrap_interval
from exogen.config.study import StatisticsConfig
from exogen.results import TRAIN_SEPARATOR

#: how the candidate of a held-out task is chosen (the ``chosen_by`` of every row)
CHOSEN_BY = "inner leave-one-training-task-out on the training tasks"
COLUMNS = [
    "participant",
    "held_out",
    "horizon",
    "prediction",
    "candidate",
    "inner_score",
    "inner_tasks",
    "score",
    "chosen",
    "chosen_by",
]


def training_domain_choice(results: pd.DataFrame, reference: str = "same_step") -> pd.DataFrame:
    """For every participant, held-out task, horizon and prediction kind: each candidate's
    inner score (mean skill against ``reference`` over the inner held-out tasks), how many
    inner tasks it had, its score on the held-out task, and which one is chosen (the best
    finite inner score; ties to the first candidate in table order). A held-out task
    without the cells of every inner set for a candidate gives that candidate no inner
    score (NaN), so it cannot be chosen."""
    cells = skill_cells(results, reference)
    cells = cells[cells["unseen"].astype(bool) & (cells["shots"] == 0)]
    cells = cells[cells["train_participants"].astype(str) == cells["participant"].astype(str)]
    records = []
    for (participant, horizon, prediction), group in cells.groupby(
        ["participant", "horizon", "prediction"], sort=False
    ):
        scores = _cell_scores(group)
        tasks = _tasks(group)
        for held_out in tasks:
            records += _choice_rows(scores, tasks, held_out, (participant, horizon, prediction))
    return pd.DataFrame.from_records(records, columns=COLUMNS)


def _cell_scores(cells: pd.DataFrame) -> dict[tuple[str, frozenset[str], str], float]:
    """(candidate, training tasks, test task) -> the cell's skill."""
    return {
        (row.algorithm, frozenset(str(row.train_tasks).split(TRAIN_SEPARATOR)), row.test_task): (
            float(row.value)
        )
        for row in cells.itertuples()
    }


def _tasks(cells: pd.DataFrame) -> list[str]:
    """The participant's tasks, in the table's order."""
    return list(dict.fromkeys(str(task) for task in cells["test_task"]))


def _choice_rows(
    scores: dict[tuple[str, frozenset[str], str], float],
    tasks: list[str],
    held_out: str,
    where: tuple[int, int, str],
) -> list[dict[str, Any]]:
    """The rows of one held-out task: every candidate's inner and outer score, the choice."""
    candidates = list(dict.fromkeys(candidate for candidate, _, _ in scores))
    training = frozenset(tasks) - {held_out}
    rows: list[dict[str, Any]] = []
    for candidate in candidates:
        inner = [scores.get((candidate, training - {t}, t)) for t in sorted(training)]
        found = [value for value in inner if value is not None]
        complete = len(found) == len(training) and len(found) > 0
        rows.append(
            {
                "participant": where[0],
                "held_out": held_out,
                "horizon": where[1],
                "prediction": where[2],
                "candidate": candidate,
                "inner_score": float(np.mean(found)) if complete else np.nan,
                "inner_tasks": len(found),
                "score": scores.get((candidate, training, held_out), np.nan),
                "chosen": False,
                "chosen_by": CHOSEN_BY,
            }
        )
    inner_scores = np.array([row["inner_score"] for row in rows], dtype=float)
    if np.isfinite(inner_scores).any():
        rows[int(np.nanargmax(inner_scores))]["chosen"] = True  # the first of equal ones
    return rows


def chosen_summary(
    choice: pd.DataFrame, baseline: str, statistics: StatisticsConfig | None = None
) -> pd.DataFrame:
    """Per horizon and prediction kind: the chosen candidates' median score over the
    held-out cells, the median of ``baseline`` (a candidate) on the same cells, the median
    of the difference with, given ``statistics``, its percentile bootstrap interval over
    the cells (seeded; ``difference_low``, ``difference_high``), and how often each
    candidate was chosen (``chosen_counts``)."""
    rows = []
    for (horizon, prediction), group in choice.groupby(["horizon", "prediction"], sort=True):
        keys = ["participant", "held_out"]
        chosen = group[group["chosen"]].set_index(keys)
        base = group[group["candidate"] == baseline].set_index(keys)["score"]
        difference = (chosen["score"] - base.reindex(chosen.index)).dropna().to_numpy()
        low, high = _median_interval(difference, statistics)
        counts = chosen["candidate"].value_counts()
        rows.append(
            {
                "horizon": horizon,
                "prediction": prediction,
                "cells": len(chosen),
                "chosen_median": float(chosen["score"].median()),
                "baseline": baseline,
                "baseline_median": float(base.median()),
                "difference_median": float(np.median(difference)) if len(difference) else np.nan,
                "difference_low": low,
                "difference_high": high,
                "chosen_counts": ", ".join(f"{name} {n}" for name, n in counts.items()),
            }
        )
    return pd.DataFrame(rows)


def _median_interval(values: np.ndarray, statistics: StatisticsConfig | None) -> tuple:
    """The percentile bootstrap interval of the median of ``values`` (NaN without
    ``statistics``), seeded with 0."""
    if statistics is None:
        return np.nan, np.nan
    return bootstrap_interval(values, np.median, statistics.bootstrap, statistics.confidence, 0)


def choice_sentences(summary: pd.DataFrame, reference: str) -> list[str]:
    """What the choice found, one sentence per horizon and prediction kind, from the
    numbers: the chosen models' median skill against ``reference`` on the held-out tasks,
    the baseline's, and whether the interval of the difference lies above 0, below 0 or
    across it."""
    sentences = []
    for row in summary.itertuples():
        low, high = row.difference_low, row.difference_high
        if np.isfinite(low) and low > 0:
            verdict = f"better than {row.baseline} (interval of the difference above 0)"
        elif np.isfinite(high) and high < 0:
            verdict = f"worse than {row.baseline} (interval of the difference below 0)"
        else:
            verdict = f"not distinguishable from {row.baseline} (the interval contains 0)"
        sentences.append(
            f"At horizon {row.horizon} ({row.prediction}), chosen without the held-out task, "
            f"the candidates reach a median skill of {row.chosen_median:+.3f} against "
            f"{reference} on {row.cells} held-out tasks, {row.baseline} alone "
            f"{row.baseline_median:+.3f}: a median difference of {row.difference_median:+.3f} "
            f"[{low:+.3f}, {high:+.3f}], {verdict}. Chosen: {row.chosen_counts}."
        )
    return sentences
