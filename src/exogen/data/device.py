"""Recorded values checked against the MyoPro and its wearer: one module, applied to every
recording whatever reads it (a study's dataset, ``exogen fit``, ``exogen predict``,
``exogen data quality``, ``exogen.load_task`` and ``FittedModel.predict_file`` in Python),
and to every frame ``FittedModel.predict`` is given: values no device records, NaN where
no recording has one, and rows that do not follow one another
(``exogen.data.continuity``).

A value no device records is a unit or export mistake, and would otherwise be learned
from (a 9.9e5 degree elbow angle read as gyro drift, angles declared in radians that are
degrees, multiplied by 57.3). The bounds are generous: PeARL's published recordings stay
far inside every one (their largest integrated angle is 742 degrees, their fastest rate
159 deg/s), so only a mistake meets them. Each failure is a ``DataError`` naming the
file, the first offending row and the column as the file names it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.continuity import check_deltas_follow, check_row_numbers
from exogen.data.schema import BACKWARD_DELTAS, INPUTS, RECORDING, ROBOT_ACTION, SIGNALS
from exogen.errors import DataError

#: no angle (deg), rate (deg/s) or effort a MyoPro records comes near this: a larger
#: magnitude is a unit or export mistake (1e308, a time stamp in the wrong column)
ABSURD_MAGNITUDE = 1e6
#: the largest integrated angle (deg): ten turns. The angles integrate a gyroscope, so
#: they drift beyond a joint's range (PeARL: up to 742 degrees), never by thousands of
#: degrees within one recording; radians taken for degrees would be far smaller, degrees
#: taken for radians (x57.3) far larger
MAX_ANGLE_DEG = 3600.0
#: the fastest joint rate (deg/s): no elbow or wrist turns faster (PeARL: 159 deg/s)
MAX_RATE_DEG_S = 2000.0
#: the device's thresholds are whole effort units, 0..100
THRESHOLD_RANGE = (0, 100)
#: the angle and rate columns and their bounds (units: the canonical ones)
RANGES: dict[str, tuple[float, str]] = {
    "elbow_angle": (MAX_ANGLE_DEG, "degrees"),
    "wrist_angle": (MAX_ANGLE_DEG, "degrees"),
    "elbow_velocity": (MAX_RATE_DEG_S, "deg/s"),
    "wrist_velocity": (MAX_RATE_DEG_S, "deg/s"),
}

#: per column of ``INPUTS``, the largest magnitude ``check_device_values`` lets through
_ROW_BOUNDS: list[float] = [RANGES[c][0] if c in RANGES else ABSURD_MAGNITUDE for c in INPUTS]
#: the positions of the thresholds in a row of ``INPUTS``
_ROW_THRESHOLDS: list[int] = [INPUTS.index(c) for c in ROBOT_ACTION]


def device_row_ok(row: np.ndarray) -> bool:
    """Whether one finite row of the ``INPUTS`` columns passes ``check_device_values``,
    in microseconds: a controller's stream checks every row it is given, and calls
    ``check_device_values`` (for its message) only on a row that fails. Plain Python on
    the 12 values: numpy's cost per call on arrays this small is several times theirs."""
    values = row.tolist()
    if any(abs(value) > bound for value, bound in zip(values, _ROW_BOUNDS, strict=True)):
        return False
    low, high = THRESHOLD_RANGE
    return all(low <= values[i] <= high and values[i] == round(values[i]) for i in _ROW_THRESHOLDS)


def check_device_values(
    frame: pd.DataFrame, source: str | Path, file_names: Mapping[str, str] | None = None
) -> None:
    """Absurd magnitudes, angles and rates no joint reaches, thresholds that are
    fractional or out of the device's range, in the columns of a canonical frame that
    ``frame`` holds.

    ``file_names`` maps a canonical column to the file's own name for it (messages use
    the file's names)."""
    names = file_names or {}
    check_row_numbers(frame, source)
    signals = tuple(c for c in SIGNALS if c in frame.columns)  # a model reads some alone
    values = frame.loc[:, list(signals)].to_numpy(dtype=np.float64)
    _check_finite(frame, signals, (source, names))
    _first_bad(
        np.abs(values) > ABSURD_MAGNITUDE,
        values,
        signals,
        source,
        names,
        f"absurd value {{value:g}}: no recorded signal exceeds {ABSURD_MAGNITUDE:g} in "
        "magnitude (a unit or export mistake?)",
    )
    for column, (bound, unit) in RANGES.items():
        if column not in frame.columns:
            continue
        series = frame[[column]].to_numpy(dtype=np.float64)
        _first_bad(
            np.abs(series) > bound,
            series,
            (column,),
            source,
            names,
            f"{{value:g}} {unit}: beyond {bound:g} {unit}, which no MyoPro wearer's joint "
            "reaches (a unit mistake? an angle declared in radians that is in degrees "
            "is multiplied by 57.3)",
        )
    _check_thresholds(frame, source, names)
    check_deltas_follow(frame, source, names)


def _check_finite(
    frame: pd.DataFrame, signals: tuple[str, ...], where: tuple[str | Path, Mapping[str, str]]
) -> None:
    """No NaN or infinity but the backward deltas of a recording's first row. A loader
    refuses any other in its file, so one found here was put in the frame after it was
    read, or the frame was built by hand: the file is not to blame (nor the model, whose
    prediction of it failed as "damaged or edited" before)."""
    source, names = where
    values = frame.loc[:, list(signals)].to_numpy(dtype=np.float64)
    bad = ~np.isfinite(values)
    starts = np.ones(len(frame), dtype=bool)
    if RECORDING in frame.columns and len(frame):
        recording = frame[RECORDING].to_numpy()
        starts[1:] = recording[1:] != recording[:-1]
    else:
        starts[1:] = False
    deltas = np.array([i for i, c in enumerate(signals) if c in BACKWARD_DELTAS], dtype=np.int64)
    bad[np.ix_(starts, deltas)] &= ~np.isnan(values[np.ix_(starts, deltas)])
    _first_bad(
        bad,
        values,
        signals,
        source,
        names,
        "non-finite value {value}: no recording has one there (the loaders refuse it in a "
        "file), so it was put in the frame after it was read, or the frame was built by "
        "hand; only the backward deltas of a recording's first row may be NaN",
    )


def _check_thresholds(frame: pd.DataFrame, source: str | Path, names: Mapping[str, str]) -> None:
    actions = tuple(c for c in ROBOT_ACTION if c in frame.columns)
    thresholds = frame.loc[:, list(actions)].to_numpy(dtype=np.float64)
    _first_bad(
        thresholds != np.round(thresholds),
        thresholds,
        actions,
        source,
        names,
        "fractional threshold {value!r}: the device's thresholds are whole effort units",
    )
    low, high = THRESHOLD_RANGE
    _first_bad(
        (thresholds < low) | (thresholds > high),
        thresholds,
        actions,
        source,
        names,
        f"threshold {{value:g}} outside the device's range {low}..{high}",
    )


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
