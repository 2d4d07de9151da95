"""Model files (the raw per-sample device recordings) -> validated frames.

A ``Model_data_<YYYYMMDD-HHMMSS>_<task word>.csv`` file holds one line per device sample,
with the elbow device (``E``) and the hand device (``H``) side by side on each line. The
Processed files were computed from the ``E`` lines (docs/protocol.md section 2.7), so the loader
keeps those and checks everything the pipeline relies on. Each problem is a ``DataError``
naming the file, and the column and 0-based data row (header not counted) where known:

- what every recording's text is checked for (``exogen.data.csv_text``): no file, empty
  file, header only, not UTF-8, a last line cut while written, another delimiter, a line
  with fewer or more fields than the header (a truncated or garbled line);
- a required column missing;
- a ``device_type`` other than ``E`` *before* the last ``E`` line (a malformed line in the
  middle of a recording: the published files show none, so none is silently dropped);
- a value that is empty, non-numeric or not finite in a numeric column; a ``device_type_H``
  other than ``H``; a threshold that is not an integer;
- ``time`` or ``time_H`` not strictly increasing.

The one thing that is dropped: complete (right field count) lines *after* the last ``E``
line whose ``device_type`` is not ``E``. The recordings end with such a line when logging
stopped mid-write (participant 1, 115301 RightFootLeftEye: a last line starting
``F,136,...`` whose time runs backwards); the published Processed file has exactly the
``E`` lines before it. Dropped lines are listed in ``ModelRecording.dropped``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.continuity import check_median_step
from exogen.data.csv_text import read_csv_text
from exogen.data.schema import task_from_file_word
from exogen.data.validation import (
    check_increasing,
    check_magnitude,
    numeric_column,
    require_exact_columns,
)
from exogen.errors import DataError

ELBOW_DEVICE = "E"
HAND_DEVICE = "H"
DEVICE_TYPE = "device_type"
HAND_DEVICE_TYPE = "device_type_H"

#: what is known (or guessed: marked so) about each numeric field, by device; ``{s}`` is the
#: device suffix E or H. Units of gyro are established (``rad2deg`` of ``gyro_z`` reproduces
#: the Processed rates); the others are read off the values.
_IMU_FIELDS: dict[str, str] = {
    "IMU_id_{s}": "IMU identifier, constant per device (E 5605, H 3486 in these files)",
    **{
        f"accl_{axis}_{{s}}": "accelerometer, m/s^2 (guess: the norm averages 9.5-10.1)"
        for axis in "xyz"
    },
    **{f"gyro_{axis}_{{s}}": "gyroscope, rad/s (established)" for axis in "xyz"},
    **{
        f"mag_{axis}_{{s}}": "magnetometer, as logged (guess: microtesla, the norm averages "
        "45-106, the Earth's field is 25-65)"
        for axis in "xyz"
    },
}
FIELDS: dict[str, str] = {
    "time": "elbow device clock, s (monotonic device time, not wall time)",
    "pose": "elbow device position, integer steps (guess: joint angle in degrees, 0..126)",
    "Bi_cl_effort": "biceps sEMG effort, device units 0..100",
    "Tr_op_effort": "triceps sEMG effort, device units 0..100",
    "Bi_cl_E_T": "biceps threshold, integer effort units",
    "Tr_op_E_T": "triceps threshold, integer effort units",
    **{name.format(s=ELBOW_DEVICE): meaning for name, meaning in _IMU_FIELDS.items()},
    "time_H": "hand device clock, s (3-25 ms after the elbow's on the same line)",
    "pose_H": "hand device position, integer steps (guess)",
    "Cl_cl_effort": "hand close sEMG effort, device units 0..100",
    "Op_op_effort": "hand open sEMG effort, device units 0..100",
    "Cl_cl_E_T": "hand close threshold, integer effort units",
    "Op_op_E_T": "hand open threshold, integer effort units",
    **{name.format(s=HAND_DEVICE): meaning for name, meaning in _IMU_FIELDS.items()},
}
#: numeric columns of the loaded frame, in file order
NUMERIC_COLUMNS: tuple[str, ...] = tuple(FIELDS)
THRESHOLD_COLUMNS: tuple[str, ...] = ("Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T")
TIME_COLUMNS: tuple[str, ...] = ("time", "time_H")
#: the MyoPro's logging rate, and how far a file's median step may be from it: PeARL's
#: Model files step 0.049 s (median) and 0.059 s (participant 1's Push), a file of
#: every other line 0.098 s
LOG_RATE_HZ = 20.0
LOG_RATE_TOLERANCE = 0.25
_HAND_START = NUMERIC_COLUMNS.index("time_H")
#: every column a Model file must have, in the published order: each device's type, then
#: its numeric fields
REQUIRED_COLUMNS: tuple[str, ...] = (
    DEVICE_TYPE,
    *NUMERIC_COLUMNS[:_HAND_START],
    HAND_DEVICE_TYPE,
    *NUMERIC_COLUMNS[_HAND_START:],
)

FILE_NAME = re.compile(r"Model_data_(?P<stamp>\d{8}-\d{6})_(?P<word>[A-Za-z]+)\.csv")
_PARTICIPANT_FOLDER = re.compile(r"participant(\d+)")


@dataclass(frozen=True)
class DroppedLine:
    """A line the loader left out, and why."""

    row: int
    device_type: str
    reason: str


@dataclass(frozen=True)
class ModelRecording:
    """One Model file: its ``E`` lines as numeric columns, and where it came from.

    ``frame`` has the columns ``NUMERIC_COLUMNS`` (float64; thresholds int64) and a
    RangeIndex equal to the data row in the file (only trailing lines are ever dropped).
    """

    path: Path
    stamp: str
    task: str
    participant: int | None
    frame: pd.DataFrame
    dropped: tuple[DroppedLine, ...] = ()

    @property
    def started(self) -> datetime:
        """Wall-clock start of the recording, from the file name (local time of the lab)."""
        return datetime.strptime(self.stamp, "%Y%m%d-%H%M%S")

    @property
    def name(self) -> str:
        return self.path.name


def parse_file_name(path: str | Path, task: str | None = None) -> tuple[str, str]:
    """``(stamp, task code)`` from a Model file name; a ``DataError`` if it is not one.
    A ``task`` given (a folder dataset's own code) is used instead of the name's word."""
    path = Path(path)
    match = FILE_NAME.fullmatch(path.name)
    if match is None:
        raise DataError(
            "not a Model file name; expected Model_data_<YYYYMMDD-HHMMSS>_<task word>.csv",
            file=path,
        )
    try:
        code = task if task is not None else task_from_file_word(match["word"]).code
    except KeyError as exc:
        raise DataError(str(exc), file=path) from None
    try:
        datetime.strptime(match["stamp"], "%Y%m%d-%H%M%S")
    except ValueError:
        raise DataError(f"time stamp {match['stamp']!r} is not a valid date", file=path) from None
    return match["stamp"], code


def participant_from_path(path: str | Path) -> int | None:
    """The participant number of a dataset file (its ``participantN`` folder), if any."""
    match = _PARTICIPANT_FOLDER.fullmatch(Path(path).parent.name)
    return int(match[1]) if match else None


def load_model_file(path: str | Path, task: str | None = None) -> ModelRecording:
    """Read and validate one Model file (see the module docstring for every check);
    ``task`` as in ``parse_file_name``."""
    path = Path(path)
    stamp, code = parse_file_name(path, task)
    checked = read_csv_text(path)
    header, lines = checked.header, checked.lines()
    _check_header(header, path)
    device = header.index(DEVICE_TYPE)
    kept, dropped = _split_trailing(lines, device, path)
    raw = pd.DataFrame(kept, columns=header)
    _check_text_column(raw, HAND_DEVICE_TYPE, HAND_DEVICE, path)
    frame = pd.DataFrame({name: _numeric(raw, name, path) for name in NUMERIC_COLUMNS})
    for name in TIME_COLUMNS:
        check_increasing(frame[name].to_numpy(), name, path, what="time")
    check_median_step(
        frame["time"].to_numpy(),
        LOG_RATE_HZ,
        LOG_RATE_TOLERANCE,
        (path, "time"),
        f"the MyoPro logs at about {LOG_RATE_HZ:g} Hz",
    )
    return ModelRecording(
        path=path,
        stamp=stamp,
        task=code,
        participant=participant_from_path(path),
        frame=frame,
        dropped=dropped,
    )


def _check_header(header: list[str], path: Path) -> None:
    require_exact_columns(header, REQUIRED_COLUMNS, kind="a Model file", source=path)


def _split_trailing(
    lines: list[list[str]], device: int, path: Path
) -> tuple[list[list[str]], tuple[DroppedLine, ...]]:
    """The lines up to the last ``E`` line, and the non-``E`` lines after it (dropped)."""
    is_elbow = [line[device].strip() == ELBOW_DEVICE for line in lines]
    if not any(is_elbow):
        raise DataError(
            f"no line with {DEVICE_TYPE} {ELBOW_DEVICE!r}: nothing from the elbow device",
            file=path,
            column=DEVICE_TYPE,
        )
    end = len(is_elbow) - is_elbow[::-1].index(True)
    for row in range(end):
        if not is_elbow[row]:
            raise DataError(
                f"{DEVICE_TYPE} {lines[row][device]!r} before the last {ELBOW_DEVICE!r} line; "
                f"only trailing non-{ELBOW_DEVICE!r} lines (logging cut mid-write) are dropped",
                file=path,
                column=DEVICE_TYPE,
                row=row,
            )
    dropped = tuple(
        DroppedLine(
            row=row,
            device_type=lines[row][device],
            reason=f"trailing line after the last {ELBOW_DEVICE!r} line",
        )
        for row in range(end, len(lines))
    )
    return lines[:end], dropped


def _check_text_column(raw: pd.DataFrame, column: str, expected: str, path: Path) -> None:
    values = raw[column].str.strip()
    bad = np.flatnonzero(values.to_numpy() != expected)
    if len(bad):
        row = int(bad[0])
        raise DataError(
            f"value {raw[column].iloc[row]!r}, expected {expected!r} on every line",
            file=path,
            column=column,
            row=row,
        )


def _numeric(raw: pd.DataFrame, column: str, path: Path) -> np.ndarray:
    text = raw[column]
    values = numeric_column(text, column, path, finite=True)
    check_magnitude(values[:, np.newaxis], [column], path)
    if column in THRESHOLD_COLUMNS:
        fractional = np.flatnonzero(values != np.round(values))
        if len(fractional):
            row = int(fractional[0])
            raise DataError(
                f"threshold {text.iloc[row]!r} is not an integer",
                file=path,
                column=column,
                row=row,
            )
        return values.astype(np.int64)
    return values
