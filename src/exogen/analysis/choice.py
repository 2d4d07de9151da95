"""A model chosen without the task it is scored on: training-domain validation.

Domain-generalization practice chooses among candidate models by validating on the
training domains only: for each held-out task ``u`` of a participant, every candidate is
scored by inner leave-one-training-task-out, its unseen-task skill when trained on every
task but ``u`` and ``t`` and scored on ``t``, for each training task ``t``; the inner
cells are summarized by a *rule* (``RULES``) and the candidate with the best summary is
then scored once on ``u``, trained on every task but ``u``. Nothing of ``u`` enters the
choice: the inner sets leave it out and are scored on other tasks, so changing ``u``'s
recordings cannot change which candidate is chosen.

Why the median by default: skill against constant velocity is a ratio of errors, and a
task whose states barely move gives constant velocity a tiny error, so one inner cell can
score -40 while the others lie near +0.1. The mean then follows that one cell (the choice
falls back to the candidate that is least bad there, not the one that is best on most
tasks); the median and the trimmed mean do not.

The input is one results table whose ``algorithm`` labels the candidates (a study of
training subsets of sizes n-2 and n-1 of its n tasks holds every cell the choice reads),
and the output a row per (participant, held-out task, horizon, prediction, candidate)
with its inner and outer score and whether it was chosen (``chosen_by`` names the rule).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from exogen.analysis.forecast import REFERENCE_NAMES, skill_cells
from exogen.analysis.uncertainty import percentile_interval
from exogen.config.parts import StatisticsConfig
from exogen.results import TRAIN_SEPARATOR

#: the share of inner cells the trimmed mean drops at each end: one of 4 to 7 cells (of
#: PeARL's 5 inner cells, the best and the worst)
TRIM = 0.25


def _trimmed_mean(values: np.ndarray) -> float:
    from scipy import stats  # scipy.stats takes a second to import; a rerun needs none

    return float(stats.trim_mean(values, TRIM))


#: how a candidate's inner cells are summarized before the best one is chosen
RULES: dict[str, Callable[[np.ndarray], float]] = {
    "median": lambda values: float(np.median(values)),
    "trimmed_mean": _trimmed_mean,
    "mean": lambda values: float(np.mean(values)),
}
DEFAULT_RULE = "median"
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


def chosen_by(rule: str) -> str:
    """The ``chosen_by`` of every row: how the candidate of a held-out task is chosen."""
    return f"the best {rule.replace('_', ' ')} of the inner leave-one-training-task-out cells"


def training_domain_choice(
    results: pd.DataFrame, reference: str = "same_step", rule: str = DEFAULT_RULE
) -> pd.DataFrame:
    """For every participant, held-out task, horizon and prediction kind: each candidate's
    inner score (``rule`` over its skill against ``reference`` on the inner held-out
    tasks), how many inner tasks it had, its score on the held-out task, and which one is
    chosen (the best finite inner score; ties to the first candidate in table order). A
    held-out task without the cells of every inner set for a candidate gives that
    candidate no inner score (NaN), so it cannot be chosen."""
    summarize = RULES[rule]
    cells = skill_cells(results, reference)
    cells = cells[cells["unseen"].astype(bool) & (cells["shots"] == 0)]
    cells = cells[cells["train_participants"].astype(str) == cells["participant"].astype(str)]
    records = []
    for (participant, horizon, prediction), group in cells.groupby(
        ["participant", "horizon", "prediction"], sort=False
    ):
        scores = _cell_scores(group)
        tasks = _tasks(group)
        where = (participant, horizon, prediction)
        for held_out in tasks:
            rows = _choice_rows(scores, tasks, held_out, where, summarize)
            records += [{**row, "chosen_by": chosen_by(rule)} for row in rows]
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
    summarize: Callable[[np.ndarray], float],
) -> list[dict[str, Any]]:
    """The rows of one held-out task: every candidate's inner and outer score, the choice."""
    candidates = list(dict.fromkeys(candidate for candidate, _, _ in scores))
    training = frozenset(tasks) - {held_out}
    rows: list[dict[str, Any]] = []
    for candidate in candidates:
        inner = [scores.get((candidate, training - {t}, t)) for t in sorted(training)]
        found = np.array([value for value in inner if value is not None], dtype=float)
        complete = len(found) == len(training) and len(found) > 0
        rows.append(
            {
                "participant": where[0],
                "held_out": held_out,
                "horizon": where[1],
                "prediction": where[2],
                "candidate": candidate,
                "inner_score": summarize(found) if complete else np.nan,
                "inner_tasks": len(found),
                "score": scores.get((candidate, training, held_out), np.nan),
                "chosen": False,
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
    held-out cells and the median of ``baseline`` (a candidate) on the same cells, each
    with its bootstrap interval, the difference of the two medians with its paired
    interval (``paired_medians``), the share of cells where the choice beats the
    baseline, and how often each candidate was chosen (``chosen_counts``). Without
    ``statistics`` the bounds are NaN."""
    rows = []
    for (horizon, prediction), group in choice.groupby(["horizon", "prediction"], sort=True):
        keys = ["participant", "held_out"]
        chosen = group[group["chosen"]].set_index(keys)["score"]
        base = group[group["candidate"] == baseline].set_index(keys)["score"]
        paired = pd.concat({"chosen": chosen, "base": base}, axis=1).dropna()
        medians = paired_medians(paired, statistics)
        counts = group[group["chosen"]]["candidate"].value_counts()
        rows.append(
            {
                "horizon": horizon,
                "prediction": prediction,
                "cells": len(chosen),
                **{f"chosen_{k}": v for k, v in medians["chosen"].items()},
                "baseline": baseline,
                **{f"baseline_{k}": v for k, v in medians["base"].items()},
                **{f"difference_{k}": v for k, v in medians["difference"].items()},
                "better_share": float((paired["chosen"] > paired["base"]).mean()),
                "chosen_counts": ", ".join(f"{name} {n}" for name, n in counts.items()),
            }
        )
    return pd.DataFrame(rows)


def paired_median_difference(
    paired: pd.DataFrame, statistics: StatisticsConfig | None, seed: int = 0
) -> tuple[float, float, float]:
    """``median(chosen) - median(base)`` and its interval (``paired_medians``)."""
    found = paired_medians(paired, statistics, seed)["difference"]
    return found["median"], found["low"], found["high"]


def paired_medians(
    paired: pd.DataFrame, statistics: StatisticsConfig | None, seed: int = 0
) -> dict[str, dict[str, float]]:
    """The median of ``chosen``, of ``base`` and their difference ``median(chosen) -
    median(base)`` over the cells of ``paired`` (index participant, held-out task), each
    with its percentile interval over the same resamples: the participants with
    replacement, then each drawn participant's cells with replacement, both columns of a
    cell drawn together (NaN bounds without ``statistics``).

    Why not the median of the per-cell differences: where the choice equals the baseline
    on most cells those differences are mostly exactly 0, so their median and every
    resampled median are 0 and the interval degenerates to [0, 0] whatever the other
    cells say. The difference of the medians moves with every cell of either model."""
    nan = {"median": np.nan, "low": np.nan, "high": np.nan}
    if paired.empty:
        return {"chosen": nan, "base": nan, "difference": nan}
    values = paired[["chosen", "base"]].to_numpy(float)
    point = np.median(values, axis=0)
    estimates = {"chosen": point[0], "base": point[1], "difference": point[0] - point[1]}
    if statistics is None:
        return {name: {**nan, "median": float(value)} for name, value in estimates.items()}
    groups = pd.factorize(paired.index.get_level_values(0))[0]
    draws = np.array(
        [np.median(values[d], axis=0) for d in _two_level_draws(groups, statistics.bootstrap, seed)]
    )
    resampled = {
        "chosen": draws[:, 0],
        "base": draws[:, 1],
        "difference": draws[:, 0] - draws[:, 1],
    }
    found = {}
    for name, value in estimates.items():
        low, high = percentile_interval(resampled[name], statistics.confidence)
        found[name] = {"median": float(value), "low": low, "high": high}
    return found


def _two_level_draws(groups: np.ndarray, resamples: int, seed: int) -> list[np.ndarray]:
    """Row indices of each resample: groups with replacement, then rows within each drawn
    group with replacement (a group drawn twice is two independent draws)."""
    rng = np.random.default_rng(seed)
    members: Sequence[np.ndarray] = [np.flatnonzero(groups == g) for g in range(groups.max() + 1)]
    draws = []
    for _ in range(resamples):
        picked = rng.integers(len(members), size=len(members))
        draws.append(np.concatenate([rng.choice(members[g], size=len(members[g])) for g in picked]))
    return draws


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
            f"the candidates reach a median skill of {row.chosen_median:+.3f} "
            f"[{row.chosen_low:+.3f}, {row.chosen_high:+.3f}] against "
            f"{REFERENCE_NAMES.get(reference, reference)}, itself 0, on {row.cells} "
            f"held-out tasks, {row.baseline} alone "
            f"{row.baseline_median:+.3f} [{row.baseline_low:+.3f}, {row.baseline_high:+.3f}]: "
            f"a difference of medians of {row.difference_median:+.3f} [{low:+.3f}, "
            f"{high:+.3f}], {verdict}; better on {row.better_share:.0%} of the cells. "
            f"Chosen: {row.chosen_counts}."
        )
    return sentences
