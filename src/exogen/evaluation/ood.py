"""How unlike the training inputs a sample is: an out-of-distribution score and flag.

The score is the mean Euclidean distance from a sample's model inputs, standardised
with the training set's mean and standard deviation (scikit-learn's ``StandardScaler``),
to its ``K_NEIGHBOURS`` nearest training samples (scikit-learn's ``NearestNeighbors``).
Chosen over a Mahalanobis distance because the training inputs of one task are far from
Gaussian (a few movement patterns, integrated angles that drift): a distance to the
nearest samples follows their shape, one covariance does not. It reads the training
inputs alone, never an output.

The flag's threshold is the conformal quantile at ``FLAG_LEVEL`` of the scores of the
calibration samples (the first half of the held-out folds of the training tasks,
``exogen.evaluation.conformal``): a new sample exchangeable with them is flagged with
probability at most ``1 - FLAG_LEVEL``. How well the score picks out the large errors is
its AUROC (scikit-learn's ``roc_auc_score``) for "error above the model's within-task
90th percentile": a sample's error is the root mean square over the outputs of its
residuals, each divided by that output's calibration RMS residual (outputs in different
units count alike), and the 90th percentile is of the calibration samples' errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from sklearn.metrics import roc_auc_score
from sklearn.neighbors import NearestNeighbors
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from exogen.evaluation.conformal import conformal_quantile

#: neighbours whose mean distance is the score
K_NEIGHBOURS = 5
#: a sample scoring above this conformal quantile of the calibration scores is flagged
FLAG_LEVEL = 0.95
#: a "large error" is above this quantile of the calibration samples' errors
LARGE_ERROR_QUANTILE = 0.9


@dataclass(frozen=True)
class OodReference:
    """The training inputs, standardised and indexed for nearest-neighbour queries."""

    scaler: StandardScaler
    neighbours: NearestNeighbors

    @classmethod
    def fit(cls, X: np.ndarray) -> OodReference:
        scaler = StandardScaler().fit(X)
        k = min(K_NEIGHBOURS, len(X))
        return cls(scaler, NearestNeighbors(n_neighbors=k).fit(scaler.transform(X)))

    def score(self, X: np.ndarray) -> np.ndarray:
        """Per sample, the mean distance to its nearest training samples."""
        distances, _ = self.neighbours.kneighbors(self.scaler.transform(X))
        return distances.mean(axis=1)

    def as_pipeline(self) -> Pipeline:
        """The reference as one scikit-learn object (for a model file)."""
        return Pipeline([("scale", self.scaler), ("neighbours", self.neighbours)])

    @classmethod
    def from_pipeline(cls, pipeline: Pipeline) -> OodReference:
        return cls(pipeline.named_steps["scale"], pipeline.named_steps["neighbours"])


@dataclass(frozen=True)
class ErrorScale:
    """What the calibration samples say about the model's errors: each output's RMS
    residual, and the ``LARGE_ERROR_QUANTILE`` of the samples' scaled errors."""

    rms: np.ndarray
    large: float

    @classmethod
    def of(cls, residuals: np.ndarray) -> ErrorScale:
        rms = np.sqrt(np.mean(residuals**2, axis=0))
        rms = np.where(rms > 0, rms, 1.0)
        errors = _scaled_errors(residuals, rms)
        return cls(rms, float(np.quantile(errors, LARGE_ERROR_QUANTILE)))

    def is_large(self, residuals: np.ndarray) -> np.ndarray:
        return _scaled_errors(residuals, self.rms) > self.large


def _scaled_errors(residuals: np.ndarray, rms: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((residuals / rms) ** 2, axis=1))


def flag_threshold(calibration_scores: np.ndarray) -> float:
    """The score above which a sample is flagged (see the module)."""
    return float(conformal_quantile(calibration_scores, FLAG_LEVEL)[0])


def ood_stats(
    scores: np.ndarray, threshold: float, residuals: np.ndarray, scale: ErrorScale
) -> dict[str, Any]:
    """On one test set: its size, how many samples are flagged, how many have a large
    error, and the score's AUROC for the large errors (NaN when all or none are)."""
    large = scale.is_large(residuals)
    both = 0 < large.sum() < len(large)
    return {
        "n": len(scores),
        "flagged": int(np.sum(scores > threshold)),
        "large_errors": int(large.sum()),
        "auroc": float(roc_auc_score(large, scores)) if both else float("nan"),
    }
