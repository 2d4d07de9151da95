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
So a model on a base that ``needs_last_step`` is fed ``[last_step | inputs]`` (the layout
its ``exogen.models.recipe.ModelRecipe`` builds) and ``reference_columns="outputs"`` says
where to split: the reference reads the first columns, one per output of ``y``, the
estimator the rest. With ``reference_columns=None`` both read every column (``ridge``
reads the regressor's own inputs). The wrapper stays a plain estimator (``clone``,
``get_params``, skops files), and a rollout feeds it the same layout at every step.

The bases a study may name (``residual_of``) are the ``ResidualBase`` objects of
``RESIDUAL_BASES``: ``same_step`` is the registry's ``SameStepRegressor`` at the model's
horizon; ``ridge`` is the registry's ridge pipeline (the same guarded scaler) with
``RidgeCV`` choosing alpha from the registry's ridge grid by contiguous
``RIDGE_INNER_FOLDS``-fold CV on the model's training data only (scored by R^2 averaged
over the outputs, as the study's tuning is), never on test data. A new base is one
subclass of ``ResidualBase`` added to ``RESIDUAL_BASES``.
"""

from __future__ import annotations

from numbers import Integral
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.linear_model import RidgeCV
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from exogen.errors import UnknownNameError
from exogen.models.registry import build_model, get_spec
from exogen.references import ConstantVelocity, OnePerClass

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


class ResidualBase(OnePerClass):
    """What a residual model starts from: a reference whose prediction it adds to its own
    correction. ``needs_last_step``: the reference reads the last step of each output,
    fed as the leading columns of ``X`` (``reference_columns="outputs"``); otherwise it
    reads the regressor's own inputs."""

    #: how configs (``residual_of``), results (``<algorithm>_res_<name>``) and model
    #: files name it
    name: ClassVar[str]
    needs_last_step: ClassVar[bool]

    def reference(self, horizon: int, column_min_std: tuple[float, ...] | None) -> Any:
        """The unfitted reference estimator of a model at ``horizon`` (``column_min_std``:
        the unit's scaler floor per input)."""
        raise NotImplementedError

    def wrap(
        self, estimator: Any, horizon: int, column_min_std: tuple[float, ...] | None = None
    ) -> ResidualRegressor:
        """``estimator`` learning the residual of this base."""
        return ResidualRegressor(
            estimator,
            self.reference(horizon, column_min_std),
            reference_columns="outputs" if self.needs_last_step else None,
        )


class ConstantVelocityBase(ResidualBase):
    """Constant velocity (``exogen.references.ConstantVelocity``, as the registry's
    ``same_step`` regressor at the model's horizon)."""

    name = ConstantVelocity.name
    needs_last_step = ConstantVelocity.needs_last_step

    def reference(self, horizon: int, column_min_std: tuple[float, ...] | None) -> Any:
        return build_model(self.name, {"horizon": horizon})


class RidgeBase(ResidualBase):
    """The registry's ridge pipeline (the same guarded scaler) with ``RidgeCV`` choosing
    alpha from the registry's ridge grid on the model's training data only."""

    name = "ridge"
    needs_last_step = False

    def reference(self, horizon: int, column_min_std: tuple[float, ...] | None) -> Any:
        alphas = list(get_spec("ridge").tune_grid["alpha"])
        model = build_model("ridge")
        model.set_params(model=RidgeCV(alphas=alphas, cv=RIDGE_INNER_FOLDS))
        if column_min_std is not None:
            model.set_params(scale__column_min_std=column_min_std)
        return model


#: every residual base by name (``residual_of``); a new one is a ``ResidualBase`` here
RESIDUAL_BASES: dict[str, ResidualBase] = {
    base.name: base for base in (ConstantVelocityBase(), RidgeBase())
}


def residual_base(name: str) -> ResidualBase:
    """The residual base ``name``; ``UnknownNameError`` lists the valid ones."""
    try:
        return RESIDUAL_BASES[name]
    except KeyError:
        raise UnknownNameError("residual base", name, tuple(RESIDUAL_BASES)) from None
