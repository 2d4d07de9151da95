"""Locating a recording in its published Processed file, and the per-column comparison."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.schema import PROCESSED_COLUMNS
from exogen.errors import DataError
from exogen.preprocess.reproduction import (
    DELTA_COLUMNS,
    EXACT_COLUMNS,
    available_model_files,
    column_errors,
    locate_recording,
    reproduction_errors,
)
from tests.preprocess.published_slices import MODEL_FILES, SLICES


def crafted(efforts: list[float]) -> pd.DataFrame:
    """A one-recording Processed-columns frame with these efforts (thresholds 50)."""
    n = len(efforts)
    frame = pd.DataFrame({c: np.arange(n, dtype=float) for c in PROCESSED_COLUMNS})
    for column in EXACT_COLUMNS:
        frame[column] = efforts if "effort" in column else 50
    frame.loc[0, list(DELTA_COLUMNS)] = np.nan
    return frame


def test_the_registry_lists_the_eight_available_model_files() -> None:
    assert available_model_files() == MODEL_FILES


def test_locates_the_recording_among_the_recording_starts() -> None:
    first, second = crafted([1, 2, 3, 4]), crafted([5, 6, 7])
    published = pd.concat([first, second], ignore_index=True)
    assert locate_recording(second, published, source="x") == 4
    assert locate_recording(first, published, source="x") == 0


def test_a_match_that_does_not_start_a_recording_is_no_match() -> None:
    published = crafted([1, 2, 3, 4, 5])
    with pytest.raises(DataError, match="0 recording starts"):
        locate_recording(crafted([3, 4]), published, source="x")


def test_a_recording_that_is_longer_in_the_published_file_is_an_error() -> None:
    with pytest.raises(DataError, match="has 5 rows, the pipeline made 3"):
        locate_recording(crafted([1, 2, 3]), crafted([1, 2, 3, 4, 5]), source="x")


def test_nan_where_the_other_side_has_a_number_is_an_infinite_error() -> None:
    ours, theirs = crafted([1, 2, 3]), crafted([1, 2, 3])
    theirs.loc[1, "psi_gyro_H"] = np.nan
    ours.loc[2, "psi_gyro_E"] += 0.25
    errors = column_errors(ours, theirs)
    assert errors["psi_gyro_H"] == np.inf
    assert errors["psi_gyro_E"] == 0.25
    assert errors["del_psi_gyro_E"] == 0.0  # NaN on row 0 on both sides


def test_every_available_model_file_is_reproduced(pearl_root) -> None:
    errors = reproduction_errors()
    found = errors.drop_duplicates("stamp").set_index("stamp")
    for relative, (processed, start, rows) in SLICES.items():
        stamp = relative.split("_")[2]
        assert found.loc[stamp, ["processed_file", "offset", "rows"]].tolist() == [
            processed,
            start,
            rows,
        ]
    assert len(errors) == len(SLICES) * len(PROCESSED_COLUMNS)
    assert errors["ok"].all()
    exact = errors["column"].isin(EXACT_COLUMNS)
    assert (errors.loc[exact, "max_abs_error"] == 0).all()
    assert errors.loc[~exact, "max_abs_error"].max() <= 1e-9  # measured 1.6e-10
    assert errors.groupby("stamp")["dropped_lines"].first().to_dict()["20231212-115301"] == 1


def test_a_tolerance_below_the_rounding_fails(pearl_root) -> None:
    errors = reproduction_errors(["participant1/Model_data_20231212-104544_V.csv"], tolerance=1e-15)
    failed = errors.loc[~errors["ok"], "column"]
    assert set(failed) <= set(PROCESSED_COLUMNS) - set(EXACT_COLUMNS)
    assert "psi_gyro_E" in set(failed)
