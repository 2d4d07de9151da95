"""The checks a user's file meets beyond those of every Processed file
(``exogen.data.processed``): values no device records, and rows recorded twice.

PeARL's published files pass every one of them; each failure is a ``DataError`` naming
the file, the first offending row and the column as the file names it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.schema import ROBOT_ACTION, SIGNALS
from exogen.data.validation import check_increasing, numeric_column
from exogen.errors import DataError

#: no angle (deg), rate (deg/s) or effort a MyoPro records comes near this: a larger
#: magnitude is a unit or export mistake (1e308, a time stamp in the wrong column)
ABSURD_MAGNITUDE = 1e6
#: the device's thresholds are whole effort units, 0..100
THRESHOLD_RANGE = (0, 100)


def check_recorded_values(
    frame: pd.DataFrame, source: str | Path, file_names: Mapping[str, str]
) -> None:
    """Absurd magnitudes, thresholds that are fractional or out of range, duplicated rows.

    ``file_names`` maps a canonical column to the file's own name for it (messages use
    the file's names)."""
    values = frame.loc[:, list(SIGNALS)].to_numpy(dtype=np.float64)
    _first_bad(
        np.abs(values) > ABSURD_MAGNITUDE,
        values,
        SIGNALS,
        source,
        file_names,
        f"absurd value {{value:g}}: no recorded signal exceeds {ABSURD_MAGNITUDE:g} in "
        "magnitude (a unit or export mistake?)",
    )
    thresholds = frame.loc[:, list(ROBOT_ACTION)].to_numpy(dtype=np.float64)
    _first_bad(
        thresholds != np.round(thresholds),
        thresholds,
        ROBOT_ACTION,
        source,
        file_names,
        "fractional threshold {value!r}: the device's thresholds are whole effort units",
    )
    low, high = THRESHOLD_RANGE
    _first_bad(
        (thresholds < low) | (thresholds > high),
        thresholds,
        ROBOT_ACTION,
        source,
        file_names,
        f"threshold {{value:g}} outside the device's range {low}..{high}",
    )
    _check_duplicated_rows(frame, source)


def check_time_column(raw: pd.DataFrame, column: str, source: str | Path) -> None:
    """The time column exists, is numeric and strictly increasing (no duplicated stamp)."""
    if column not in raw.columns:
        raise DataError(
            "missing the time column named by field 'time_column'", file=source, column=column
        )
    times = numeric_column(raw[column], column, source, finite=True)
    check_increasing(times, column, source, what="time")


def _first_bad(
    bad: np.ndarray,
    values: np.ndarray,
    columns: tuple[str, ...],
    source: str | Path,
    file_names: Mapping[str, str],
    message: str,
) -> None:
    rows, cols = np.nonzero(bad)
    if len(rows):
        row, col = int(rows[0]), int(cols[0])
        raise DataError(
            message.format(value=float(values[row, col])),
            file=source,
            column=file_names.get(columns[col], columns[col]),
            row=row,
        )


def _check_duplicated_rows(frame: pd.DataFrame, source: str | Path) -> None:
    signals = frame.loc[:, list(SIGNALS)]
    repeated = np.flatnonzero(signals.duplicated(keep="first").to_numpy())
    if len(repeated):
        row = int(repeated[0])
        # the earlier copy: the first row the repeated one duplicates (NaN equals NaN here)
        first = int(np.flatnonzero(signals.iloc[: row + 1].duplicated(keep=False).to_numpy())[0])
        raise DataError(
            f"duplicated row: every value equals row {first}'s (a row exported twice?)",
            file=source,
            row=row,
        )
