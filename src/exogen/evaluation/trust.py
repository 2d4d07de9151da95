"""What a fit unit needs to say how far its predictions may be off, and on which inputs
they stand on nothing: the conformal intervals (``exogen.evaluation.conformal``) and the
out-of-distribution score (``exogen.evaluation.ood``), both fixed on the calibration
samples (the first half of the held-out folds of the training tasks) and measured on
each test set."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exogen.evaluation.conformal import Calibration, IntervalStats
from exogen.evaluation.cross_task import CrossCalibration, difficulty_auroc
from exogen.evaluation.ood import ErrorScale, OodReference, flag_threshold, ood_stats


@dataclass(frozen=True)
class Trust:
    """The calibration of one fitted model: interval half-widths per level, the training
    inputs' nearest-neighbour reference, its flag threshold and the error scale."""

    calibration: Calibration
    reference: OodReference
    threshold: float
    scale: ErrorScale
    #: the intervals calibrated across the training set's members, in place of
    #: ``calibration`` (``exogen.evaluation.cross_task``); None: within each task
    across: CrossCalibration | None = None

    @classmethod
    def of(
        cls,
        train_X: np.ndarray,
        calibration: tuple[np.ndarray, np.ndarray, np.ndarray],
        levels: Sequence[float],
    ) -> Trust:
        """From the training inputs and the calibration samples' (inputs, truth, the
        model's predictions)."""
        X, truth, predicted = calibration
        reference = OodReference.fit(train_X)
        residuals = _columns(truth) - _columns(predicted)
        return cls(
            calibration=Calibration.of(truth, predicted, levels),
            reference=reference,
            threshold=flag_threshold(reference.score(X)),
            scale=ErrorScale.of(residuals),
        )

    def scores(self, X: np.ndarray, truth: np.ndarray, predicted: np.ndarray) -> dict[str, Any]:
        """The statistics of one test set: ``intervals`` (``IntervalStats``) and ``ood``;
        with a learned difficulty, its AUROC per output for the large errors."""
        residuals = _columns(truth) - _columns(predicted)
        ood = ood_stats(self.reference.score(X), self.threshold, residuals, self.scale)
        if self.across is None:
            intervals = IntervalStats.of(truth, predicted, self.calibration)
            return {"intervals": intervals.to_dict(), "ood": ood}
        scale = self.across.scale(X, residuals.shape[1])
        intervals = IntervalStats.within(truth, self.across.bounds(predicted, scale))
        values: dict[str, Any] = {"intervals": intervals.to_dict(), "ood": ood}
        if self.across.difficulty is not None:
            values["difficulty_auroc"] = difficulty_auroc(scale, residuals)
        return values


def _columns(values: np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    return array.reshape(len(array), -1)
