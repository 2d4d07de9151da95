"""Scores from sufficient statistics, so that a scoring choice never needs a refit.

A fitted model's predictions on a test set are reduced, per output, to the sum of squared
errors, the sum of squares about the test mean, the sum of absolute errors and the count.
R^2 (per output, uniform or variance-weighted average), RMSE and MAE follow exactly from
them; they are what a unit stores. R^2 is in percent and never clipped. A constant output
(zero total sum of squares) scores like scikit-learn's ``r2_score``: 100 if predicted
exactly, else 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exogen.errors import ExogenError
from exogen.references import REFERENCES


@dataclass(frozen=True)
class ErrorStats:
    """Per-output sufficient statistics of predictions on one test set."""

    n: int
    sse: np.ndarray  # sum of squared errors
    sst: np.ndarray  # sum of squares of the truth about its mean
    sae: np.ndarray  # sum of absolute errors

    @classmethod
    def of(cls, y_true: np.ndarray, y_pred: np.ndarray) -> ErrorStats:
        y_true = np.asarray(y_true, dtype=np.float64).reshape(len(y_true), -1)
        y_pred = np.asarray(y_pred, dtype=np.float64).reshape(len(y_pred), -1)
        error = y_true - y_pred
        return cls(
            n=len(y_true),
            sse=np.sum(error**2, axis=0),
            sst=np.sum((y_true - y_true.mean(axis=0)) ** 2, axis=0),
            sae=np.sum(np.abs(error), axis=0),
        )

    def to_dict(self) -> dict[str, object]:
        return {
            "n": self.n,
            "sse": self.sse.tolist(),
            "sst": self.sst.tolist(),
            "sae": self.sae.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ErrorStats:
        return cls(
            n=int(data["n"]),
            sse=np.asarray(data["sse"], dtype=np.float64),
            sst=np.asarray(data["sst"], dtype=np.float64),
            sae=np.asarray(data["sae"], dtype=np.float64),
        )

    def r2(self) -> np.ndarray:
        """R^2 of each output, in percent."""
        with np.errstate(divide="ignore", invalid="ignore"):
            r2 = 1.0 - self.sse / self.sst
        constant = self.sst == 0
        r2[constant] = np.where(self.sse[constant] == 0, 1.0, 0.0)
        return 100.0 * r2

    def r2_average(self, averaging: str) -> float:
        """R^2 over the outputs in percent: ``uniform`` mean, or ``variance_weighted``
        (each output weighted by the variance of its truth, i.e. 1 - sum SSE / sum SST)."""
        if averaging == "uniform":
            return float(np.mean(self.r2()))
        if averaging == "variance_weighted":
            total = float(np.sum(self.sst))
            if total == 0:
                return float(np.mean(self.r2()))
            return 100.0 * (1.0 - float(np.sum(self.sse)) / total)
        raise ValueError(f"unknown R^2 averaging {averaging!r}; valid: uniform, variance_weighted")

    def rmse(self) -> np.ndarray:
        return np.sqrt(self.sse / self.n)

    def mae(self) -> np.ndarray:
        return self.sae / self.n


#: a reference whose squared error is this small a share of the truth's spread predicts
#: exactly up to rounding, and no skill against it means anything
EXACT_REFERENCE_SHARE = 1e-20


def skill(sse: np.ndarray, reference_sse: np.ndarray, sst: np.ndarray) -> np.ndarray:
    """``1 - SSE / SSE_reference`` per output, on the same samples (MSE ratios, since the
    counts are equal): 0 = no better than the reference, 1 = perfect. Undefined (NaN)
    for an output the reference predicts exactly (up to rounding: its SSE at most
    ``EXACT_REFERENCE_SHARE`` of the truth's sum of squares about its mean ``sst``)."""
    sse = np.asarray(sse, dtype=np.float64)
    reference_sse = np.asarray(reference_sse, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        values = 1.0 - sse / reference_sse
    exact = reference_sse <= EXACT_REFERENCE_SHARE * np.asarray(sst, dtype=np.float64)
    values[exact | (reference_sse == 0)] = np.nan
    return values


def skill_average(values: np.ndarray) -> float:
    """The mean skill over the outputs where it is defined (NaN if it is nowhere)."""
    defined = values[~np.isnan(values)]
    return float(np.mean(defined)) if len(defined) else float("nan")


def reference_sse(
    references: Sequence[str], truth: np.ndarray, last_step: np.ndarray | None, horizon: int
) -> dict[str, list[float]]:
    """Per naive reference (``exogen.references``), the sum of squared errors of its
    prediction of ``truth`` (the change ``horizon`` steps ahead) from the ``last_step``
    of each output, on the same samples as the model's; None for ``last_step`` where the
    samples carry none, which only a reference that does not read it accepts."""
    sums = {}
    for name in references:
        reference = REFERENCES[name]
        if last_step is None and reference.needs_last_step:
            raise ExogenError(f"reference {name!r} needs the last step of every sample")
        # a reference that does not read the last step takes only its shape
        steps = np.zeros_like(truth) if last_step is None else last_step
        sums[name] = np.sum((truth - reference.predict(steps, horizon)) ** 2, axis=0).tolist()
    return sums
