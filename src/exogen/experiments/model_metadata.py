"""The metadata fields a model file is applied with, checked when it is loaded.

``exogen predict`` builds its features from the metadata (inputs, target, history, the
rows before) and labels its table with the outputs: a field edited by hand, or damaged,
would otherwise surface as a numpy or pandas error deep inside ``predict``. Each field
is checked for its type and its valid values, then across fields: the feature names
follow from the inputs and the history, the outputs from the target, and the estimator
reads as many features as the metadata says. Every fault is a ``DataError`` naming the
file and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictInt, StrictStr, ValidationError

from exogen.data.schema import resolve_inputs
from exogen.errors import DataError, ExogenError
from exogen.models.residual import LAST_STEP_AND_INPUTS
from exogen.samples import HISTORY_FORMS, TARGETS, history_names, output_quantities

Names = Annotated[list[StrictStr], Field(min_length=1)]


class CalibrationFields(BaseModel):
    """What ``FittedModel.predict_interval`` reads of a calibrated model's metadata."""

    model_config = ConfigDict(extra="allow", frozen=True)

    n: Annotated[StrictInt, Field(ge=1)]
    half_widths: Annotated[
        dict[StrictStr, list[Annotated[float, Field(ge=0)]]], Field(min_length=1)
    ]
    ood_threshold: Annotated[float, Field(ge=0)]


class AppliedFields(BaseModel):
    """The fields ``FittedModel.predict`` and ``predict_file`` read (others are kept
    as they are: they describe the training, not the application)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    inputs: Names
    features: Names
    #: ``last_step+inputs``: a residual model of ``same_step`` (``exogen.models.residual``)
    reads: Literal["inputs", "last_step", "last_step+inputs"]
    outputs: Names
    target: StrictStr
    history: Annotated[StrictInt, Field(ge=0)]
    history_form: StrictStr
    horizon: Annotated[StrictInt, Field(ge=1)]
    rows_before: Annotated[StrictInt, Field(ge=0)]
    participant: StrictInt
    tasks: Names
    #: a model fitted with ``intervals`` (``exogen.experiments.fit_trust``); None: without
    calibration: CalibrationFields | None = None


def check_metadata(path: Path, metadata: Mapping[str, Any]) -> None:
    """Refuse (``DataError``) metadata a model cannot be applied with."""
    try:
        fields = AppliedFields(**metadata)
    except ValidationError as exc:
        error = exc.errors()[0]
        field = ".".join(str(part) for part in error["loc"])
        raise DataError(
            f"model metadata field {field!r}: {error['msg']} (got {error.get('input')!r})",
            file=path,
        ) from None
    reason = _inconsistency(fields)
    if reason is not None:
        raise DataError(f"model metadata: {reason}", file=path)


def check_estimator(path: Path, estimator: Any, metadata: Mapping[str, Any]) -> None:
    """Refuse an estimator that reads another number of features than the metadata
    names (the estimator or the metadata was replaced)."""
    last_step = len(output_quantities(metadata["target"]))
    expected = {
        "inputs": len(metadata["features"]),
        "last_step": last_step,
        # its features name the last step once, then the inputs it reads beside it
        LAST_STEP_AND_INPUTS: last_step + len(metadata["features"]) - 1,
    }[metadata["reads"]]
    found = getattr(estimator, "n_features_in_", None)
    if isinstance(found, int) and found != expected:
        raise DataError(
            f"model metadata: the estimator reads {found} feature(s), the metadata names "
            f"{expected}",
            file=path,
        )


def _inconsistency(fields: AppliedFields) -> str | None:
    """Why the fields contradict each other or name what does not exist, or None."""
    if fields.target not in TARGETS:
        return f"unknown target {fields.target!r}; valid: {', '.join(TARGETS)}"
    if fields.history_form not in HISTORY_FORMS:
        return f"unknown history form {fields.history_form!r}; valid: {', '.join(HISTORY_FORMS)}"
    if fields.rows_before < fields.history:
        return f"rows_before {fields.rows_before} is less than history {fields.history}"
    try:
        inputs = resolve_inputs(list(fields.inputs))
    except (ExogenError, ValueError) as exc:
        return f"field 'inputs': {exc}"
    features = [*inputs, *history_names(inputs, fields.history, fields.history_form)]
    named = {"inputs": features, LAST_STEP_AND_INPUTS: ["last_step", *features]}
    if fields.reads in named and list(fields.features) != named[fields.reads]:
        return "field 'features' does not follow from the inputs and the history"
    widths = fields.calibration.half_widths if fields.calibration else {}
    if any(len(values) != len(fields.outputs) for values in widths.values()):
        return f"field 'calibration.half_widths': one width per output ({len(fields.outputs)})"
    if len(fields.outputs) != len(output_quantities(fields.target)):
        return (
            f"{len(fields.outputs)} output(s) for target {fields.target!r}, which predicts "
            f"{len(output_quantities(fields.target))}"
        )
    return None
