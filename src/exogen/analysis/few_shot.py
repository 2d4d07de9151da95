"""How many samples of a new task does a model need? Few-shot curves from a results table.

A few-shot study (training ``few_shot``, ``docs/protocol.md``) scores, for each home task
h, destination task d and shot count n, the fold models trained on h plus the first n
samples of d, on the rest of d; ``shots`` 0 is the one-task study's transfer cell (d
scored whole). ``prediction`` ``direct`` is a model refitted on h and the shots,
``adapted`` the model of h updated online on the shots (its 0-shot point is the direct
one: the same model before any update).

``few_shot_curve`` is the score against n per task pair (the mean over folds);
``shots_to_reach`` the smallest n whose score reaches a target, with an interval when the
caller passes one (``IntervalFunction``); ``fold_bootstrap`` makes the usual one, a
percentile bootstrap over the folds (each fold model is one draw of the home task's
held-out stretch, as in ``exogen.analysis.uncertainty``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from exogen.analysis.uncertainty import Resampling, percentile_interval
from exogen.errors import ConfigError
from exogen.results import ALL_OUTPUTS, SKILL_METRICS, headline_rows, unseen_rows

#: the columns that name one task pair of one model
PAIR: tuple[str, ...] = ("participant", "algorithm", "home_task", "test_task", "prediction")
#: the metrics a target can be reached on (higher is better)
REACHABLE: tuple[str, ...] = ("r2", *SKILL_METRICS)

#: (folds x shots scores, statistic of such a matrix) -> (low, high) of the statistic
IntervalFunction = Callable[[np.ndarray, Callable[[np.ndarray], float]], tuple[float, float]]


def few_shot_rows(results: pd.DataFrame, metric: str = "r2") -> pd.DataFrame:
    """The transfer rows of ``metric`` (averaged over the outputs) at the headline
    horizon: the unseen cells (``exogen.results.unseen_rows``: the destination is not a
    training task, or the participant not among the training participants); the adapted
    rows gain the direct 0-shot rows as their start."""
    if metric not in REACHABLE:
        raise ConfigError(
            f"field 'metric': {metric!r} cannot be reached; valid: {', '.join(REACHABLE)}"
        )
    horizon = headline_rows(results)["horizon"].min()
    rows = results[
        (results["metric"] == metric)
        & (results["output"] == ALL_OUTPUTS)
        & (results["horizon"] == horizon)
        & results["prediction"].isin(["direct", "adapted"])
        & unseen_rows(results)
    ]
    adapted = rows[rows["prediction"] == "adapted"]
    starts = rows[(rows["prediction"] == "direct") & (rows["shots"] == 0)].merge(
        adapted[["participant", "algorithm", "home_task", "test_task"]].drop_duplicates()
    )
    return pd.concat([rows, starts.assign(prediction="adapted")], ignore_index=True)


def few_shot_curve(results: pd.DataFrame, metric: str = "r2") -> pd.DataFrame:
    """Per task pair and shot count: the mean over folds (``value``) and how many folds."""
    rows = few_shot_rows(results, metric)
    curve = rows.groupby([*PAIR, "shots"], sort=False)["value"].agg(value="mean", folds="count")
    return curve.reset_index().sort_values([*PAIR, "shots"], kind="stable", ignore_index=True)


def smallest_shots(scores: np.ndarray, shots: Sequence[int], target: float) -> float:
    """The smallest shot count whose mean score over the folds (rows of ``scores``, one
    column per count of ``shots``, ascending) reaches ``target``; NaN if none does."""
    means = np.nanmean(scores, axis=0)
    reached = np.flatnonzero(means >= target)
    return float(shots[reached[0]]) if len(reached) else float("nan")


def _statistic(counts: Sequence[int], target: float) -> Callable[[np.ndarray], float]:
    """``smallest_shots`` of a fold-scores matrix, for an interval function."""

    def statistic(scores: np.ndarray) -> float:
        return smallest_shots(scores, counts, target)

    return statistic


def shots_to_reach(
    results: pd.DataFrame,
    target: float,
    metric: str = "r2",
    interval: IntervalFunction | None = None,
) -> pd.DataFrame:
    """Per task pair: ``shots``, the smallest n whose score reaches ``target`` (NaN:
    none of the study's counts does), ``reached``, and with ``interval`` its ``low`` and
    ``high``."""
    rows = few_shot_rows(results, metric)
    records = []
    for pair, group in rows.groupby(list(PAIR), sort=False):
        scores = group.pivot_table(index="fold", columns="shots", values="value")
        counts = [int(n) for n in scores.columns]
        matrix = scores.to_numpy()
        record = dict(zip(PAIR, pair, strict=True))
        record["shots"] = smallest_shots(matrix, counts, target)
        record["reached"] = bool(np.isfinite(record["shots"]))
        if interval is not None:
            record["low"], record["high"] = interval(matrix, _statistic(counts, target))
        records.append(record)
    return pd.DataFrame.from_records(records)


def fold_bootstrap(resampling: Resampling) -> IntervalFunction:
    """An interval function that redraws the folds (rows of the scores) with replacement,
    ``resampling.resamples`` times from ``resampling.seed``, and takes the percentile
    interval at ``resampling.confidence``. A resample that never reaches the target
    counts as infinitely many shots: ``high`` is inf when more than the upper tail of the
    resamples does not reach it with the study's shot counts."""

    def interval(
        scores: np.ndarray, statistic: Callable[[np.ndarray], float]
    ) -> tuple[float, float]:
        rng = np.random.default_rng(resampling.seed)
        n = len(scores)
        values = np.array(
            [statistic(scores[rng.integers(0, n, n)]) for _ in range(resampling.resamples)]
        )
        return percentile_interval(
            np.where(np.isnan(values), np.inf, values), resampling.confidence
        )

    return interval
