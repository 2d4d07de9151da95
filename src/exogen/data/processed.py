"""Processed files (the published, model-ready recordings) -> validated canonical frames.

A Processed file is a task's Model recordings joined in time order. The loader renames
the published columns to canonical ones (``exogen.data.schema``) and adds:

- ``recording``: 0, 1, ... A recording starts where the backward-delta columns are NaN
  (each recording starts its filters afresh; docs/protocol.md section 2.6);
- ``block``: 0, 1, ... A threshold block is a run of rows with one threshold setting
  within one recording (the device pauses at every threshold change);
- ``row``: the 0-based data row in the file, so every sample can be traced back.

Anything else that is not finite, numeric and where it belongs is a ``DataError`` that
names the file, the column and the row.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.continuity import RowsDoNotFollow
from exogen.data.csv_text import read_csv_text
from exogen.data.device import check_device_values
from exogen.data.schema import (
    BACKWARD_DELTAS,
    BLOCK,
    CANONICAL_TO_PROCESSED,
    PARTICIPANT,
    PROCESSED_COLUMNS,
    PROCESSED_TO_CANONICAL,
    RECORDING,
    ROBOT_ACTION,
    ROW,
    SIGNALS,
    TASK,
    task,
)
from exogen.data.validation import check_magnitude, numeric_column, require_exact_columns
from exogen.errors import DataError, UnknownNameError

INDEX_COLUMN = ""  # the published files start with an unnamed row-index column
#: columns of a Model file (``exogen.data.model_files``) that no Processed file has
MODEL_FILE_MARKS = ("device_type", "time")


def read_processed_csv(path: str | Path) -> pd.DataFrame:
    """Read a Processed CSV as published (original column names), checking its text
    (``exogen.data.csv_text``), its row index and that no line is there twice."""
    path = Path(path)
    checked = read_csv_text(path)
    try:
        raw = pd.read_csv(io.StringIO(checked.text), low_memory=False)
    except pd.errors.ParserError as exc:
        raise DataError(f"not a well-formed CSV: {' '.join(str(exc).split())}", file=path) from None
    raw = raw.rename(columns=lambda c: INDEX_COLUMN if str(c).startswith("Unnamed: 0") else c)
    _check_row_index(raw, path)
    _check_no_repeated_line(raw, path)
    return raw


def _check_row_index(raw: pd.DataFrame, path: Path) -> None:
    """The published files' unnamed first column numbers the rows 0, 1, 2, ...; a value
    that does not increase is a line written twice, or lines out of order; one that
    jumps by more than 1 is lines missing: the rows do not follow one another there
    (``exogen.data.continuity.RowsDoNotFollow``)."""
    if INDEX_COLUMN not in raw.columns:
        return
    index = pd.to_numeric(raw[INDEX_COLUMN], errors="coerce").to_numpy(dtype=np.float64)
    steps = np.diff(index)
    bad = np.flatnonzero(~(steps > 0))  # NaN compares false: caught too
    if len(bad):
        row = int(bad[0]) + 1
        raise RowsDoNotFollow(
            f"row index {raw[INDEX_COLUMN].iloc[row]} after {raw[INDEX_COLUMN].iloc[row - 1]}:"
            " the index must increase (a line written twice, or lines out of order)",
            file=path,
            column="(row index)",
            row=row,
        )
    gaps = np.flatnonzero(steps != 1)
    if len(gaps):
        row = int(gaps[0]) + 1
        raise RowsDoNotFollow(
            f"row index {raw[INDEX_COLUMN].iloc[row]} after {raw[INDEX_COLUMN].iloc[row - 1]}:"
            f" {steps[row - 1] - 1:g} line(s) missing (the index numbers the rows 0, 1, 2, "
            "...: a gap in the recording would join samples 50 ms apart that are not)",
            file=path,
            column="(row index)",
            row=row,
        )


def _check_no_repeated_line(raw: pd.DataFrame, path: Path) -> None:
    """No two lines may agree in every signal: sensor noise makes that impossible in a
    recording (none of the published files has one), so it is a line written twice."""
    signals = raw.drop(columns=[INDEX_COLUMN], errors="ignore")
    repeated = np.flatnonzero(signals.duplicated(keep="first").to_numpy())
    if len(repeated):
        row = int(repeated[0])
        first = int(np.flatnonzero((signals == signals.iloc[row]).all(axis=1).to_numpy())[0])
        raise DataError(
            f"the line repeats row {first} in every column (a line written twice)",
            file=path,
            row=row,
        )


def load_processed(
    path: str | Path, *, participant: int, task: str, task_codes: Sequence[str] | None = None
) -> pd.DataFrame:
    """Load and validate one Processed file as a canonical frame (see module docstring);
    ``task_codes`` as in ``canonical_from_processed``. A value too large to compute with
    is refused here, then a value no device records (``exogen.data.device``)."""
    frame = canonical_from_processed(
        read_processed_csv(path),
        source=path,
        participant=participant,
        task=task,
        task_codes=task_codes,
    )
    signals = list(SIGNALS)
    check_magnitude(frame.loc[:, signals].to_numpy(), [_published(c) for c in signals], path)
    check_device_values(frame, path, {c: _published(c) for c in frame.columns})
    return frame


def canonical_from_processed(
    raw: pd.DataFrame,
    *,
    source: str | Path,
    participant: int,
    task: str,
    task_codes: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Validate a frame with the published Processed columns and make it canonical.

    ``source`` names the file (or generator) in error messages. Every dataset, real or
    synthetic, passes through here, so every frame downstream meets the same checks.
    ``task_codes`` are the dataset's own task codes (default: PeARL's six), so that a
    user's dataset may name its tasks as it likes.
    """
    task_code = _checked_task(task, source, task_codes)
    _check_columns(raw, source)
    signals = pd.DataFrame(
        {
            PROCESSED_TO_CANONICAL[c]: numeric_column(raw[c], c, source, finite=False)
            for c in PROCESSED_COLUMNS
        }
    )
    starts = _recording_starts(signals, source)
    _check_finite(signals, starts, source)

    frame = signals.loc[:, list(SIGNALS)]
    frame[RECORDING] = np.cumsum(starts) - 1
    frame[BLOCK] = _block_index(frame, starts)
    frame[ROW] = np.arange(len(frame), dtype=np.int64)
    frame.insert(0, TASK, pd.Categorical([task_code] * len(frame)))
    frame.insert(0, PARTICIPANT, np.full(len(frame), participant, dtype=np.int64))
    frame.attrs["source"] = str(source)
    return frame


def _checked_task(code: str, source: str | Path, task_codes: Sequence[str] | None) -> str:
    if task_codes is not None:
        if code not in task_codes:
            raise DataError(str(UnknownNameError("task", code, tuple(task_codes))), file=source)
        return code
    try:
        return task(code).code
    except KeyError as exc:
        raise DataError(str(exc), file=source) from None


def _check_columns(raw: pd.DataFrame, source: str | Path) -> None:
    present = [c for c in raw.columns if c != INDEX_COLUMN]
    if set(MODEL_FILE_MARKS) <= set(present):
        raise DataError(
            "a Model file (the device's log: its columns device_type, time, ...), not a "
            "Processed file; make one from it first: exogen data process FILE --out "
            "Processed_data_<TASK>.csv",
            file=source,
        )
    require_exact_columns(present, PROCESSED_COLUMNS, kind="a Processed file", source=source)


def _recording_starts(signals: pd.DataFrame, source: str | Path) -> np.ndarray:
    """Boolean per row: a recording starts here (all backward deltas NaN, or row 0)."""
    deltas = np.isnan(signals.loc[:, list(BACKWARD_DELTAS)].to_numpy())
    all_nan = deltas.all(axis=1)
    partial = np.flatnonzero(deltas.any(axis=1) & ~all_nan)
    if len(partial):
        row = int(partial[0])
        column = BACKWARD_DELTAS[int(np.flatnonzero(deltas[row])[0])]
        raise DataError(
            "NaN in some but not all backward-delta columns; only a recording's first row "
            "has NaN deltas, and then in all four",
            file=source,
            column=_published(column),
            row=row,
        )
    starts = all_nan.copy()
    starts[0] = True
    return starts


def _check_finite(signals: pd.DataFrame, starts: np.ndarray, source: str | Path) -> None:
    values = signals.to_numpy()
    bad = ~np.isfinite(values)
    delta_positions = [signals.columns.get_loc(c) for c in BACKWARD_DELTAS]
    bad[np.ix_(starts, delta_positions)] &= ~np.isnan(values[np.ix_(starts, delta_positions)])
    rows, cols = np.nonzero(bad)
    if len(rows):
        row, col = int(rows[0]), int(cols[0])
        raise DataError(
            f"non-finite value {values[row, col]} outside the documented NaN rows "
            "(only the backward deltas of a recording's first row may be NaN)",
            file=source,
            column=_published(signals.columns[col]),
            row=row,
        )


def _block_index(frame: pd.DataFrame, starts: np.ndarray) -> np.ndarray:
    thresholds = frame.loc[:, list(ROBOT_ACTION)].to_numpy()
    changed = np.zeros(len(frame), dtype=bool)
    changed[1:] = (thresholds[1:] != thresholds[:-1]).any(axis=1)
    return np.cumsum(changed | starts) - 1


def _published(canonical: str) -> str:
    return CANONICAL_TO_PROCESSED.get(canonical, canonical)
