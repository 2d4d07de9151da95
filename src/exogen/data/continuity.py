"""Rows that must follow one another: a recording is a time series at the device's rate,
and every model reads it so (the history of a row is the rows before it, a target the
change some rows ahead). A file decimated (every 5th row kept), cut (rows taken out and
the rest joined) or a frame filtered in memory keeps its numbers plausible one by one,
and every check of the values passes, but the rows no longer follow: models learn 250 ms
changes as 50 ms ones, or join samples seconds apart. What tells:

- the backward deltas (``elbow_angle_backward_delta``, ...), which the device's software
  computed on the full recording: each must be the change of its signal since the row
  before (PeARL's published files: exactly, on every row of every recording);
- a frame's ``row`` numbers (the file row of each sample): within a threshold block of a
  recording, each is the row before plus one (nothing cut out, nothing twice);
- time stamps, where a file has them: their median step is the rate's (a Model file of
  every 5th line steps 0.25 s), and within a threshold block no step is more than
  ``MAX_STEP_FACTOR`` times the rate's (the device pauses at threshold changes, never
  inside a block; PeARL's Model files step at most 2.6 times 0.049 s inside a block but
  at one place, 11.3 s before the last row of participant 1's first V recording, which
  ``exogen data quality`` reports as a time gap: Model files are read with it).

Each failure is a ``RowsDoNotFollow`` (a ``DataError``) naming the file (or frame), the
first row where the rows stop following and the column: every loader refuses the file,
and ``exogen data quality`` tells it apart as a ``rows_follow`` warning at that row.
``exogen.data.device.check_device_values`` calls the first two for every recording and
every frame ``predict`` is given.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.schema import BLOCK, RECORDING, ROW, STATE
from exogen.errors import DataError


class RowsDoNotFollow(DataError):
    """The rows of a recording or frame stop following one another at ``row``: a file
    decimated or cut, a frame filtered or sorted (see the module docstring)."""


#: how far a backward delta may be from its signal's change since the row before: what
#: a file written with four decimals (or six significant digits of an angle of a few
#: thousand degrees) rounds away, no more. PeARL's files: 0 on every row
ABSOLUTE_TOLERANCE = 0.01
RELATIVE_TOLERANCE = 1e-5
#: the largest time step inside a threshold block, in steps of the rate
MAX_STEP_FACTOR = 3.0


def check_row_numbers(frame: pd.DataFrame, source: str | Path) -> None:
    """A frame's ``row`` numbers (where it has them) follow one another within each
    threshold block of a recording: the first check of a frame, since rows out of
    order make every later finding (a NaN delta inside a recording) a wrong one."""
    if ROW in frame.columns:
        rows = frame[ROW].to_numpy(dtype=np.int64)
        _check_row_numbers(rows, _same(frame, (RECORDING, BLOCK)), source)


def check_deltas_follow(
    frame: pd.DataFrame, source: str | Path, file_names: Mapping[str, str] | None = None
) -> None:
    """Each backward delta of a canonical frame (the columns it holds) is the change of
    its signal since the row before, within a recording, on the rows that follow one
    another: see the module docstring. ``file_names`` maps a canonical column to the
    file's own name for it."""
    # the deltas run on across threshold blocks (a recording's software computed them),
    # a frame's rows need only follow within a block (a model's history stays in one)
    recording = _same(frame, (RECORDING,))
    if ROW in frame.columns:
        recording &= np.diff(frame[ROW].to_numpy(dtype=np.int64)) == 1
    _check_deltas(frame, recording, source, file_names or {})


def _same(frame: pd.DataFrame, columns: tuple[str, ...]) -> np.ndarray:
    """Per row after the first: whether it is in the same ``columns`` (recording, block)
    as the row before (a frame without them: one recording, one block)."""
    same = np.ones(max(len(frame) - 1, 0), dtype=bool)
    for column in columns:
        if column in frame.columns:
            values = frame[column].to_numpy()
            same &= values[1:] == values[:-1]
    return same


def _check_row_numbers(rows: np.ndarray, follows: np.ndarray, source: str | Path) -> None:
    steps = np.diff(rows)
    bad = np.flatnonzero(follows & (steps != 1))
    if not len(bad):
        return
    at = int(bad[0]) + 1
    after, now = int(rows[at - 1]), int(rows[at])
    why = (
        f"{now - after - 1} row(s) missing between them (a frame filtered, decimated or cut?)"
        if now > after
        else "the same row twice, or rows out of order"
    )
    raise RowsDoNotFollow(
        f"row {now} follows row {after} within one threshold block of a recording: {why}; "
        "a model's history and targets need the rows as recorded",
        file=source,
        column=ROW,
        row=at,
    )


def _check_deltas(
    frame: pd.DataFrame, follows: np.ndarray, source: str | Path, names: Mapping[str, str]
) -> None:
    """The first row (over every signal) whose backward delta is not its signal's change
    since the row before, among the rows that follow one another."""
    first: tuple[int, str, str, float, float, float] | None = None
    for signal in STATE:
        delta = f"{signal}_backward_delta"
        if signal not in frame.columns or delta not in frame.columns:
            continue
        values = frame[signal].to_numpy(dtype=np.float64)
        change, given = np.diff(values), frame[delta].to_numpy(dtype=np.float64)[1:]
        tolerance = ABSOLUTE_TOLERANCE + RELATIVE_TOLERANCE * (
            np.abs(values[1:]) + np.abs(values[:-1])
        )
        with np.errstate(invalid="ignore"):
            bad = np.flatnonzero(follows & (np.abs(given - change) > tolerance))
        if len(bad) and (first is None or bad[0] + 1 < first[0]):
            ratio = _ratio(change[follows], given[follows])
            values_at = (float(given[bad[0]]), float(change[bad[0]]), ratio)
            first = (int(bad[0]) + 1, signal, delta, *values_at)
    if first is None:
        return
    row, signal, delta, given_value, changed, ratio = first
    if ratio >= 1.5:
        hint = (
            f"the signals change about {ratio:.0f} times as much from row to row as their "
            f"deltas say: one row in {ratio:.0f} kept?"
        )
    elif ratio <= -0.5:
        hint = "the signals change against their deltas: the rows in reverse order?"
    else:
        hint = "rows were taken out here, or the file joined from pieces"
    raise RowsDoNotFollow(
        f"backward delta {given_value:g}, but {names.get(signal, signal)} changed by "
        f"{changed:g} since the row before: the rows do not follow one another "
        f"({hint})",
        file=source,
        column=names.get(delta, delta),
        row=row,
    )


def _ratio(change: np.ndarray, given: np.ndarray) -> float:
    """How many times larger the signal's changes are than its deltas (the median of the
    ratios on the rows where the delta moves): about k for a file of every k-th row."""
    moving = (np.abs(given) > ABSOLUTE_TOLERANCE) & np.isfinite(given)
    if not moving.any():
        return 1.0
    return float(np.median(change[moving] / given[moving]))


def check_time_steps(
    times: np.ndarray, frame: pd.DataFrame, rate: float, source: str | Path, column: str
) -> None:
    """No time step inside a threshold block of a recording longer than
    ``MAX_STEP_FACTOR`` steps of ``rate`` (Hz): rows cut out there."""
    steps = np.diff(times)
    limit = MAX_STEP_FACTOR / rate
    bad = np.flatnonzero(_same(frame, (RECORDING, BLOCK)) & (steps > limit))
    if len(bad):
        at = int(bad[0]) + 1
        raise RowsDoNotFollow(
            f"time stamps {steps[at - 1]:g} s apart within a threshold block (the rate of "
            f"{rate:g} Hz steps {1 / rate:g} s; the device pauses only between blocks): "
            "rows are missing here (the recording was cut?)",
            file=source,
            column=column,
            row=at,
        )


def check_median_step(
    times: np.ndarray,
    rate: float,
    tolerance: float,
    where: tuple[str | Path, str],
    declared: str,
) -> None:
    """The median step of ``times`` (s) within ``tolerance`` (a fraction) of the step of
    ``rate`` (Hz), which ``declared`` says where it comes from; a ``DataError`` naming
    the file and the column of ``where`` otherwise (recorded at another rate, stamped in
    milliseconds, or rows left out)."""
    if len(times) < 2:
        return
    step, expected = float(np.median(np.diff(times))), 1.0 / rate
    if abs(step - expected) <= tolerance * expected:
        return
    error: type[DataError] = DataError
    if abs(step / 1000.0 - expected) <= tolerance * expected:
        hint = "the stamps look like milliseconds: give seconds"
    elif step > expected and round(step / expected) >= 2:
        kept, error = round(step / expected), RowsDoNotFollow
        hint = f"one row in {kept} kept (rows left out), or recorded at about {1.0 / step:.3g} Hz"
    else:
        hint = f"the file was recorded at about {1.0 / step:.3g} Hz"
    source, column = where
    raise error(
        f"time stamps {step:g} s apart (median), but {declared} ({expected:g} s apart); {hint}",
        file=source,
        column=column,
    )
