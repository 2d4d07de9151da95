"""Checks shared by the loaders of every file kind, so that all of them word a bad file
the same way (and name the file and the first offending column)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from pandas.api.types import is_bool_dtype, is_numeric_dtype

from exogen.errors import DataError

#: the largest magnitude a recorded value may have: exogen sums squares of every column
#: (standardizing, R^2), and a value above about 1e154 overflows its square to infinity;
#: 1e150 leaves room for sums over millions of rows. No sensor reads anywhere near it.
MAX_MAGNITUDE = 1e150


def require_exact_columns(
    present: Sequence[str], expected: Sequence[str], *, kind: str, source: str | Path
) -> None:
    """Raise a ``DataError`` unless ``present`` holds every ``expected`` column and no other.

    ``kind`` names the file kind in the message ("a Processed file has ...")."""
    missing = [name for name in expected if name not in present]
    if missing:
        raise DataError(
            f"missing column(s) {missing}; {kind} has {list(expected)}",
            file=source,
            column=missing[0],
        )
    unexpected = [name for name in present if name not in expected]
    if unexpected:
        raise DataError(
            f"unexpected column(s) {unexpected}; {kind} has exactly {list(expected)}",
            file=source,
            column=unexpected[0],
        )


def check_magnitude(values: np.ndarray, columns: Sequence[str], source: str | Path) -> None:
    """Raise a ``DataError`` naming the first row (and its column) of ``values`` (rows x
    ``columns``) whose magnitude exceeds ``MAX_MAGNITUDE``: a finite value that would
    still make every sum of squares infinite (``1e308``). NaN is left to the caller."""
    with np.errstate(invalid="ignore"):
        rows, cols = np.nonzero(np.abs(values) > MAX_MAGNITUDE)
    if len(rows):
        row, col = int(rows[0]), int(cols[0])
        raise DataError(
            f"value {values[row, col]:g} is too large to compute with (magnitude above "
            f"{MAX_MAGNITUDE:g}: its square overflows)",
            file=source,
            column=columns[col],
            row=row,
        )


def numeric_column(
    values: pd.Series, column: str, source: str | Path, *, finite: bool
) -> np.ndarray:
    """A column of text or numbers as float64. A value that is not a number is a
    ``DataError`` naming the file, the column, the first such row and their count; with
    ``finite``, so is an empty cell or a value that is not finite (else those read as
    NaN, for the caller's own rules)."""
    if not finite and is_numeric_dtype(values) and not is_bool_dtype(values):
        return values.to_numpy(dtype=np.float64)
    converted = pd.to_numeric(values, errors="coerce").to_numpy(dtype=np.float64)
    if finite:
        bad = np.flatnonzero(~np.isfinite(converted))
    else:
        bad = np.flatnonzero(np.isnan(converted) & values.notna().to_numpy())
    if len(bad):
        row = int(bad[0])
        shown = values.iloc[row]
        if finite and isinstance(shown, str) and not shown.strip():
            what = "empty value"
        else:
            kind = "non-numeric or non-finite" if finite else "non-numeric"
            what = f"{kind} value {shown!r}"
        raise DataError(f"{what} ({len(bad)} such row(s))", file=source, column=column, row=row)
    return converted


def check_increasing(values: np.ndarray, column: str, source: str | Path, *, what: str) -> None:
    """A ``DataError`` at the first row of ``values`` (``what``: "time", a clock) that is
    not above the row before: a duplicated or decreasing stamp."""
    steps = np.flatnonzero(np.diff(values) <= 0)
    if len(steps):
        row = int(steps[0]) + 1
        kind = "duplicated" if values[row] == values[row - 1] else "decreasing"
        raise DataError(
            f"{what} not strictly increasing: {kind} value {values[row]:g} after "
            f"{values[row - 1]:g}",
            file=source,
            column=column,
            row=row,
        )
