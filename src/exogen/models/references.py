"""Naive reference predictors: what a learned model must beat to be worth having.

Both are scikit-learn regressors without parameters to learn; they only remember the
number of outputs. They predict the change of the outputs ``h`` steps ahead:

- ``ZeroDeltaRegressor`` (persistence): nothing changes, ``x[t+h] - x[t] = 0``;
- ``SameStepRegressor`` (constant velocity): the last step repeats,
  ``x[t+h] - x[t] = h * (x[t] - x[t-1])``. Its input ``X`` is the last step of each output
  (the study feeds it ``Samples.last_step``, never the target), column j for output j.

On 20 Hz Kalman-filtered states both are hard to beat at short horizons, which is why the
study reports skill against them (``docs/forecasting.md``).
"""

from __future__ import annotations

from numbers import Integral
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data


class _NaiveRegressor(RegressorMixin, BaseEstimator):
    """What both references share: they learn only the output width from ``y``."""

    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {}

    def fit(self, X: np.ndarray, y: np.ndarray) -> _NaiveRegressor:
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True)
        self.n_outputs_ = 1 if y.ndim == 1 else y.shape[1]
        self._single_output = y.ndim == 1
        return self

    def _shape(self, values: np.ndarray) -> np.ndarray:
        return values[:, 0] if self._single_output else values

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.regressor_tags.poor_score = True  # a reference is not meant to fit y
        tags.target_tags.multi_output = True
        return tags


class ZeroDeltaRegressor(_NaiveRegressor):
    """Persistence: predicts no change of any output."""

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False)
        return self._shape(np.zeros((len(X), self.n_outputs_)))


class SameStepRegressor(_NaiveRegressor):
    """Constant velocity: ``horizon`` times the last step, read from the first
    ``n_outputs_`` columns of ``X`` (the last step of each output, in output order)."""

    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "horizon": [Interval(Integral, 1, None, closed="left")]
    }

    def __init__(self, horizon: int = 1) -> None:
        self.horizon = horizon

    def fit(self, X: np.ndarray, y: np.ndarray) -> SameStepRegressor:
        super().fit(X, y)
        if self.n_features_in_ < self.n_outputs_:
            raise ValueError(
                f"SameStepRegressor needs the last step of each of the {self.n_outputs_} "
                f"outputs as its inputs; got {self.n_features_in_} column(s)"
            )
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False)
        return self._shape(self.horizon * X[:, : self.n_outputs_])
