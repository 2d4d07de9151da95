"""The paper's distance-weighted k-nearest-neighbour regressor.

A prediction is the weighted mean of the targets of the k nearest training points, with
weights ``w_i = (1 / (1 + d_i)) ** p`` normalised to sum to one over the k neighbours
(``d_i`` the Euclidean distance). Unlike inverse-distance weighting, ``1 / (1 + d)`` stays
finite at ``d = 0``, so a query equal to a training point needs no special case. The
distance is taken on whatever inputs the estimator gets: in the study's pipeline those are
the standardized inputs.
"""

from __future__ import annotations

from numbers import Integral, Real
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.neighbors import NearestNeighbors
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data


class WeightedKNNRegressor(RegressorMixin, BaseEstimator):
    """k-nearest-neighbour regression with weights ``(1 / (1 + d)) ** weight_power``.

    Parameters
    ----------
    n_neighbors : int, default=5
        k, the number of neighbours averaged.
    weight_power : float, default=1.0
        p, the exponent of the weights; 0 gives the plain mean of the k neighbours.
    n_jobs : int or None, default=None
        Threads of the neighbour search (``sklearn.neighbors.NearestNeighbors``).

    Works with 1-D targets (predictions are 1-D) and 2-D targets (one column per output).
    """

    #: what each parameter accepts (scikit-learn's constraint language), checked when a
    #: study config is read
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "n_neighbors": [Interval(Integral, 1, None, closed="left")],
        "weight_power": [Interval(Real, None, None, closed="neither")],
        "n_jobs": [Integral, None],
    }

    def __init__(
        self, n_neighbors: int = 5, weight_power: float = 1.0, n_jobs: int | None = None
    ) -> None:
        self.n_neighbors = n_neighbors
        self.weight_power = weight_power
        self.n_jobs = n_jobs

    def fit(self, X, y):
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True, dtype=np.float64)
        n_samples = X.shape[0]
        if not isinstance(self.n_neighbors, int | np.integer) or self.n_neighbors < 1:
            raise ValueError(f"n_neighbors must be a positive integer, got {self.n_neighbors!r}")
        if self.n_neighbors > n_samples:
            raise ValueError(
                f"n_neighbors={self.n_neighbors} is more than the n_samples={n_samples} "
                "training samples"
            )
        if not np.isfinite(self.weight_power):
            raise ValueError(f"weight_power must be finite, got {self.weight_power!r}")
        # brute force (blocked distance matrices through BLAS) rather than the k-d tree
        # scikit-learn's "auto" picks for 12 inputs: on PeARL's 12,500 training rows and
        # 78,744 queries, 3.6 s against 6.2 s on one thread, with the same neighbours
        self.neighbors_ = NearestNeighbors(
            n_neighbors=self.n_neighbors, metric="euclidean", algorithm="brute", n_jobs=self.n_jobs
        ).fit(X)
        self.y_ = np.asarray(y, dtype=np.float64)
        return self

    def neighbor_weights(self, X) -> tuple[np.ndarray, np.ndarray]:
        """The normalised weights (n_queries, k) and the indices (n_queries, k) of the k
        training neighbours of each query row."""
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        distances, indices = self.neighbors_.kneighbors(X)
        # (1 / (1 + d)) ** p, taken in log space and shifted by the row maximum so that a
        # large p cannot underflow every weight of a row to zero before normalising.
        log_weights = -self.weight_power * np.log1p(distances)
        weights = np.exp(log_weights - log_weights.max(axis=1, keepdims=True))
        return weights / weights.sum(axis=1, keepdims=True), indices

    def predict(self, X):
        weights, indices = self.neighbor_weights(X)
        neighbours_y = self.y_[indices]  # (n_queries, k) or (n_queries, k, n_outputs)
        if neighbours_y.ndim == 2:
            return np.einsum("qk,qk->q", weights, neighbours_y)
        return np.einsum("qk,qko->qo", weights, neighbours_y)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags
