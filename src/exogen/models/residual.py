"""Residual models: a regressor that learns only what a reference predictor misses.

``ResidualRegressor(estimator, reference)`` fits ``reference`` to ``(X, y)``, then
``estimator`` to the residual ``y - reference.predict(X)``, and predicts the sum of both.
A regressor then starts from constant velocity (``same_step``) or from a linear model
(``ridge``) and has only the correction to learn: trees cannot extrapolate a velocity, and
KNN averages neighbours, so neither rediscovers ``h * last_step`` from 36 inputs on a
task it never saw (``docs/forecasting.md``, "Residual models").

Why one ``X`` with leading columns: scikit-learn's ``fit`` and ``predict`` take one
``X``, but constant velocity reads the last step of each output, which is not among a
regressor's inputs (without history there is none, and scaled differences are not it).
So for ``same_step`` the study feeds ``[last_step | inputs]`` (``LAST_STEP_AND_INPUTS``,
built by ``stack_features``) and ``reference_columns="outputs"`` says where to split: the
reference reads the first columns, one per output of ``y``, the estimator the rest. With
``reference_columns=None`` both read every column (``ridge`` reads the regressor's own
inputs). The wrapper stays a plain estimator (``clone``, ``get_params``, skops files), and
a rollout feeds it the same layout at every step.

``reference_model`` builds the references a study may name: ``same_step`` is the
registry's ``SameStepRegressor`` at the unit's horizon; ``ridge`` is the registry's ridge
pipeline (the same guarded scaler) with ``RidgeCV`` choosing alpha from the registry's
ridge grid by contiguous ``RIDGE_INNER_FOLDS``-fold CV on the model's training data only
(scored by R^2 averaged over the outputs, as the study's tuning is), never on test data.
"""

from __future__ import annotations

from numbers import Integral
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.linear_model import RidgeCV
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from exogen.models.registry import build_model, get_spec

#: what a residual-of-``same_step`` model reads: the last step of each output, then the
#: study's inputs
LAST_STEP_AND_INPUTS = "last_step+inputs"
#: the contiguous inner folds of the ridge reference's choice of alpha (the study's
#: default ``tuning.inner_folds``)
RIDGE_INNER_FOLDS = 3


class ResidualRegressor(RegressorMixin, BaseEstimator):
    """``reference``'s prediction plus ``estimator``'s prediction of what it misses.

    ``reference_columns``: how many leading columns of ``X`` only the reference reads
    (the estimator reads the others): a number, ``"outputs"`` (one per output of ``y``:
    the last step of each output), or None: both read every column."""

    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "estimator": [HasMethods(["fit", "predict"])],
        "reference": [HasMethods(["fit", "predict"])],
        "reference_columns": [
            Interval(Integral, 1, None, closed="left"),
            StrOptions({"outputs"}),
            None,
        ],
    }

    def __init__(
        self, estimator: Any, reference: Any, reference_columns: int | str | None = None
    ) -> None:
        self.estimator = estimator
        self.reference = reference
        self.reference_columns = reference_columns

    def fit(self, X: np.ndarray, y: np.ndarray) -> ResidualRegressor:
        self._validate_params()
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True)
        y = np.asarray(y, dtype=np.float64)
        self.n_reference_columns_ = self._reference_width(y)
        if self.n_reference_columns_ is not None and self.n_reference_columns_ >= X.shape[1]:
            raise ValueError(
                f"ResidualRegressor: reference_columns={self.reference_columns} leaves no "
                f"column of the {X.shape[1]} for the estimator"
            )
        for_reference, for_estimator = self._split(X)
        self.reference_ = clone(self.reference).fit(for_reference, y)
        baseline = np.asarray(self.reference_.predict(for_reference)).reshape(y.shape)
        self.estimator_ = clone(self.estimator).fit(for_estimator, y - baseline)
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False)
        for_reference, for_estimator = self._split(X)
        baseline = np.asarray(self.reference_.predict(for_reference), dtype=np.float64)
        correction = np.asarray(self.estimator_.predict(for_estimator), dtype=np.float64)
        return baseline + correction.reshape(baseline.shape)

    def _reference_width(self, y: np.ndarray) -> int | None:
        if self.reference_columns == "outputs":
            return 1 if y.ndim == 1 else y.shape[1]
        return None if self.reference_columns is None else int(self.reference_columns)

    def _split(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        width = self.n_reference_columns_
        return (X, X) if width is None else (X[:, :width], X[:, width:])

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags


def stack_features(
    reads: str, inputs: np.ndarray | None, last_step: np.ndarray | None
) -> np.ndarray:
    """What a model that reads ``reads`` is fed: the ``inputs``, the ``last_step`` of
    each output, or both (``LAST_STEP_AND_INPUTS``: the last step first)."""
    wanted = {
        "inputs": (inputs,),
        "last_step": (last_step,),
        LAST_STEP_AND_INPUTS: (last_step, inputs),
    }[reads]
    parts = [part for part in wanted if part is not None]
    if len(parts) < len(wanted):
        raise ValueError(f"a model that reads {reads!r} lacks the last step or the inputs")
    return parts[0] if len(parts) == 1 else np.hstack(parts)


def reference_model(
    name: str, horizon: int, column_min_std: tuple[float, ...] | None = None
) -> Any:
    """An unfitted reference of ``name`` at ``horizon`` (see the module docstring);
    ``column_min_std`` is the unit's scaler floor per input (ridge only)."""
    if name == "same_step":
        return build_model("same_step", {"horizon": horizon})
    if name != "ridge":
        raise ValueError(f"no residual reference {name!r}; valid: same_step, ridge")
    alphas = list(get_spec("ridge").tune_grid["alpha"])
    model = build_model("ridge")
    model.set_params(model=RidgeCV(alphas=alphas, cv=RIDGE_INNER_FOLDS))
    if column_min_std is not None:
        model.set_params(scale__column_min_std=column_min_std)
    return model


def residual_model(
    estimator: Any,
    name: str,
    horizon: int,
    column_min_std: tuple[float, ...] | None = None,
) -> ResidualRegressor:
    """``estimator`` learning the residual of the reference ``name``: for ``same_step``
    it is fed ``[last_step | inputs]``, the last step the reference's."""
    return ResidualRegressor(
        estimator,
        reference_model(name, horizon, column_min_std),
        reference_columns="outputs" if name == "same_step" else None,
    )


def reads_of(features: str, residual_of: str | None) -> str:
    """What a model reads: its registry spec's ``features``, or ``LAST_STEP_AND_INPUTS``
    when it learns the residual of ``same_step``."""
    return LAST_STEP_AND_INPUTS if residual_of == "same_step" else features
