"""The naive references as scikit-learn regressors, so that a study runs them as
algorithms beside the learned models (``exogen.models.registry``).

They have no parameters to learn; they only remember the number of outputs, and predict
with the reference objects of ``exogen.references`` (their one implementation):

- ``ZeroDeltaRegressor`` (persistence, ``zero_delta``): nothing changes;
- ``SameStepRegressor`` (constant velocity, ``same_step``): the last step repeats. Its
  input ``X`` is the last step of each output (the study feeds it ``Samples.last_step``,
  never the target), column j for output j.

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

from exogen.references import ConstantVelocity, NaiveReference, Persistence


class _NaiveRegressor(RegressorMixin, BaseEstimator):
    """What both share: they learn only the output width from ``y``, and predict with
    their ``reference`` from the first ``n_outputs_`` columns of ``X``."""

    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {}
    reference: ClassVar[NaiveReference]

    def fit(self, X: np.ndarray, y: np.ndarray) -> _NaiveRegressor:
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True)
        self.n_outputs_ = 1 if y.ndim == 1 else y.shape[1]
        self._single_output = y.ndim == 1
        if self.reference.needs_last_step and self.n_features_in_ < self.n_outputs_:
            raise ValueError(
                f"{type(self).__name__} needs the last step of each of the {self.n_outputs_} "
                f"outputs as its inputs; got {self.n_features_in_} column(s)"
            )
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False)
        last_step = self._last_step(X)
        values = self.reference.predict(last_step, getattr(self, "horizon", 1))
        return values[:, 0] if self._single_output else values

    def _last_step(self, X: np.ndarray) -> np.ndarray:
        """The last step of each output: the first columns of ``X`` for a reference that
        reads it; for one that does not, an array of its shape (only the shape is read)."""
        if self.reference.needs_last_step:
            return X[:, : self.n_outputs_]
        return np.zeros((len(X), self.n_outputs_))

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.regressor_tags.poor_score = True  # a reference is not meant to fit y
        tags.target_tags.multi_output = True
        return tags


class ZeroDeltaRegressor(_NaiveRegressor):
    """Persistence: predicts no change of any output."""

    reference = Persistence()


class SameStepRegressor(_NaiveRegressor):
    """Constant velocity: ``horizon`` times the last step, read from the first
    ``n_outputs_`` columns of ``X`` (the last step of each output, in output order)."""

    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "horizon": [Interval(Integral, 1, None, closed="left")]
    }
    reference = ConstantVelocity()

    def __init__(self, horizon: int = 1) -> None:
        self.horizon = horizon
