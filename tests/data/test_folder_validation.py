"""Validation of a user's files, each case on a crafted file: the exact error class, one
line naming file, row and column, the exit status of the CLI (3, a data error), and the
input files left as they were."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.folder import FolderDataset
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.errors import DataError
from tests.data.folder_helpers import describe, hashes, processed_frame, write_csv

runner = CliRunner()


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))


def folder_with(tmp_path, write, description=None):
    """A folder of three good files and participant 1's H file written by ``write(path)``."""
    root = tmp_path / "data"
    write_csv(processed_frame(12, seed=1), root / "participant1" / "Processed_data_V.csv")
    write_csv(processed_frame(12, seed=2), root / "participant2" / "Processed_data_H.csv")
    write_csv(processed_frame(12, seed=3), root / "participant2" / "Processed_data_V.csv")
    bad = root / "participant1" / "Processed_data_H.csv"
    bad.parent.mkdir(parents=True, exist_ok=True)
    write(bad)
    if description is not None:
        describe(root, description)
    return root, bad


def assert_data_error(root, bad, *, column, row, words):
    """The error through the API and through `exogen data info --data` (exit 3)."""
    before = hashes(root)
    with pytest.raises(DataError) as info:
        FolderDataset(root).load_task(1, "H")
    error = info.value
    assert (error.file, error.column, error.row) == (str(bad), column, row)
    assert words in str(error)
    result = runner.invoke(app, ["data", "info", "--data", str(root)])
    assert result.exit_code == 3, result.output
    line = result.output.strip()
    assert "\n" not in line and "Traceback" not in line
    assert f"file {bad}" in line and words in line
    if column is not None:
        assert f"column {column!r}" in line
    if row is not None:
        assert f"row {row}" in line
    assert hashes(root) == before


def frame_with(**changes):
    """The crafted frame with cells changed: ``column=(row, value)``."""
    raw = processed_frame(12)
    for column, (row, value) in changes.items():
        raw[column] = raw[column].astype(object if isinstance(value, str) else float)
        raw.loc[row, column] = value
    return raw


@pytest.mark.parametrize(
    ("sep", "named", "setting"), [(";", "';'", '";"'), (" ", "spaces", "whitespace")]
)
def test_another_delimiter_is_named_with_the_setting_to_use(tmp_path, sep, named, setting):
    root, bad = folder_with(tmp_path, lambda p: processed_frame(12).to_csv(p, sep=sep))
    assert_data_error(
        root, bad, column=None, row=None, words="every column is missing: the header reads as"
    )
    with pytest.raises(DataError, match=f"looks separated by {named}.*delimiter: {setting}"):
        FolderDataset(root).load_task(1, "H")


@pytest.mark.parametrize(("sep", "setting"), [(";", ";"), (" ", "whitespace"), ("\t", "\t")])
def test_the_delimiter_set_in_the_description_reads_the_file(tmp_path, sep, setting):
    raw = processed_frame(12)
    # NaN written as such: between spaces an empty field would not be a field
    root, _ = folder_with(
        tmp_path, lambda p: raw.to_csv(p, sep=sep, na_rep="NaN"), {"delimiter": setting}
    )
    frame = FolderDataset(root).load_task(1, "H")
    np.testing.assert_array_equal(frame["elbow_angle"], raw["psi_gyro_E"])


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    raw = processed_frame(12)
    root, bad = folder_with(tmp_path, lambda p: raw.to_csv(p, encoding="utf-8-sig"))
    assert bad.read_bytes().startswith(b"\xef\xbb\xbf")
    frame = FolderDataset(root).load_task(1, "H")
    np.testing.assert_array_equal(frame["hand_open_effort"], raw["Op_op_effort"])


def test_a_byte_that_is_not_utf8_names_its_row_and_column(tmp_path):
    def write(path):
        write_csv(frame_with(Tr_op_effort=(3, "x")), path)
        path.write_bytes(path.read_bytes().replace(b",x,", b",\xff,"))

    root, bad = folder_with(tmp_path, write)
    assert_data_error(root, bad, column="Tr_op_effort", row=3, words="byte 0xff is not UTF-8")


def test_a_duplicated_row_names_both_rows(tmp_path):
    raw = processed_frame(12)
    raw.iloc[7] = raw.iloc[6]
    root, bad = folder_with(tmp_path, lambda p: write_csv(raw, p, index=False))
    assert_data_error(root, bad, column=None, row=7, words="every value equals row 6's")


def test_a_duplicated_time_stamp_names_its_row(tmp_path):
    times = np.arange(12) * 0.05
    times[5] = times[4]
    raw = processed_frame(12).assign(t=times)
    root, bad = folder_with(tmp_path, lambda p: write_csv(raw, p), {"time_column": "t"})
    # the other files have no time column: only participant 1's H is loaded here
    assert_data_error_api_only(
        root, bad, column="t", row=5, words="time not strictly increasing: duplicated value"
    )


def assert_data_error_api_only(root, bad, *, column, row, words):
    with pytest.raises(DataError) as info:
        FolderDataset(root).load_task(1, "H")
    assert (info.value.file, info.value.column, info.value.row) == (str(bad), column, row)
    assert words in str(info.value)


@pytest.mark.parametrize(
    ("changes", "column", "row", "words"),
    [
        ({"psi_gyro_H": (4, np.inf)}, "psi_gyro_H", 4, "non-finite value inf"),
        ({"Bi_cl_effort": (9, 1e308)}, "Bi_cl_effort", 9, "absurd value 1e+308"),
        ({"Cl_cl_E_T": (2, 47.5)}, "Cl_cl_E_T", 2, "fractional threshold 47.5"),
        ({"Op_op_E_T": (3, 250.0)}, "Op_op_E_T", 3, "threshold 250 outside the device's range"),
        ({"Op_op_effort": (8, "oops")}, "Op_op_effort", 8, "non-numeric value 'oops'"),
    ],
)
def test_a_bad_value_names_its_row_and_column(tmp_path, changes, column, row, words):
    root, bad = folder_with(tmp_path, lambda p: write_csv(frame_with(**changes), p))
    assert_data_error(root, bad, column=column, row=row, words=words)


def test_errors_name_the_column_as_the_file_names_it(tmp_path):
    raw = frame_with(Bi_cl_effort=(9, 1e308), psi_gyro_H=(2, np.nan))
    renamed = raw.rename(columns={"Bi_cl_effort": "EMG biceps", "psi_gyro_H": "wrist"})
    root, bad = folder_with(
        tmp_path,
        lambda p: write_csv(renamed, p),
        {
            "columns": {
                "EMG biceps": "biceps_effort",
                "wrist": {"column": "wrist_angle", "unit": "rad"},
            }
        },
    )
    assert_data_error(root, bad, column="wrist", row=2, words="non-finite value nan")


@pytest.mark.parametrize(
    ("write", "column", "row", "words"),
    [
        (lambda p: p.write_text(""), None, None, "empty file"),
        (lambda p: write_csv(processed_frame(12).iloc[:0], p), None, None, "header only"),
        (
            lambda p: write_csv(processed_frame(12).drop(columns="Tr_op_E_T"), p),
            "triceps_threshold",
            None,
            "missing column(s) ['triceps_threshold']",
        ),
        (
            lambda p: write_csv(processed_frame(12).assign(extra=1.0), p),
            "extra",
            None,
            "unexpected column(s) ['extra']",
        ),
        (
            lambda p: p.write_text(
                write_csv(processed_frame(4), p).read_text() + "1,2,3" * 9 + "\n"
            ),
            None,
            4,
            "not a well-formed table",
        ),
    ],
)
def test_a_file_of_the_wrong_shape_is_named(tmp_path, write, column, row, words):
    root, bad = folder_with(tmp_path, write)
    assert_data_error(root, bad, column=column, row=row, words=words)


def test_too_few_rows_for_the_folds_names_the_file(tmp_path):
    root, bad = folder_with(tmp_path, lambda p: write_csv(processed_frame(4), p))
    before = hashes(root)
    result = runner.invoke(
        app,
        [
            "study",
            "--data",
            str(root),
            "-a",
            "ridge",
            "--preset",
            "full",
            "-p",
            "1",
            "-t",
            "H",
            "--out",
            str(tmp_path / "run"),
            "--no-progress",
        ],
    )
    assert result.exit_code == 3, result.output
    line = result.output.strip()
    assert "\n" not in line
    assert f"file {bad}" in line and "too few rows" in line and "fewer than 5 folds" in line
    assert hashes(root) == before


def test_too_few_rows_for_the_averaged_trials_names_the_file(tmp_path):
    # 8 rows in two threshold blocks of 4: 3 forward-delta samples each, 6 in all: enough
    # for 5 folds, not for 4 trials of at least 2 samples
    root, bad = folder_with(tmp_path, lambda p: write_csv(processed_frame(8), p))
    result = runner.invoke(
        app,
        [
            "study",
            "--data",
            str(root),
            "-a",
            "ridge",
            "-p",
            "1",
            "-t",
            "H",
            "-j",
            "1",
            "--out",
            str(tmp_path / "run"),
            "--no-progress",
        ],
    )
    assert result.exit_code == 3, result.output
    line = result.output.strip()
    assert "\n" not in line and f"file {bad}" in line
    assert "field 'selection.n_trials'" in line and "6 sample(s), fewer than 2 per trial" in line


def test_two_columns_for_one_canonical_column_are_an_error(tmp_path):
    raw = processed_frame(12)
    raw["elbow"] = raw["psi_gyro_E"]
    root, bad = folder_with(
        tmp_path, lambda p: write_csv(raw, p), {"columns": {"elbow": "elbow_angle"}}
    )
    assert_data_error(
        root, bad, column="elbow", row=None, words="column 'psi_gyro_E' is already 'elbow_angle'"
    )


def test_one_bad_file_never_stops_the_others_being_assessed(tmp_path):
    def write(path):
        write_csv(frame_with(Cl_cl_E_T=(2, 47.5)), path)

    root, bad = folder_with(tmp_path, write)
    result = runner.invoke(app, ["data", "quality", "--data", str(root), "--json"])
    assert result.exit_code == 4, result.output
    findings = json.loads(result.stdout)
    failed = [f for f in findings if f["check"] == "load_failed"]
    assert [(f["file"], f["column"], f["row"]) for f in failed] == [(str(bad), "Cl_cl_E_T", 2)]
    assessed = {f["file"] for f in findings if f["check"] != "load_failed" and f["file"]}
    good = {
        str(root / "participant1" / "Processed_data_V.csv"),
        str(root / "participant2" / "Processed_data_H.csv"),
        str(root / "participant2" / "Processed_data_V.csv"),
    }
    assert good <= assessed


def test_cr_line_ends_are_named_as_such(tmp_path):
    """Every line ended by a CR alone read as "header only", or as a header of one field."""
    text = processed_frame(12).to_csv()
    root, bad = folder_with(tmp_path, lambda p: p.write_bytes(text.replace("\n", "\r").encode()))
    assert_data_error(root, bad, column=None, row=None, words="carriage return alone (CR,")


def test_a_comment_first_line_is_named_as_such(tmp_path):
    """It read as a header of one column separated by spaces: set `delimiter: whitespace`."""
    text = "# exported by LabVIEW 2019\n" + processed_frame(12).to_csv()
    root, bad = folder_with(tmp_path, lambda p: p.write_text(text))
    assert_data_error(
        root, bad, column=None, row=None, words="the first line is a comment ('# exported by"
    )
