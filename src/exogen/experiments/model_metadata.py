"""A model file's metadata, checked when it is loaded: its recipe, its training record,
and both against the estimator.

The metadata is the model's recipe (``ModelRecipe.to_dict``: what it reads and
predicts) and its training record (algorithm, parameters, participant, tasks, samples,
config, data; ``exogen.experiments.fitted``), written at save time from the frozen
objects a ``FittedModel`` holds. A field edited by hand, or damaged, would otherwise
surface as a numpy or pandas error deep inside ``predict``, or, worse, as a file that
verifies and says what the model is not. So a file is refused (a ``DataError`` naming
the file and the field) unless:

- the recipe reads back (``ModelRecipe.from_dict``: types, valid values, and the derived
  fields following from the others);
- the record agrees with itself: the config it was fitted with names its algorithm and
  parameters, participant, tasks, target, inputs, history and residual base, and
  contains its horizon; its training data are its participant's tasks;
- the estimator is what the metadata says (``check_estimator``): the registered class of
  the algorithm with the recorded parameters (and the recipe's horizon where the
  algorithm takes one), the residual base's reference at that horizon, as many features
  as the recipe lays out, one prediction per output of the target.

What the estimator does not hold (the horizon of a model without a horizon parameter,
the names of the tasks) rests on the record's agreement with its config and on the
checksum (``exogen.experiments.model_file``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StrictInt, StrictStr, ValidationError

from exogen.data.schema import resolve_inputs
from exogen.errors import DataError, ExogenError
from exogen.models.recipe import ModelRecipe
from exogen.models.registry import MODELS
from exogen.models.residual import ResidualRegressor
from exogen.store.unit_store import canonical

Names = Annotated[list[StrictStr], Field(min_length=1)]


class CalibrationFields(BaseModel):
    """What ``FittedModel.predict_interval`` reads of a calibrated model's metadata."""

    model_config = ConfigDict(extra="allow", frozen=True)

    n: Annotated[StrictInt, Field(ge=1)]
    half_widths: Annotated[
        dict[StrictStr, list[Annotated[float, Field(ge=0)]]], Field(min_length=1)
    ]
    ood_threshold: Annotated[float, Field(ge=0)]


class DataEntry(BaseModel):
    """One training task of the record (``training_data``)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    participant: StrictInt
    task: StrictStr


class RecordFields(BaseModel):
    """The training record's fields that are checked (others are kept as they are)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    algorithm: StrictStr
    params: dict[StrictStr, Any]
    resolved_params: dict[StrictStr, Any]
    participant: StrictInt
    tasks: Names
    n_train: Annotated[StrictInt, Field(ge=1)]
    n_train_available: Annotated[StrictInt, Field(ge=1)]
    training_data: list[DataEntry]
    config: dict[StrictStr, Any]
    #: a model fitted with ``intervals`` (``exogen.experiments.fit_trust``); None: without
    calibration: CalibrationFields | None = None


def check_metadata(path: Path, metadata: Mapping[str, Any]) -> ModelRecipe:
    """The recipe of ``metadata``; a ``DataError`` if it, or the record beside it, is
    not one a model can be applied with, or they contradict each other."""
    try:
        recipe = ModelRecipe.from_dict(metadata)
    except ValueError as exc:
        raise DataError(f"model metadata: {exc}", file=path) from None
    try:
        record = RecordFields(**metadata)
    except ValidationError as exc:
        error = exc.errors()[0]
        field = ".".join(str(part) for part in error["loc"])
        raise DataError(
            f"model metadata field {field!r}: {error['msg']} (got {error.get('input')!r})",
            file=path,
        ) from None
    reason = _calibration_problem(recipe, record) or _config_problem(recipe, record)
    if reason is not None:
        raise DataError(f"model metadata: {reason}", file=path)
    return recipe


def _calibration_problem(recipe: ModelRecipe, record: RecordFields) -> str | None:
    widths = record.calibration.half_widths if record.calibration else {}
    if any(len(values) != len(recipe.outputs) for values in widths.values()):
        return f"field 'calibration.half_widths': one width per output ({len(recipe.outputs)})"
    return None


def _config_problem(recipe: ModelRecipe, record: RecordFields) -> str | None:
    """Why the record contradicts the config it was fitted with, or itself, or None."""
    config = record.config
    try:
        inputs = resolve_inputs(config.get("inputs", "paper"))
    except (ExogenError, TypeError, ValueError):
        inputs = None
    base = None if recipe.residual_of is None else recipe.residual_of.name
    algorithms = config.get("algorithms")
    wanted = {
        "algorithms": (
            list(algorithms) if isinstance(algorithms, dict) else algorithms,
            [record.algorithm],
        ),
        "participants": (config.get("participants"), [record.participant]),
        "tasks": (config.get("tasks"), record.tasks),
        "target": (config.get("target"), recipe.target),
        "inputs": (inputs, recipe.inputs),
        "history": (config.get("history"), recipe.history),
        "history_form": (config.get("history_form"), recipe.history_form),
    }
    for name, (found, expected) in wanted.items():
        if found != expected:
            return f"field 'config.{name}' is {found!r}, the model's is {expected!r}"
    horizons = config.get("horizons")
    if not isinstance(horizons, list) or recipe.horizon not in horizons:
        return f"horizon {recipe.horizon} is not among the config's horizons {horizons!r}"
    if base is not None and config.get("residual_of") != base:
        return f"residual_of {base!r}, the config's is {config.get('residual_of')!r}"
    data = [(entry.participant, entry.task) for entry in record.training_data]
    if data != [(record.participant, task) for task in record.tasks]:
        return f"field 'training_data' holds {data}, not participant {record.participant}'s tasks"
    if record.n_train > record.n_train_available:
        return f"n_train {record.n_train} is more than n_train_available {record.n_train_available}"
    return None


def check_estimator(
    path: Path, estimator: Any, recipe: ModelRecipe, metadata: Mapping[str, Any]
) -> None:
    """Refuse an estimator that is not what the metadata says (see the module): the
    estimator or the metadata was replaced."""
    reason = _estimator_problem(estimator, recipe, metadata)
    if reason is not None:
        raise DataError(f"model metadata: {reason}", file=path)


def _estimator_problem(
    estimator: Any, recipe: ModelRecipe, metadata: Mapping[str, Any]
) -> str | None:
    """Why ``estimator`` is not the model ``recipe`` and ``metadata`` describe, or None."""
    found = getattr(estimator, "n_features_in_", None)
    if isinstance(found, int) and found != recipe.n_features:
        return f"the estimator reads {found} feature(s), the metadata names {recipe.n_features}"
    base = recipe.residual_of
    residual = isinstance(estimator, ResidualRegressor) and hasattr(estimator, "reference_")
    if base is not None and not (
        residual
        and canonical(estimator.reference_)
        == canonical(base.reference(recipe.horizon, recipe.scale_floor))
    ):
        return f"the estimator is no residual model of {base.name!r} at horizon {recipe.horizon}"
    if base is None and isinstance(estimator, ResidualRegressor):
        return "the estimator is a residual model, and the metadata names no residual_of"
    model = estimator.estimator_ if base is not None else estimator
    return _algorithm_problem(model, recipe, metadata) or _width_problem(estimator, recipe)


def _algorithm_problem(model: Any, recipe: ModelRecipe, metadata: Mapping[str, Any]) -> str | None:
    """Why the pipeline ``model`` is not the registered algorithm of the metadata with
    its recorded parameters, or None (an algorithm this process does not know is
    refused by the file's trusted types)."""
    algorithm = metadata["algorithm"]
    spec = MODELS.get(algorithm)
    step: Any = model.steps[-1][1] if hasattr(model, "steps") else model
    if spec is None or not isinstance(spec.factory, type):
        return None
    if not isinstance(step, spec.factory):
        return f"the estimator is a {type(step).__name__}, not the {algorithm!r} the metadata names"
    params = dict(getattr(step, "get_params", dict)(deep=False))
    # the build sets the threads and the seed (``build_model``), not the record
    given = {spec.thread_param, spec.seed_param} - set(metadata["params"])
    wanted = {k: v for k, v in metadata["resolved_params"].items() if k not in given}
    if spec.horizon_param is not None:
        wanted[spec.horizon_param] = recipe.horizon
    for name, value in wanted.items():
        if name not in params or canonical(params[name]) != canonical(value):
            shown = params.get(name, "no such parameter")
            return f"the estimator's {name} is {shown!r}, the metadata says {value!r}"
    return None


def _width_problem(estimator: Any, recipe: ModelRecipe) -> str | None:
    """Why the estimator does not predict one value per output of the recipe's target
    (probed on one row of zeros), or None."""
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            probe = np.asarray(estimator.predict(np.zeros((1, recipe.n_features))))
    except Exception as exc:  # whatever a damaged estimator raises means the same
        return f"the estimator cannot predict ({' '.join(str(exc).split())[:120]})"
    width = probe.reshape(1, -1).shape[1]
    if width != len(recipe.outputs):
        return (
            f"the estimator predicts {width} output(s); target {recipe.target!r} "
            f"predicts {len(recipe.outputs)}"
        )
    return None
