"""Does the pipeline reproduce the published Processed files? Per recording and column.

Each available Model file is processed on its own and located in its task's published
Processed file: among the rows where a recording starts (all backward deltas NaN), the
one where the next ``len(recording)`` rows carry exactly the same efforts and thresholds.
The error of a column is the maximum absolute difference over those rows; a NaN where
the other side has a number counts as an infinite error. Efforts and thresholds must be
equal; the filtered columns within a tolerance. The default, 1e-8, covers both filters at
their measured precision on the 8 available files: 1.6e-10 for the linear filter, 3.9e-9
for the UKF (pure-Python rounding over angles of hundreds of degrees).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.data.model_files import load_model_file, participant_from_path
from exogen.data.pearl import CHECKSUMS, fetch_file, processed_path
from exogen.data.processed import read_processed_csv
from exogen.data.schema import PROCESSED_COLUMNS
from exogen.errors import DataError
from exogen.preprocess.pipeline import ELBOW, HAND, PipelineConfig, process_recording

#: columns copied verbatim from the Model file: reproduced exactly or not at all
EXACT_COLUMNS: tuple[str, ...] = ELBOW.copied + HAND.copied
DELTA_COLUMNS: tuple[str, ...] = (
    ELBOW.angle_delta,
    ELBOW.rate_delta,
    HAND.angle_delta,
    HAND.rate_delta,
)
DEFAULT_TOLERANCE = 1e-8


def available_model_files() -> tuple[str, ...]:
    """Dataset-relative paths of the Model files the registry holds (fetchable, verified)."""
    return tuple(sorted(p for p in CHECKSUMS if Path(p).name.startswith("Model_data_")))


def locate_recording(processed: pd.DataFrame, published: pd.DataFrame, *, source: str) -> int:
    """The row where ``processed`` (one recording) starts in ``published`` (its task)."""
    n = len(processed)
    starts = np.flatnonzero(published.loc[:, list(DELTA_COLUMNS)].isna().all(axis=1).to_numpy())
    ends = np.append(starts[1:], len(published))
    target = processed.loc[:, list(EXACT_COLUMNS)].to_numpy()
    values = published.loc[:, list(EXACT_COLUMNS)].to_numpy()
    found = [
        (int(start), int(end))
        for start, end in zip(starts, ends, strict=True)
        if start + n <= len(values) and np.array_equal(values[start : start + n], target)
    ]
    if len(found) != 1:
        raise DataError(
            f"{len(found)} recording starts (rows {[s for s, _ in found]}) are followed by the "
            f"{n} rows of efforts and thresholds of this recording; expected exactly one",
            file=source,
        )
    start, end = found[0]
    if end - start != n:
        raise DataError(
            f"the recording found at row {start} has {end - start} rows, the pipeline made {n}",
            file=source,
            row=start,
        )
    return start


def column_errors(ours: pd.DataFrame, theirs: pd.DataFrame) -> dict[str, float]:
    """Max absolute difference per Processed column (inf if NaN positions differ)."""
    errors = {}
    for column in PROCESSED_COLUMNS:
        a = ours[column].to_numpy(dtype=np.float64)
        b = theirs[column].to_numpy(dtype=np.float64)
        if not np.array_equal(np.isnan(a), np.isnan(b)):
            errors[column] = float("inf")
            continue
        both = ~np.isnan(a)
        errors[column] = float(np.max(np.abs(a[both] - b[both]), initial=0.0))
    return errors


def reproduction_errors(
    model_files: Sequence[str] | None = None,
    *,
    config: PipelineConfig = PipelineConfig(),
    tolerance: float = DEFAULT_TOLERANCE,
) -> pd.DataFrame:
    """Tidy table: one row per recording and Processed column, with its error and verdict.

    ``model_files`` are dataset-relative paths (default: every available Model file),
    fetched through ``exogen.data.pearl.fetch_file`` (``EXOGEN_DATA_DIR`` or the cache).
    """
    published_by_path: dict[str, pd.DataFrame] = {}
    records = []
    for relative in model_files or available_model_files():
        recording = load_model_file(fetch_file(relative))
        participant = participant_from_path(relative)
        if participant is None:
            raise DataError("not in a participantN folder of the dataset", file=relative)
        published_relative = processed_path(participant, recording.task)
        if published_relative not in published_by_path:
            published_by_path[published_relative] = read_processed_csv(
                fetch_file(published_relative)
            )
        published = published_by_path[published_relative]
        ours = process_recording(recording, config)
        offset = locate_recording(ours, published, source=published_relative)
        theirs = published.iloc[offset : offset + len(ours)].reset_index(drop=True)
        for column, error in column_errors(ours, theirs).items():
            allowed = 0.0 if column in EXACT_COLUMNS else tolerance
            records.append(
                {
                    "participant": participant,
                    "task": recording.task,
                    "stamp": recording.stamp,
                    "processed_file": published_relative,
                    "offset": offset,
                    "rows": len(ours),
                    "dropped_lines": len(recording.dropped),
                    "column": column,
                    "max_abs_error": error,
                    "tolerance": allowed,
                    "ok": error <= allowed,
                }
            )
    return pd.DataFrame.from_records(records)
