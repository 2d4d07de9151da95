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
from exogen.evaluation.ood import ErrorScale, OodReference, flag_threshold, ood_stats


@dataclass(frozen=True)
class Trust:
    """The calibration of one fitted model: interval half-widths per level, the training
    inputs' nearest-neighbour reference, its flag threshold and the error scale."""

    calibration: Calibration
    reference: OodReference
    threshold: float
    scale: ErrorScale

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
        """The statistics of one test set: ``intervals`` (``IntervalStats``) and ``ood``."""
        residuals = _columns(truth) - _columns(predicted)
        return {
            "intervals": IntervalStats.of(truth, predicted, self.calibration).to_dict(),
            "ood": ood_stats(self.reference.score(X), self.threshold, residuals, self.scale),
        }


def _columns(values: np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    return array.reshape(len(array), -1)
