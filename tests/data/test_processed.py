"""The Processed-file loader: canonical frames, recordings, blocks, and specific errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exogen.data.processed import canonical_from_processed, load_processed
from exogen.data.schema import PROCESSED_COLUMNS, SIGNALS
from exogen.errors import DataError
from tests.data.folder_helpers import crafted


def write(raw: pd.DataFrame, path: Path) -> Path:
    raw.to_csv(path)  # with the unnamed index column, as published
    return path


def test_crafted_file_loads_with_recordings_blocks_and_rows(tmp_path):
    frame = load_processed(write(crafted(), tmp_path / "p.csv"), participant=2, task="LR")
    assert list(frame.columns[:2]) == ["participant", "task"]
    assert set(SIGNALS) <= set(frame.columns)
    assert frame["recording"].tolist() == [0, 0, 0, 1, 1, 1]
    # threshold change at row 2 and recording join at row 3 both start a block
    assert frame["block"].tolist() == [0, 0, 1, 2, 2, 2]
    assert frame["row"].tolist() == list(range(6))
    assert (frame["participant"] == 2).all() and (frame["task"] == "LR").all()


@pytest.mark.parametrize(
    ("mutate", "column", "row", "words"),
    [
        (lambda r: r.drop(columns=["Tr_op_effort"]), "Tr_op_effort", None, "missing column"),
        (lambda r: r.assign(extra=1.0), "extra", None, "unexpected column"),
        (
            lambda r: r.astype({"Bi_cl_effort": object}).assign(
                Bi_cl_effort=[1.0, 2.0, 3.0, "oops", 5.0, 6.0]
            ),
            "Bi_cl_effort",
            3,
            "non-numeric",
        ),
        (lambda r: r.assign(psi_gyro_H=[0, 1, np.inf, 3, 4, 5.0]), "psi_gyro_H", 2, "non-finite"),
        (
            lambda r: r.assign(Op_op_effort=[0, 1, 2, 3, np.nan, 5.0]),
            "Op_op_effort",
            4,
            "non-finite",
        ),
    ],
)
def test_each_validation_error_names_file_column_and_row(tmp_path, mutate, column, row, words):
    path = write(mutate(crafted()), tmp_path / "bad.csv")
    with pytest.raises(DataError) as info:
        load_processed(path, participant=1, task="H")
    error = info.value
    assert error.file == str(path)
    assert error.column == column
    assert error.row == row
    assert words in str(error)
    assert str(path) in str(error)


def test_partial_nan_deltas_are_an_error(tmp_path):
    raw = crafted()
    raw.loc[4, "del_psi_gyro_H"] = np.nan
    with pytest.raises(DataError) as info:
        load_processed(write(raw, tmp_path / "p.csv"), participant=1, task="H")
    assert (info.value.column, info.value.row) == ("del_psi_gyro_H", 4)


def test_empty_and_header_only_files(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(DataError, match="empty file"):
        load_processed(empty, participant=1, task="H")
    header = tmp_path / "header.csv"
    header.write_text("," + ",".join(PROCESSED_COLUMNS) + "\n")
    with pytest.raises(DataError, match="header only"):
        load_processed(header, participant=1, task="H")


def test_unknown_task_code_lists_valid_codes(tmp_path):
    with pytest.raises(DataError, match=r"unknown task 'X'.*H, V, LR, RL, E, P"):
        canonical_from_processed(crafted(), source="x.csv", participant=1, task="X")
