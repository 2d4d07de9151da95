"""Model-file loader: every validation on crafted files, and the facts of the real files."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exogen.data.model_files import (
    FIELDS,
    NUMERIC_COLUMNS,
    REQUIRED_COLUMNS,
    load_model_file,
    parse_file_name,
)
from exogen.errors import DataError
from tests.data.model_file_lines import NAME, synthetic_lines, write


def column(name: str) -> int:
    return REQUIRED_COLUMNS.index(name)


def error_of(path: Path) -> DataError:
    with pytest.raises(DataError) as info:
        load_model_file(path)
    assert str(path) in str(info.value)
    return info.value


def test_well_formed_file_is_read_with_its_name_and_values(tmp_path: Path) -> None:
    lines = synthetic_lines(7)
    recording = load_model_file(write(tmp_path / NAME, lines))
    assert (recording.stamp, recording.task) == ("20240102-030405", "LR")
    assert recording.started == datetime(2024, 1, 2, 3, 4, 5)
    assert recording.participant is None  # not in a participantN folder
    assert recording.dropped == ()
    assert list(recording.frame.columns) == list(NUMERIC_COLUMNS)
    assert recording.frame["gyro_z_E"].tolist() == [
        float(line[column("gyro_z_E")]) for line in lines
    ]
    assert recording.frame["Bi_cl_E_T"].dtype == np.int64
    assert recording.frame["Bi_cl_E_T"].tolist() == [50, 50, 50, 45, 45, 45, 40]


def test_participant_comes_from_the_folder(tmp_path: Path) -> None:
    folder = tmp_path / "participant7"
    folder.mkdir()
    assert load_model_file(write(folder / NAME, synthetic_lines(3))).participant == 7


def test_every_numeric_field_has_its_meaning_and_unit_documented() -> None:
    assert set(FIELDS) == set(NUMERIC_COLUMNS)
    assert "rad/s" in FIELDS["gyro_z_E"] and "rad/s" in FIELDS["gyro_z_H"]
    assert FIELDS["time"].startswith("elbow device clock, s")


def test_trailing_non_elbow_line_is_dropped_and_reported(tmp_path: Path) -> None:
    lines = synthetic_lines(5)
    lines[-1][column("device_type")] = "F"
    lines[-1][column("time")] = "3"  # runs backwards, as in the real cut-off line
    recording = load_model_file(write(tmp_path / NAME, lines))
    assert len(recording.frame) == 4
    assert [(d.row, d.device_type) for d in recording.dropped] == [(4, "F")]


def test_non_elbow_line_in_the_middle_is_an_error(tmp_path: Path) -> None:
    lines = synthetic_lines(5)
    lines[2][column("device_type")] = "H"
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.column, error.row) == ("device_type", 2)


def test_empty_file(tmp_path: Path) -> None:
    path = tmp_path / NAME
    path.write_text("")
    assert "empty file" in str(error_of(path))


def test_header_only(tmp_path: Path) -> None:
    assert "header only" in str(error_of(write(tmp_path / NAME, [])))


def test_missing_gyro_column(tmp_path: Path) -> None:
    keep = [i for i, name in enumerate(REQUIRED_COLUMNS) if name != "gyro_z_H"]
    header = [REQUIRED_COLUMNS[i] for i in keep]
    lines = [[line[i] for i in keep] for line in synthetic_lines(3)]
    error = error_of(write(tmp_path / NAME, lines, header))
    assert error.column == "gyro_z_H" and "missing column" in str(error)


def test_unexpected_column(tmp_path: Path) -> None:
    header = [*REQUIRED_COLUMNS, "extra"]
    lines = [[*line, "1"] for line in synthetic_lines(3)]
    assert error_of(write(tmp_path / NAME, lines, header)).column == "extra"


def test_truncated_line_names_its_row_and_first_missing_column(tmp_path: Path) -> None:
    lines = synthetic_lines(6)
    lines[3] = lines[3][:20]
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.row, error.column) == (3, REQUIRED_COLUMNS[20])
    assert "truncated line: 20 fields, the header has 34" in str(error)


def test_truncated_last_line_is_an_error_too(tmp_path: Path) -> None:
    lines = synthetic_lines(6)
    lines[-1] = lines[-1][:5]
    assert error_of(write(tmp_path / NAME, lines)).row == 5


def test_line_with_extra_fields(tmp_path: Path) -> None:
    lines = synthetic_lines(4)
    lines[1].append("9")
    error = error_of(write(tmp_path / NAME, lines))
    assert error.row == 1 and "extra fields" in str(error)


@pytest.mark.parametrize(
    ("value", "words"), [("abc", "non-numeric"), ("", "empty value"), ("inf", "non-finite")]
)
def test_bad_numeric_value(tmp_path: Path, value: str, words: str) -> None:
    lines = synthetic_lines(5)
    lines[4][column("accl_y_H")] = value
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.column, error.row) == ("accl_y_H", 4) and words in str(error)


def test_fractional_threshold(tmp_path: Path) -> None:
    lines = synthetic_lines(4)
    lines[2][column("Op_op_E_T")] = "12.5"
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.column, error.row) == ("Op_op_E_T", 2)


def test_hand_device_type_must_be_h(tmp_path: Path) -> None:
    lines = synthetic_lines(4)
    lines[1][column("device_type_H")] = "E"
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.column, error.row) == ("device_type_H", 1)


@pytest.mark.parametrize("name", ["time", "time_H"])
@pytest.mark.parametrize("step", [0.0, -1.0])
def test_time_not_strictly_increasing(tmp_path: Path, name: str, step: float) -> None:
    lines = synthetic_lines(6)
    lines[4][column(name)] = repr(float(lines[3][column(name)]) + step)
    error = error_of(write(tmp_path / NAME, lines))
    assert (error.column, error.row) == (name, 4) and "not strictly increasing" in str(error)


def test_no_elbow_line_at_all(tmp_path: Path) -> None:
    lines = synthetic_lines(2)
    for line in lines:
        line[column("device_type")] = "F"
    assert "no line with device_type 'E'" in str(error_of(write(tmp_path / NAME, lines)))


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("Model_data_20240102_V.csv", "not a Model file name"),
        ("Processed_data_V.csv", "not a Model file name"),
        ("Model_data_20240102-030405_Jumping.csv", "unknown task file word 'Jumping'"),
        ("Model_data_20241302-030405_V.csv", "not a valid date"),
    ],
)
def test_bad_file_name(tmp_path: Path, name: str, words: str) -> None:
    assert words in str(error_of(write(tmp_path / name, synthetic_lines(2))))


def test_missing_file(tmp_path: Path) -> None:
    assert "no such file" in str(error_of(tmp_path / NAME))


def test_file_name_words_map_to_task_codes() -> None:
    assert parse_file_name("Model_data_20231212-125253_Push.csv") == ("20231212-125253", "P")
    assert parse_file_name("x/Model_data_20231212-115301_RightFootLeftEye.csv")[1] == "RL"


REAL = {
    "participant1/Model_data_20231212-104544_V.csv": (5223, ()),
    "participant1/Model_data_20231212-115301_RightFootLeftEye.csv": (4176, ((4176, "F"),)),
    "participant3/Model_data_20231212-132722_H.csv": (1713, ()),
}


@pytest.mark.parametrize("relative", sorted(REAL))
def test_real_files_keep_their_elbow_lines(pearl_root: Path, relative: str) -> None:
    rows, dropped = REAL[relative]
    recording = load_model_file(pearl_root / relative)
    assert len(recording.frame) == rows
    assert tuple((d.row, d.device_type) for d in recording.dropped) == dropped
    assert recording.participant == int(relative[len("participant")])
    assert recording.frame.index.equals(pd.RangeIndex(rows))  # the file's first rows
