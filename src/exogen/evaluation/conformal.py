"""Split-conformal prediction intervals per output, and their sufficient statistics.

A fit unit of fold k trains on the other folds of its training set; its held-out fold k
of each member task was never trained on. The unit cuts each member's held-out fold in
two, in time order (``calibration_split``): the first half *calibrates* (the absolute
residuals of the fold model there give, per output, the conformal quantile at each level),
the second half is where the diagonal cell's coverage is measured; another task is
measured whole. The test task is never read to calibrate. Under exchangeability of the
calibration and test samples (within the home task) the interval ``prediction +- q``
covers a new sample with probability at least ``level`` (and below
``level + 1 / (n + 1)``); on an unseen task nothing promises it, and coverage there is
measured (docs/uncertainty.md).

Why not MAPIE's ``SplitConformalRegressor`` here (it is used in the tests, as the
independent answer for the quantile): it takes one output (a 1-D target) where exogen's
models predict all outputs at once, so it would need one wrapper estimator per output;
it keeps the calibration in a fitted object where a unit stores plain statistics, and a
unit's calibration is half a fold of the study's own folds, which its ``prefit`` mode
would receive already cut. What is left is the quantile, a few lines
(``conformal_quantile``), checked against MAPIE's in ``tests/evaluation/test_conformal.py``.

A unit stores, per test set and level, the count of samples inside the interval and the
sum of its widths per output (``IntervalStats``): coverage and mean width follow exactly,
like the other scores (``exogen.evaluation.metrics``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exogen.errors import ConfigError

#: (n + 1) * level is computed in floating point; a rank this close above an integer is it
_RANK_TOLERANCE = 1e-9


def level_name(level: float) -> str:
    """A level as the metrics and columns name it, in positional notation: ``0.9`` ->
    ``"0.9"``, ``0.00001`` -> ``"0.00001"`` (never ``1e-05``)."""
    return np.format_float_positional(float(level), trim="-")


def _rank(n: int, level: float) -> int:
    """The 1-based rank of the conformal quantile among ``n`` calibration scores."""
    return math.ceil((n + 1) * level - _RANK_TOLERANCE)


def min_calibration(level: float) -> int:
    """The fewest calibration samples that give a finite interval at ``level``:
    the smallest n with ``ceil((n + 1) * level) <= n``."""
    n = 1
    while _rank(n, level) > n:
        n += 1
    return n


def conformal_quantile(scores: np.ndarray, level: float) -> np.ndarray:
    """Per column of ``scores`` (calibration samples x outputs, nonconformity scores),
    the ``ceil((n + 1) * level)``-th smallest: the split-conformal quantile. Too few
    samples for the level is a ``ConfigError`` naming the field."""
    values = np.asarray(scores, dtype=np.float64)
    values = values.reshape(len(values), -1)
    n = len(values)
    rank = _rank(n, level)
    if rank > n:
        raise ConfigError(
            f"field 'intervals': level {level_name(level)} needs at least "
            f"{min_calibration(level)} calibration samples, got {n}; valid: a lower level, "
            "or more samples per held-out fold (fewer folds, a larger selection)"
        )
    return np.sort(values, axis=0)[rank - 1]


def calibration_split(indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A held-out fold's indices (in time order) as (calibration, evaluation): its first
    half, and the rest."""
    half = len(indices) // 2
    return indices[:half], indices[half:]


@dataclass(frozen=True)
class Calibration:
    """Per level, the half-width of the interval per output (``prediction +- q``), and
    how many calibration samples gave it."""

    n: int
    half_widths: Mapping[str, np.ndarray]

    @classmethod
    def of(cls, truth: np.ndarray, predicted: np.ndarray, levels: Sequence[float]) -> Calibration:
        """The absolute residuals' conformal quantile at each level."""
        residuals = np.abs(_columns(truth) - _columns(predicted))
        return cls(
            n=len(residuals),
            half_widths={level_name(v): conformal_quantile(residuals, v) for v in levels},
        )

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "half_widths": {k: v.tolist() for k, v in self.half_widths.items()}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Calibration:
        widths = {k: np.asarray(v, dtype=np.float64) for k, v in data["half_widths"].items()}
        return cls(n=int(data["n"]), half_widths=widths)

    def bounds(self, predicted: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per level, the (lower, upper) bounds around ``predicted``."""
        centre = _columns(predicted)
        return {name: (centre - q, centre + q) for name, q in self.half_widths.items()}


@dataclass(frozen=True)
class IntervalStats:
    """Per level and output, on one test set of ``n`` samples: how many fell inside the
    interval (``covered``) and the sum of the interval widths (``width_sum``)."""

    n: int
    covered: Mapping[str, np.ndarray]
    width_sum: Mapping[str, np.ndarray]

    @classmethod
    def of(
        cls, truth: np.ndarray, predicted: np.ndarray, calibration: Calibration
    ) -> IntervalStats:
        return cls.within(truth, calibration.bounds(predicted))

    @classmethod
    def within(
        cls, truth: np.ndarray, bounds: Mapping[str, tuple[np.ndarray, np.ndarray]]
    ) -> IntervalStats:
        """The statistics of ``truth`` against per-level (lower, upper) bounds."""
        truth = _columns(truth)
        covered, widths = {}, {}
        for name, (lower, upper) in bounds.items():
            covered[name] = np.sum((truth >= lower) & (truth <= upper), axis=0)
            widths[name] = np.sum(upper - lower, axis=0)
        return cls(n=len(truth), covered=covered, width_sum=widths)

    def to_dict(self) -> dict[str, Any]:
        return {
            "n": self.n,
            "covered": {k: v.tolist() for k, v in self.covered.items()},
            "width_sum": {k: v.tolist() for k, v in self.width_sum.items()},
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> IntervalStats:
        return cls(
            n=int(data["n"]),
            covered={k: np.asarray(v, dtype=np.float64) for k, v in data["covered"].items()},
            width_sum={k: np.asarray(v, dtype=np.float64) for k, v in data["width_sum"].items()},
        )

    def metrics(self) -> dict[str, np.ndarray]:
        """Per output: ``coverage_<level>`` (a fraction) and ``interval_width_<level>``
        (the mean width, in the output's unit)."""
        values = {}
        for name in self.covered:
            values[f"coverage_{name}"] = self.covered[name] / self.n
            values[f"interval_width_{name}"] = self.width_sum[name] / self.n
        return values


def _columns(values: np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    return array.reshape(len(array), -1)
