"""The model recipe: how a model is fed and what it predicts, in one frozen record.

A ``ModelRecipe`` says which columns a model reads (the input columns and their history,
in which form), whether it also reads the last step of each output (constant velocity
does, and so does a model learning its residual), how many rows before a sample that
takes, what it predicts (the target and its horizon), the scaler's floor per input, and
the reference whose residual it learns (``exogen.models.residual.ResidualBase``), if any.

It is built once per algorithm and horizon when a study is resolved
(``exogen.evaluation.resolved``), is part of every unit's key (``key_fields``), and is
the one place that lays the features out: a study's fit and scores
(``sample_features``), its rollouts and a controller's stream (``features_at``), a
fitted model's predictions (``frame_features``), the model file (``to_dict`` /
``from_dict``) and the ONNX graph (``n_features``). "Features" means the columns of the
matrix the estimator is fed, in that order, and nothing else.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from exogen.data.schema import INPUTS, resolve_inputs
from exogen.errors import ExogenError
from exogen.models.registry import RESIDUAL_INFIX
from exogen.models.residual import RESIDUAL_BASES, ResidualBase, residual_base
from exogen.models.scaling import DEFAULT_MIN_STD
from exogen.samples import (
    DEFAULT_TARGET,
    HISTORY_FORMS,
    STEPS_PER_SECOND,
    TARGETS,
    RowMargin,
    Samples,
    build_features,
    build_samples,
    history_names,
    is_difference,
    model_inputs,
    output_names,
    output_quantities,
)

#: the model file's metadata fields that hold the recipe (``ModelRecipe.to_dict``)
RECIPE_FIELDS: tuple[str, ...] = (
    "inputs",
    "features",
    "reads",
    "residual_of",
    "outputs",
    "target",
    "history",
    "history_form",
    "horizon",
    "rows_before",
)
#: the name the features give the last step of the outputs (one entry for them all)
LAST_STEP = "last_step"
#: the layouts of the feature matrix, by (reads the last step, reads the inputs), as the
#: unit keys (``features``) and the model files (``reads``) name them
LAYOUTS: dict[tuple[bool, bool], str] = {
    (False, True): "inputs",
    (True, False): LAST_STEP,
    (True, True): "last_step+inputs",
}


@dataclass(frozen=True)
class ModelRecipe:
    """How a model is fed and what it predicts (see the module)."""

    #: the input columns, in order (``exogen.data.schema.INPUTS`` names)
    inputs: tuple[str, ...]
    target: str = DEFAULT_TARGET
    #: steps ahead the target looks
    horizon: int = 1
    #: earlier steps of every input the model reads, and their form
    history: int = 0
    history_form: str = "differences"
    #: whether the model reads the inputs (constant velocity reads only the last step)
    reads_inputs: bool = True
    #: whether the model reads the last step of each output, before the inputs
    reads_last_step: bool = False
    #: the reference whose residual the model learns (None: the model as registered)
    residual_of: ResidualBase | None = None

    def __post_init__(self) -> None:
        reason = self._inconsistency()
        if reason is not None:
            raise ValueError(reason)

    def _inconsistency(self) -> str | None:
        """Why the fields contradict each other or name what does not exist, or None."""
        if self.target not in TARGETS:
            return f"unknown target {self.target!r}; valid: {', '.join(TARGETS)}"
        if self.history_form not in HISTORY_FORMS:
            return f"unknown history form {self.history_form!r}; valid: {', '.join(HISTORY_FORMS)}"
        if self.horizon < 1 or self.history < 0:
            return f"horizon {self.horizon} and history {self.history}: need >= 1 and >= 0"
        if (self.reads_last_step, self.reads_inputs) not in LAYOUTS:
            return "a model reads the inputs, the last step, or both"
        base = self.residual_of
        if base is not None and base.needs_last_step != self.reads_last_step:
            return f"a residual model of {base.name!r} reads the last step only if it does"
        if base is not None and not self.reads_inputs:
            return f"a residual model of {base.name!r} reads the inputs"
        return None

    # ---- the layout ----------------------------------------------------------------

    @property
    def outputs(self) -> tuple[str, ...]:
        return output_names(self.target)

    @property
    def input_names(self) -> tuple[str, ...]:
        """The inputs and their history, as the study's samples name them."""
        return self.inputs + history_names(self.inputs, self.history, self.history_form)

    @property
    def feature_names(self) -> tuple[str, ...]:
        """The features in order: ``last_step`` (one entry for the last step of every
        output) if read, then the inputs and their history if read."""
        return ((LAST_STEP,) if self.reads_last_step else ()) + (
            self.input_names if self.reads_inputs else ()
        )

    @property
    def n_features(self) -> int:
        """The columns of the feature matrix."""
        steps = len(output_quantities(self.target)) if self.reads_last_step else 0
        return steps + (len(self.input_names) if self.reads_inputs else 0)

    @property
    def layout(self) -> str:
        """``inputs``, ``last_step`` or ``last_step+inputs`` (see ``LAYOUTS``)."""
        return LAYOUTS[(self.reads_last_step, self.reads_inputs)]

    @property
    def rows_before(self) -> int:
        """The earlier rows of its segment a row needs to be predicted."""
        return max(self.history, int(self.reads_last_step))

    @property
    def scale_floor(self) -> tuple[float, ...] | None:
        """The guarded scaler's floor per input: the device-unit floor for an input and a
        lagged value, that floor per step for a history difference (a channel that
        changes by less than half a unit per second is near-constant). None without
        differences (the scaler's own default for every input)."""
        if not self.history or self.history_form != "differences":
            return None
        per_step = DEFAULT_MIN_STD / STEPS_PER_SECOND
        return tuple(per_step if is_difference(n) else DEFAULT_MIN_STD for n in self.input_names)

    def result_name(self, algorithm: str) -> str:
        """How the results name the model of ``algorithm`` fed by this recipe: its name,
        or, learning a residual, both (``xgboost_res_same_step``)."""
        base = self.residual_of
        return algorithm if base is None else f"{algorithm}{RESIDUAL_INFIX}{base.name}"

    # ---- the features ----------------------------------------------------------------

    def features(self, inputs: np.ndarray | None, last_step: np.ndarray | None) -> np.ndarray:
        """The feature matrix from the ``inputs`` (with their history) and the
        ``last_step`` of each output: the last step first (see ``feature_names``)."""
        wanted = ((last_step, self.reads_last_step), (inputs, self.reads_inputs))
        parts = [part for part, read in wanted if read and part is not None]
        if len(parts) < self.reads_last_step + self.reads_inputs:
            raise ValueError(f"a model that reads {self.layout!r} lacks the last step")
        return parts[0] if len(parts) == 1 else np.hstack(parts)

    def sample_features(self, samples: Samples) -> np.ndarray:
        """The features of a study's ``samples``."""
        if self.reads_last_step and samples.last_step is None:
            raise ExogenError(
                f"participant {samples.participant}, task {samples.task}: the samples carry "
                "no last step (a study with same_step needs a margin of at least one row back)"
            )
        return self.features(samples.X, samples.last_step)

    def frame_features(self, frame: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        """The frame rows that have ``rows_before`` rows before them in their segment,
        and their features (no future row is needed)."""
        built = build_features(frame, **self._inputs_of, before=self.rows_before)
        return built.row, self.features(built.X, built.last_step)

    def samples(self, frame: pd.DataFrame, horizon: int, margin: RowMargin) -> Samples:
        """The samples of a frame of one task at ``horizon`` (``exogen.samples.
        build_samples``) with the inputs, history and target the model reads."""
        return build_samples(frame, **self._inputs_of, horizon=horizon, margin=margin)

    @property
    def _inputs_of(self) -> dict[str, Any]:
        """What the sample builders take of the recipe."""
        return {
            "inputs": self.inputs,
            "target": self.target,
            "history": self.history,
            "history_form": self.history_form,
        }

    def features_at(self, values: np.ndarray, now: int) -> np.ndarray:
        """The features at time ``now`` of trajectories of every input column (``INPUTS``
        order; (S, T, 12) for S trajectories): one row per trajectory, built by the
        function that built them for training (``exogen.samples.model_inputs``), so that a
        rollout or a stream is fed what the model was trained on."""
        inputs = last_step = None
        if self.reads_inputs:
            columns = self._positions[0]
            inputs = model_inputs(values[:, :, columns], now, self.history, self.history_form)
        if self.reads_last_step:
            steps = self._positions[1]
            last_step = values[:, now, steps] - values[:, now - 1, steps]
        return self.features(inputs, last_step)

    @functools.cached_property
    def _positions(self) -> tuple[list[int], list[int]]:
        """The positions in ``INPUTS`` of the inputs and of the outputs' quantities."""
        quantities = output_quantities(self.target)
        return [INPUTS.index(n) for n in self.inputs], [INPUTS.index(n) for n in quantities]

    def estimator(self, model: Any) -> Any:
        """``model``, or ``model`` learning the residual of ``residual_of``."""
        if self.residual_of is None:
            return model
        return self.residual_of.wrap(model, self.horizon, self.scale_floor)

    # ---- as plain values --------------------------------------------------------------

    def key_fields(self) -> dict[str, Any]:
        """The recipe as a unit's key describes it, in the names the keys had before the
        recipe existed, so that stored units keep their keys: ``features`` is the layout,
        the target is the data's (``DataIdentity.target``), and ``residual_of``, added
        later, is described only when set."""
        fields = {
            "horizon": self.horizon,
            "features": self.layout,
            "history": self.history,
            "history_form": self.history_form,
            "input_columns": list(self.inputs),
            "scale_floor": None if self.scale_floor is None else list(self.scale_floor),
        }
        if self.residual_of is not None:
            fields["residual_of"] = self.residual_of.name
        return fields

    def to_dict(self) -> dict[str, Any]:
        """The recipe as a model file's metadata holds it (JSON values; ``from_dict``
        reads it back)."""
        return {
            "inputs": list(self.inputs),
            "features": list(self.feature_names),
            "reads": self.layout,
            "residual_of": None if self.residual_of is None else self.residual_of.name,
            "outputs": list(self.outputs),
            "target": self.target,
            "history": self.history,
            "history_form": self.history_form,
            "horizon": self.horizon,
            "rows_before": self.rows_before,
        }

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ModelRecipe:
        """The recipe ``to_dict`` wrote; a ``ValueError`` naming the field that is missing,
        of the wrong type, or contradicts the others (the derived fields included)."""
        return _recipe_of(values)


def _field(values: Mapping[str, Any], name: str, kind: type | tuple[type, ...]) -> Any:
    """``values[name]``, which must be of ``kind`` (a bool is no integer here)."""
    if name not in values:
        raise ValueError(f"field {name!r} is missing")
    value = values[name]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is int):
        raise ValueError(f"field {name!r}: {value!r} is not of the type the recipe holds")
    return value


def _recipe_of(values: Mapping[str, Any]) -> ModelRecipe:
    """``ModelRecipe.from_dict``."""
    layout = _field(values, "reads", str)
    flags = {name: key for key, name in LAYOUTS.items()}
    if layout not in flags:
        raise ValueError(f"field 'reads': {layout!r}; valid: {', '.join(flags)}")
    base = values.get("residual_of")
    if base is not None and (not isinstance(base, str) or base not in RESIDUAL_BASES):
        raise ValueError(f"field 'residual_of': {base!r}; valid: {', '.join(RESIDUAL_BASES)}")
    names = _field(values, "inputs", list)
    if not names or not all(isinstance(n, str) for n in names):
        raise ValueError("field 'inputs': a list of input column names")
    try:
        inputs = resolve_inputs(list(names))
    except ExogenError as exc:
        raise ValueError(f"field 'inputs': {exc}") from None
    recipe = ModelRecipe(
        inputs=inputs,
        target=_field(values, "target", str),
        horizon=_field(values, "horizon", int),
        history=_field(values, "history", int),
        history_form=_field(values, "history_form", str),
        reads_last_step=flags[layout][0],
        reads_inputs=flags[layout][1],
        residual_of=None if base is None else residual_base(base),
    )
    derived = recipe.to_dict()
    for name in ("rows_before", "outputs", "features"):
        if name not in values:
            raise ValueError(f"field {name!r} is missing")
        if values[name] != derived[name]:
            raise ValueError(_derived_problem(name, values[name], recipe))
    return recipe


def _derived_problem(name: str, given: Any, recipe: ModelRecipe) -> str:
    """Why a derived field of a model file's recipe is not what the others give."""
    if name == "rows_before":
        return (
            f"rows_before {given!r} does not follow from history {recipe.history} and what "
            f"the model reads ({recipe.layout}): {recipe.rows_before}"
        )
    if name == "outputs":
        count = len(given) if isinstance(given, list) else given
        return (
            f"{count} output(s) for target {recipe.target!r}, which predicts "
            f"{len(recipe.outputs)}: {', '.join(recipe.outputs)}"
        )
    return (
        "field 'features' does not follow from the inputs, the history and what the model "
        f"reads ({recipe.layout})"
    )
