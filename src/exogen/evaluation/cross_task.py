"""Conformal intervals calibrated across tasks: what a model's errors are on a task it
never trained on, learned from the tasks it did train on.

A fit unit whose training set holds two members or more (tasks, or other participants'
recordings of a task) fits, for each member in turn, the same model recipe on the other
members and scores it on that member (``exogen.evaluation.work``): those *inner*
residuals, one group per member, are the calibration set. The unit's test task is never
read. The half-width per output and level is the conformal quantile of the absolute
residuals with every member weighted alike (``equal_weight_quantile``), so a long
recording does not outvote a short one.

What it promises: if the tasks are exchangeable (the test task is one more draw from the
distribution the training tasks were drawn from) and each member holds many samples, a
new task's expected coverage (over tasks, of the share of its samples covered) is about
the level; the inner models train on one member fewer than the unit's model, so the
interval leans wide. What it does not promise: that every task is covered at the level
(a task unlike all the others is covered less, one like them more), nor anything about a
task drawn from another distribution; ``guard`` takes the largest of the members'
own quantiles instead, for users who need every task covered, at the cost of width.

``scale="learned"`` normalises the scores by a difficulty ``sigma(x)`` per output
(``Difficulty``): the interval is ``prediction +- q * sigma(x)``, wider on rows unlike
the training data and narrower on easy ones, with ``q`` the same quantile of
``|r| / sigma(x)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from sklearn.ensemble import HistGradientBoostingRegressor
from sklearn.metrics import roc_auc_score

from exogen.config.parts import IntervalCalibrationConfig
from exogen.evaluation.conformal import conformal_quantile, level_name

#: a row's error is "large" on a test set when its absolute residual (per output) is
#: above this quantile of the test set's absolute residuals
LARGE_ERROR_QUANTILE = 0.9
#: the most inner residuals of one member the difficulty model learns from (a seeded
#: subsample beyond it): its cost stays a second or two per unit
DIFFICULTY_ROWS = 2000
#: sigma(x) is at least this share of the mean absolute inner residual (the regressor's
#: least-squares fit can reach 0 or below where residuals are small)
SIGMA_FLOOR_SHARE = 0.05
#: (n + 1) / n * level is compared in floating point
_TOLERANCE = 1e-12

Scale = Literal["constant", "learned"]


@dataclass(frozen=True)
class CrossTask:
    """How a unit calibrates across its members: the scale of the scores (``constant``:
    ``|r|``; ``learned``: ``|r| / sigma(x)``) and whether the task-level guard is on."""

    scale: Scale = "constant"
    guard: bool = False


def cross_task_of(
    config: IntervalCalibrationConfig, members: int, levels: Sequence[float], direct: bool
) -> CrossTask | None:
    """How the direct intervals (at ``levels``; none if empty or if the unit predicts
    nothing directly) of a training set of ``members`` members are calibrated across
    them, as ``config`` asks (``IntervalCalibrationConfig.crosses``); None: within each
    task, as before the field existed (so such a unit keeps its key)."""
    if not (levels and direct and config.crosses(members)):
        return None
    return CrossTask(config.scale, config.guard)


def equal_weight_quantile(scores: np.ndarray, groups: np.ndarray, level: float) -> np.ndarray:
    """Per column of ``scores`` (samples x outputs), the smallest score whose weighted
    empirical distribution reaches ``level * (n + 1) / n``, every group's samples
    weighing ``1 / (number of groups * its size)`` (n the number of samples): with groups of equal
    size it is the split-conformal quantile (``conformal_quantile``), rank
    ``ceil((n + 1) * level)``. Beyond the largest weight it is the largest score."""
    values = np.asarray(scores, dtype=np.float64).reshape(len(scores), -1)
    names, inverse, sizes = np.unique(groups, return_inverse=True, return_counts=True)
    weights = 1.0 / (len(names) * sizes[inverse])
    target = min(level * (len(values) + 1) / len(values), 1.0) - _TOLERANCE
    quantiles = np.empty(values.shape[1])
    for j in range(values.shape[1]):
        order = np.argsort(values[:, j], kind="stable")
        reached = np.cumsum(weights[order]) >= target
        index = int(np.argmax(reached)) if reached.any() else len(order) - 1
        quantiles[j] = values[order[index], j]
    return quantiles


def guard_quantile(scores: np.ndarray, groups: np.ndarray, level: float) -> np.ndarray:
    """Per column, the largest of the groups' own conformal quantiles at ``level``."""
    values = np.asarray(scores, dtype=np.float64).reshape(len(scores), -1)
    return np.max(
        [conformal_quantile(values[groups == g], level) for g in np.unique(groups)], axis=0
    )


def _regressor(seed: int) -> HistGradientBoostingRegressor:
    """A small, shrunk booster of ``|r|``: few shallow trees (50 of at most 8 leaves),
    leaves of at least 100 rows and an L2 penalty, because the target is noisy (one
    absolute residual per row, its spread as large as its mean) and a model free to
    follow it would learn the noise of the members it saw, then claim a precision on a
    new task it does not have. No early stopping: its random validation split would make
    sigma depend on the order of the rows."""
    return HistGradientBoostingRegressor(
        learning_rate=0.1,
        max_iter=50,
        max_leaf_nodes=8,
        min_samples_leaf=100,
        l2_regularization=1.0,
        early_stopping=False,
        random_state=seed,
    )


@dataclass(frozen=True)
class Difficulty:
    """sigma(x) per output: the mean of one booster per member (``_regressor``), each
    fitted on the absolute inner residuals of the *other* members, so that a member's
    own scores ``|r| / sigma(x)`` come from a sigma that never saw it (cross-fitting by
    task, the same exchangeability the calibration assumes)."""

    models: tuple[tuple[HistGradientBoostingRegressor, ...], ...]  # member x output
    floor: np.ndarray

    @classmethod
    def fit(
        cls, X: np.ndarray, residuals: np.ndarray, groups: np.ndarray, seed: int
    ) -> tuple[Difficulty, np.ndarray]:
        """The difficulty and the members' cross-fitted sigma of every row of ``X``."""
        absolute = np.abs(residuals)
        floor = SIGMA_FLOOR_SHARE * np.maximum(absolute.mean(axis=0), np.finfo(float).tiny)
        keep = _subsample(groups, seed)
        models, held_out = [], np.empty_like(absolute)
        for g in np.unique(groups):
            train = keep & (groups != g)
            fitted = tuple(
                _regressor(seed).fit(X[train], absolute[train, j]) for j in range(absolute.shape[1])
            )
            models.append(fitted)
            held_out[groups == g] = _predict(fitted, X[groups == g], floor)
        return cls(tuple(models), floor), held_out

    def sigma(self, X: np.ndarray) -> np.ndarray:
        """Per row and output, the difficulty: the members' boosters averaged."""
        return np.mean([_predict(fitted, X, self.floor) for fitted in self.models], axis=0)

    def to_plain(self) -> dict[str, Any]:
        """Lists, boosters and an array, what a model file stores (no class of exogen's)."""
        return {"models": [list(fitted) for fitted in self.models], "floor": self.floor}

    @classmethod
    def from_plain(cls, plain: dict[str, Any]) -> Difficulty:
        return cls(tuple(tuple(fitted) for fitted in plain["models"]), np.asarray(plain["floor"]))


def _predict(
    fitted: Sequence[HistGradientBoostingRegressor], X: np.ndarray, floor: np.ndarray
) -> np.ndarray:
    return np.maximum(np.column_stack([m.predict(X) for m in fitted]), floor)


def _subsample(groups: np.ndarray, seed: int) -> np.ndarray:
    """Which rows the boosters learn from: at most ``DIFFICULTY_ROWS`` per member."""
    rng = np.random.default_rng(seed)
    keep = np.zeros(len(groups), dtype=bool)
    for g in np.unique(groups):
        rows = np.flatnonzero(groups == g)
        chosen = (
            rows
            if len(rows) <= DIFFICULTY_ROWS
            else rng.choice(rows, DIFFICULTY_ROWS, replace=False)
        )
        keep[chosen] = True
    return keep


@dataclass(frozen=True)
class CrossCalibration:
    """Per level, the multiplier of the scale per output (``q``), and the difficulty
    (None with a constant scale: the interval is ``prediction +- q``)."""

    multipliers: dict[str, np.ndarray]
    difficulty: Difficulty | None

    @classmethod
    def of(
        cls,
        inner: Sequence[tuple[np.ndarray, np.ndarray]],
        levels: Sequence[float],
        spec: CrossTask,
        seed: int,
    ) -> CrossCalibration:
        """From each member's (inputs, residuals of the model fitted without it)."""
        return cls.fitted(inner, levels, spec, seed)[0]

    @classmethod
    def fitted(
        cls,
        inner: Sequence[tuple[np.ndarray, np.ndarray]],
        levels: Sequence[float],
        spec: CrossTask,
        seed: int,
    ) -> tuple[CrossCalibration, np.ndarray, np.ndarray]:
        """``of``, with each inner row's cross-fitted scale (from boosters that never saw
        its member; ones with a constant scale) and its member's number."""
        X = np.concatenate([x for x, _ in inner])
        residuals = np.concatenate([_columns(r) for _, r in inner])
        groups = np.concatenate([np.full(len(r), i) for i, (_, r) in enumerate(inner)])
        difficulty, scores, sigma = None, np.abs(residuals), np.ones_like(residuals)
        if spec.scale == "learned":
            difficulty, sigma = Difficulty.fit(X, residuals, groups, seed)
            scores = scores / sigma
        quantile = guard_quantile if spec.guard else equal_weight_quantile
        multipliers = {level_name(v): quantile(scores, groups, v) for v in levels}
        return cls(multipliers, difficulty), sigma, groups

    def scale(self, X: np.ndarray, n_outputs: int) -> np.ndarray:
        """Per row and output, what the multiplier scales: sigma(x), or 1."""
        if self.difficulty is None:
            return np.ones((len(X), n_outputs))
        return self.difficulty.sigma(X)

    def bounds(self, predicted: np.ndarray, scale: np.ndarray) -> dict[str, tuple[Any, Any]]:
        """Per level, the (lower, upper) bounds around ``predicted``, of rows whose scale
        is ``scale`` (``CrossCalibration.scale``)."""
        centre = _columns(predicted)
        return {
            name: (centre - q * scale, centre + q * scale) for name, q in self.multipliers.items()
        }


@dataclass(frozen=True)
class DifficultyFlag:
    """Which rows a controller should not trust: a row's score is the mean over the
    outputs of sigma(x), each divided by its ``reference`` (the median of the inner rows'
    cross-fitted sigma, so that outputs in different units count alike); a row scoring
    above ``threshold`` is flagged. The threshold is the equal-weight quantile at the
    flag's level of the inner rows' scores, each from boosters that never saw its member:
    a row of a new task exchangeable with the training tasks is flagged with probability
    about 1 - level, a row unlike them more often."""

    reference: np.ndarray
    threshold: float

    @classmethod
    def of(cls, sigma: np.ndarray, groups: np.ndarray, level: float) -> DifficultyFlag:
        """From the inner rows' cross-fitted ``sigma`` and members (``CrossCalibration.fitted``)."""
        reference = np.median(_columns(sigma), axis=0)
        scores = _row_scores(_columns(sigma), reference)
        threshold = equal_weight_quantile(scores[:, None], groups, level)[0]
        return cls(reference, float(threshold))

    def scores(self, sigma: np.ndarray) -> np.ndarray:
        """Per row, the difficulty score of ``sigma`` (rows x outputs)."""
        return _row_scores(_columns(sigma), self.reference)


def _row_scores(sigma: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.mean(sigma / reference, axis=1)


def difficulty_auroc(scale: np.ndarray, residuals: np.ndarray) -> list[float]:
    """Per output, the AUROC of the difficulty for the test set's large errors
    (``LARGE_ERROR_QUANTILE``); NaN where it is undefined (no row, or every one, large)."""
    absolute = np.abs(_columns(residuals))
    values = []
    for j in range(absolute.shape[1]):
        large = absolute[:, j] > np.quantile(absolute[:, j], LARGE_ERROR_QUANTILE)
        defined = 0 < large.sum() < len(large)
        values.append(float(roc_auc_score(large, scale[:, j])) if defined else float("nan"))
    return values


def _columns(values: np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    return array.reshape(len(array), -1)
