"""A file's own column names and units -> the canonical columns (``exogen.data.schema``).

A column is recognised by its canonical name (``elbow_angle``), by its name in the
published Processed files (``psi_gyro_E``), or through the ``columns`` mapping of
``exogen-dataset.yaml``, which may also give its unit. Angles are degrees and rates
degrees per second downstream; a column recorded in radians is converted here, once, with
``numpy.rad2deg``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.folder.description import ColumnEntry
from exogen.data.schema import (
    CANONICAL_TO_PROCESSED,
    PROCESSED_TO_CANONICAL,
    ROBOT_ACTION,
    SIGNALS,
    USER_ACTION,
)
from exogen.data.validation import require_exact_columns
from exogen.errors import ConfigError, DataError

_ANGLES = ("elbow_angle", "wrist_angle")
_RATES = ("elbow_velocity", "wrist_velocity")
#: canonical column -> unit the file may record it in -> factor to exogen's unit
UNIT_FACTORS: dict[str, dict[str, float]] = {
    **{c: {"deg": 1.0, "rad": float(np.rad2deg(1.0))} for c in _ANGLES},
    **{f"{c}_backward_delta": {"deg": 1.0, "rad": float(np.rad2deg(1.0))} for c in _ANGLES},
    **{c: {"deg/s": 1.0, "rad/s": float(np.rad2deg(1.0))} for c in _RATES},
    **{f"{c}_backward_delta": {"deg/s": 1.0, "rad/s": float(np.rad2deg(1.0))} for c in _RATES},
    **{c: {"effort": 1.0} for c in ROBOT_ACTION + USER_ACTION},
}


def check_mapping(entries: Mapping[str, ColumnEntry], where: str | Path) -> None:
    """A ``ConfigError`` naming the field unless every target and unit exists and no two
    file columns map to one canonical column."""
    seen: dict[str, str] = {}
    for name, entry in entries.items():
        field = f"{where}: field 'columns.{name}'"
        if entry.column not in SIGNALS:
            raise ConfigError(
                f"{field}: unknown canonical column {entry.column!r}; valid: {', '.join(SIGNALS)}"
            )
        units = UNIT_FACTORS[entry.column]
        if entry.unit is not None and entry.unit not in units:
            raise ConfigError(
                f"{field}: unit {entry.unit!r} is not one of {entry.column}'s: {', '.join(units)}"
            )
        if entry.column in seen:
            raise ConfigError(
                f"{field}: {entry.column!r} is also the target of column {seen[entry.column]!r}"
            )
        seen[entry.column] = name


def to_processed_columns(
    raw: pd.DataFrame,
    entries: Mapping[str, ColumnEntry],
    *,
    source: str | Path,
    ignored: tuple[str, ...] = (),
) -> pd.DataFrame:
    """``raw`` with the published Processed columns (what ``canonical_from_processed``
    validates), in degrees; ``ignored`` columns (the time column) are dropped. A file
    that lacks a column, or has one no rule names, is a ``DataError`` naming it."""
    names = {column: _canonical_name(column, entries) for column in raw.columns}
    kept = [c for c in raw.columns if c not in ignored]
    _check_one_column_each(kept, names, source)
    require_exact_columns(
        [names[c] for c in kept],
        SIGNALS,
        kind="a dataset file (after its column mapping)",
        source=source,
    )
    converted = {}
    for column in kept:
        canonical = names[column]
        entry = entries.get(column)
        factor = UNIT_FACTORS[canonical][entry.unit] if entry and entry.unit else 1.0
        values = raw[column]
        numeric = pd.api.types.is_numeric_dtype(values)
        # a non-numeric column stays as it is, for the loader to name its first bad value
        converted[CANONICAL_TO_PROCESSED[canonical]] = (
            np.rad2deg(values) if factor != 1.0 and numeric else values
        )
    return pd.DataFrame(converted)


def _check_one_column_each(kept: list[str], names: Mapping[str, str], source: str | Path) -> None:
    """Two file columns that would both be one canonical column (``psi_gyro_E`` and a
    column mapped to ``elbow_angle``): an error, never one silently dropped."""
    first: dict[str, str] = {}
    for column in kept:
        canonical = names[column]
        if canonical in first:
            raise DataError(
                f"column {first[canonical]!r} is already {canonical!r}; a file holds each "
                "canonical column once",
                file=source,
                column=column,
            )
        first[canonical] = column


def _canonical_name(column: str, entries: Mapping[str, ColumnEntry]) -> str:
    if column in entries:
        return entries[column].column
    return PROCESSED_TO_CANONICAL.get(column, column)
