"""A fitted model as a scikit-learn regressor: ``EstimatorApi``, the mixin of
``FittedModel``.

scikit-learn's tools (``clone``, ``is_regressor``, ``cross_val_score``,
``GridSearchCV``) need an estimator's parameters, its tags and ``fit``. A
``FittedModel``'s parameters are what defines it before it is fitted: ``estimator``
(the scikit-learn pipeline its registry builds; its own parameters are
``estimator__<step>__<name>``) and ``recipe`` (what it reads and predicts: the columns of
its feature rows, ``model.metadata["features"]``, and of its outputs). Its training
record and OOD reference are what fitting produced, so ``sklearn.base.clone`` gives a
model without them: the same parameters, an unfitted pipeline, as scikit-learn defines a
clone. Such a copy takes ``set_params`` and ``fit(X, y)`` on feature rows as any
estimator does. A model of ``exogen.fit_model`` or ``exogen.load_model`` keeps the
parameters and the fit its metadata records: ``set_params`` and ``fit`` on it are one
``ConfigError`` line pointing at ``clone``, since a model file must say what the model
is.

``score(X, y)`` is scikit-learn's R^2 (a float); the skill against a naive reference
that ``score`` returned before is ``skill``. ``simulate`` takes a canonical frame and a
horizon (rollouts from recorded rows, ``exogen.experiments.applied``) or an initial
state and the actions of every step (``exogen.experiments.simulation``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from exogen.errors import ConfigError, DataError
from exogen.experiments import applied
from exogen.experiments.simulation import simulate_from
from exogen.models.recipe import ModelRecipe
from exogen.samples import RowMargin, output_quantities

#: the training record of a model that has none (an unfitted copy, or one fitted by
#: ``fit(X, y)``): nothing says on what it was trained
NO_RECORD = "{}"
#: the parameters of a ``FittedModel``, as its constructor names them
PARAMS: tuple[str, ...] = ("estimator", "recipe")


class Fitted(Protocol):
    """What the mixin reads of a ``FittedModel``."""

    estimator: Any
    recipe: ModelRecipe
    record_json: str
    _streams: dict[str, Any]

    @property
    def metadata(self) -> Mapping[str, Any]: ...

    def predict(self, X: Any) -> Any: ...

    def predict_features(self, values: np.ndarray) -> np.ndarray: ...


class EstimatorApi(RegressorMixin, BaseEstimator):
    """scikit-learn's estimator interface of ``FittedModel`` (see the module docstring).

    ``BaseEstimator`` brings ``clone``'s default (which builds
    ``type(model)(estimator=..., recipe=...)`` from ``get_params``) and the HTML
    display, ``RegressorMixin`` the regressor's tags; the tags add that every output is
    predicted at once."""

    def __setattr__(self, name: str, value: Any) -> None:
        """A field is set once, by the constructor (a frozen dataclass would refuse
        every attribute, and scikit-learn's model selection sets one of its own on the
        estimators it fits, its callback context)."""
        _refuse_field(self, name)
        object.__setattr__(self, name, value)

    def __delattr__(self, name: str) -> None:
        _refuse_field(self, name)
        object.__delattr__(self, name)

    def get_params(self: Fitted, deep: bool = True) -> dict[str, Any]:
        """``estimator`` and ``recipe``; with ``deep``, the estimator's own parameters
        too, as ``estimator__<name>``."""
        params: dict[str, Any] = {"estimator": self.estimator, "recipe": self.recipe}
        if deep and hasattr(self.estimator, "get_params"):
            nested = self.estimator.get_params(deep=True)
            params.update({f"estimator__{name}": value for name, value in nested.items()})
        return params

    def set_params(self: Fitted, **params: Any) -> Any:
        """Set ``estimator``, ``recipe`` or ``estimator__<name>`` of a model without a
        training record (``sklearn.base.clone(model)``); the model itself."""
        if not params:
            return self
        if has_record(self):
            raise ConfigError(
                "set_params: a model of fit_model or load_model keeps the parameters its "
                "metadata records; set them on an unfitted copy and fit that: "
                "sklearn.base.clone(model).set_params(...).fit(X, y)"
            )
        nested: dict[str, Any] = {}
        for key, value in params.items():
            name, _, inner = key.partition("__")
            if name not in PARAMS or (inner and name != "estimator"):
                raise ConfigError(
                    f"set_params: {key!r} is not a parameter of the model; valid: "
                    f"{', '.join(PARAMS)}, estimator__<name> (model.get_params())"
                )
            if inner:
                nested[inner] = value
            else:
                object.__setattr__(self, name, value)  # a field: set once, but for this
        if nested:
            self.estimator.set_params(**nested)
        self._streams.clear()
        return self

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = False
        return tags

    def __sklearn_is_fitted__(self: Fitted) -> bool:
        """Whether the pipeline is fitted (scikit-learn's ``check_is_fitted`` asks)."""
        try:
            check_is_fitted(self.estimator)
        except NotFittedError:
            return False
        return True

    def fit(self: Fitted, X: Any, y: Any) -> Any:
        """Fit the pipeline of a model without a training record on feature rows ``X``
        (the columns ``model.metadata["features"]`` names, in that order) and outputs
        ``y`` (one column per ``model.metadata["outputs"]``); the model itself."""
        if has_record(self):
            raise ConfigError(
                "fit: a model of fit_model or load_model keeps the fit its metadata "
                "records; fit an unfitted copy: sklearn.base.clone(model).fit(X, y)"
            )
        values = feature_rows(X, self.recipe, "fit")
        self.estimator.fit(values, checked_outputs(y, len(values), self.recipe))
        self._streams.clear()
        return self

    def score(self: Fitted, X: Any, y: Any = None, sample_weight: Any = None) -> float:
        """R^2 (a float; 1 is perfect, 0 no better than the mean), as scikit-learn's
        ``RegressorMixin.score``: of feature rows ``X`` against outputs ``y``, averaged
        uniformly over the outputs; or, given a canonical task frame and no ``y``, of
        the frame's samples at the model's horizon (``skill(X, reference=None).r2``).
        The skill against a naive reference is ``skill``."""
        if is_task_frame(X, self.recipe):
            if y is not None or sample_weight is not None:
                raise ConfigError(
                    "score: a canonical task frame holds its recorded outputs; give no y "
                    "and no sample_weight with it (or give feature rows and y)"
                )
            return float(applied.score(self, X, reference=None).r2)
        if y is None:
            raise ConfigError(
                "argument 'y': score of feature rows X takes their recorded outputs y (or "
                "give a canonical task frame alone)"
            )
        values = feature_rows(X, self.recipe, "score")
        truth = checked_outputs(y, len(values), self.recipe)
        return float(RegressorMixin.score(self, values, truth, sample_weight))

    def samples_xy(self: Fitted, frame: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        """The feature rows ``X`` and recorded outputs ``y`` of the samples of a canonical
        frame (one task or several) that ``score(frame)`` scores: the rows with the
        model's history, a row before them and ``horizon`` rows ahead in their block;
        what scikit-learn's tools take (``cross_val_score(clone(model), X, y)``)."""
        recipe = self.recipe
        signals = [*recipe.inputs, *output_quantities(recipe.target)]
        margin = RowMargin(before=max(recipe.rows_before, 1), after=recipe.horizon)
        parts = applied.task_frames(frame, signals, "samples_xy")
        built = [recipe.samples(part, recipe.horizon, margin) for part in parts]
        X = np.concatenate([recipe.sample_features(samples) for samples in built])
        return X, np.concatenate([samples.Y for samples in built])

    def skill(
        self: Fitted,
        frame: pd.DataFrame,
        *,
        reference: str | None = "same_step",
        horizon: int | None = None,
    ) -> applied.Score:
        """Skill against ``reference`` and R^2 on ``frame``, as fractions (scikit-learn's
        convention; ``Score.percent`` gives the paper's): ``exogen.score`` (its
        examples), what ``score(frame)`` returned before it became scikit-learn's."""
        return applied.score(self, frame, reference=reference, horizon=horizon)

    def simulate(
        self: Fitted,
        x0: Any,
        actions: Any = None,
        *,
        horizon: int | None = None,
        stride: int = 1,
    ) -> pd.DataFrame:
        """Roll the one-step model forward on its own predicted states, in one of two
        forms:

        - ``simulate(frame, horizon, stride=1)``: from every ``stride``-th recorded row
          of a canonical frame, ``horizon`` steps with the recorded thresholds and
          efforts (``exogen.experiments.applied.simulate``: a row per start and step);
        - ``simulate(x0, actions)``: from any initial state ``x0`` (the 4 states, or the
          first rows of them the model's history needs) with the thresholds and efforts
          ``actions`` of every step, as pysindy's ``simulate(x0, t, u)``
          (``exogen.experiments.simulation.simulate_from``: a row per step).

        A single value as the second argument (or ``horizon=``) is the first form.

        Examples
        --------
        Persistence (``zero_delta``) predicts no change, so its state stays at ``x0``:

        >>> import exogen
        >>> small = {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}
        >>> config = exogen.build_config({"dataset": small})
        >>> still = exogen.fit_model("zero_delta", participant=1, tasks=["H"], config=config)
        >>> free = still.simulate([40.0, 0.0, -5.0, 0.0], [[30, 30, 30, 30, 5, 5, 5, 5]] * 3)
        >>> free["step"].tolist(), free["simulated"].tolist(), free["elbow_angle"].tolist()
        ([0, 1, 2, 3], [False, True, True, True], [40.0, 40.0, 40.0, 40.0])
        """
        if horizon is not None or actions is None or np.ndim(actions) == 0:
            if horizon is not None and actions is not None:
                raise ConfigError("simulate: give the horizon once (second argument or horizon=)")
            steps = horizon if horizon is not None else actions
            return applied.simulate(self, x0, steps, stride=stride)
        if stride != 1:
            raise ConfigError(
                "field 'stride': simulate(x0, actions) rolls out one path, one step per row "
                "of actions; a stride is for simulate(frame, horizon, stride=...)"
            )
        return simulate_from(self, x0, actions)


def _refuse_field(model: Any, name: str) -> None:
    """A ``FrozenInstanceError`` for a dataclass field of ``model`` already set."""
    if name in getattr(model, "__dataclass_fields__", ()) and name in model.__dict__:
        raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")


def has_record(model: Fitted) -> bool:
    """Whether ``model`` carries a training record (fitted by ``fit_model``, or loaded)."""
    return model.record_json != NO_RECORD


def require_record(model: Fitted, entry: str) -> None:
    """A ``ConfigError`` if ``model`` has no training record: ``entry`` (saving, a file's
    labels, an export) needs what the record says."""
    if not has_record(model):
        raise ConfigError(
            f"{entry}: the model has no training record (a copy made by sklearn.base.clone, "
            "fitted or not by fit(X, y)); train it with exogen.fit_model"
        )


def is_task_frame(X: Any, recipe: ModelRecipe) -> bool:
    """Whether ``X`` is a canonical task frame rather than feature rows: a ``DataFrame``
    whose columns are not exactly the model's features, in order."""
    return isinstance(X, pd.DataFrame) and list(X.columns) != list(recipe.feature_names)


def feature_rows(X: Any, recipe: ModelRecipe, entry: str) -> np.ndarray:
    """``X`` as feature rows: a 2-D array (or a frame of the feature columns) of finite
    numbers, one column per feature."""
    n = recipe.n_features
    wanted = (
        f"{entry} takes a canonical task frame (a pandas DataFrame, as load_task gives it) "
        f"or feature rows, a 2-D array of the {n} features in the order "
        "model.metadata['features'] names"
    )
    return _finite(X, "X", lambda a: a.ndim == 2 and a.shape[1] == n, wanted)


def checked_outputs(y: Any, n_rows: int, recipe: ModelRecipe) -> np.ndarray:
    """``y`` as one row per feature row and one column per output (1-D with one
    output), finite numbers."""
    n = len(recipe.outputs)
    shapes = {(n_rows, n), (n_rows,)} if n == 1 else {(n_rows, n)}
    wanted = f"one row per row of X ({n_rows}) and one column per output ({n}: "
    values = _finite(y, "y", lambda a: a.shape in shapes, wanted + ", ".join(recipe.outputs) + ")")
    return values.reshape(n_rows, n)


def _finite(
    value: Any, argument: str, fits: Callable[[np.ndarray], bool], wanted: str
) -> np.ndarray:
    """``value`` as an array of floats that ``fits`` and holds finite numbers only: a
    ``ConfigError`` saying what is ``wanted``, or a ``DataError``."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        array = np.empty(0)
    if not fits(array):
        raise ConfigError(f"argument {argument!r}: {wanted}; got {_kind(value)}")
    if not np.all(np.isfinite(array)):
        raise DataError(f"argument {argument!r}: finite values only (NaN or infinity given)")
    return array


def _kind(value: Any) -> str:
    name = type(value).__name__
    shape = getattr(value, "shape", None)
    return f"{name} of shape {tuple(shape)}" if shape is not None else name
