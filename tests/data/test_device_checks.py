"""Recordings checked against the device and the data (``exogen.data.device`` and the
folder dataset's checks), the same for every entry point: a value no MyoPro wearer
records, a threshold outside the device's range, time stamps of another rate, a gap in
the row index, one file mapped to two tasks, one recording copied under two names, and a
task too short for its averaged trials. Each case: the error class, one line, the exit
status, and every file unchanged."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.data.folder import FolderDataset
from exogen.data.processed import load_processed
from exogen.errors import ConfigError, DataError
from tests.data.folder_helpers import describe, hashes, processed_folder, processed_frame, write_csv
from tests.data.synthetic_cache import SMALL, cache_dir  # noqa: F401 (autouse)

runner = CliRunner()


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    )
    fitted = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
    return Path(fitted.save(tmp_path_factory.mktemp("model") / "m.skops"))


def one_line(result, status: int) -> str:
    assert result.exit_code == status, result.output
    assert "Traceback" not in result.output
    (line,) = result.stderr.strip().splitlines()
    return line


# ---- a Processed file: exogen predict, exogen data quality, the Python loader ----------

CASES = {
    "an elbow angle of 9.9e5 degrees": (
        ("psi_gyro_E", 7, 9.9e5),
        "990000 degrees: beyond 3600 degrees, which no MyoPro wearer's joint reaches",
    ),
    "an angle of 1e9": (("psi_gyro_H", 3, 1e9), "absurd value 1e+09"),
    "a rate of 5000 deg/s": (("filtered_gyro_z_E", 4, 5000.0), "5000 deg/s: beyond 2000"),
    "a threshold of 500": (("Bi_cl_E_T", 2, 500.0), "threshold 500 outside the device's range"),
}


@pytest.mark.parametrize(("change", "words"), CASES.values(), ids=CASES.keys())
def test_every_entry_point_refuses_a_value_no_device_records(tmp_path, model, change, words):
    column, row, value = change
    raw = processed_frame(12)
    raw[column] = raw[column].astype(float)
    raw.loc[row, column] = value
    path = write_csv(raw, tmp_path / "data" / "participant1" / "Processed_data_H.csv")
    out = tmp_path / "predictions.csv"
    before = hashes(tmp_path / "data")
    with pytest.raises(DataError) as caught:
        load_processed(path, participant=1, task="H")
    assert (caught.value.column, caught.value.row) == (column, row)
    line = one_line(runner.invoke(app, ["predict", str(model), str(path), "-o", str(out)]), 3)
    assert line.startswith(f"error: file {path}, column {column!r}, row {row}: ") and words in line
    quality = runner.invoke(app, ["data", "quality", str(path), "--json"])
    assert quality.exit_code == 4
    (finding,) = json.loads(quality.stdout)
    assert finding["severity"] == "error" and words in finding["message"]
    assert hashes(tmp_path / "data") == before and not out.exists()


def test_a_gap_in_the_row_index_is_refused(tmp_path):
    path = write_csv(processed_frame(12).drop(index=[5, 6]), tmp_path / "Processed_data_H.csv")
    with pytest.raises(DataError, match=r"row index 7 after 4: 2 line\(s\) missing") as caught:
        load_processed(path, participant=1, task="H")
    assert (caught.value.column, caught.value.row) == ("(row index)", 5)


# ---- a folder dataset -------------------------------------------------------------------


def test_degrees_declared_as_radians_are_refused(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    path = root / "participant1" / "Processed_data_H.csv"
    raw = processed_frame(12)
    raw["psi_gyro_H"] = 90.0 + raw["psi_gyro_H"]  # degrees: about 90
    write_csv(raw, path)
    files = [{"participant": 1, "task": "H", "path": "participant1/Processed_data_H.csv"}]
    describe(
        root, {"files": files, "columns": {"psi_gyro_H": {"column": "wrist_angle", "unit": "rad"}}}
    )
    before = hashes(root)
    with pytest.raises(DataError, match=r"multiplied by 57\.3") as caught:
        FolderDataset(root).load_task(1, "H")
    assert caught.value.column == "psi_gyro_H" and "\n" not in str(caught.value)
    assert hashes(root) == before


@pytest.mark.parametrize(
    ("step", "words"),
    [(0.01, "recorded at about 100 Hz"), (50.0, "the stamps look like milliseconds")],
)
def test_time_stamps_of_another_rate_are_refused(tmp_path, step, words):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    path = root / "participant1" / "Processed_data_H.csv"
    write_csv(processed_frame(12).assign(t=np.arange(12) * step), path)
    describe(root, {"time_column": "t"})
    with pytest.raises(DataError) as caught:
        FolderDataset(root).load_task(1, "H")
    message = str(caught.value)
    assert f"time stamps {step:g} s apart (median), but field 'sampling_rate' is 20 Hz" in message
    assert words in message and caught.value.column == "t"


def test_stamps_at_the_declared_rate_are_read(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    path = root / "participant1" / "Processed_data_H.csv"
    write_csv(processed_frame(12).assign(t=np.arange(12) * 0.05), path)
    describe(root, {"time_column": "t"})
    assert len(FolderDataset(root).load_task(1, "H")) == 12


def test_one_file_mapped_to_two_tasks_is_refused(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    same = "participant1/Processed_data_H.csv"
    describe(
        root,
        {
            "files": [
                {"participant": 1, "task": "H", "path": same},
                {"participant": 1, "task": "V", "path": f"./{same}"},
            ]
        },
    )
    before = hashes(root)
    line = one_line(runner.invoke(app, ["data", "info", "--data", str(root)]), 2)
    assert "is mapped to participant 1, task 'H' and to participant 1, task 'V'" in line
    assert "map each file once" in line and hashes(root) == before
    with pytest.raises(ConfigError):
        FolderDataset(root)


def test_one_recording_copied_under_two_names_is_refused(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1, 2), tasks=("H",))
    shutil.copyfile(
        root / "participant1" / "Processed_data_H.csv",
        root / "participant2" / "Processed_data_H.csv",
    )
    before = hashes(root)
    line = one_line(runner.invoke(app, ["data", "info", "--data", str(root)]), 3)
    assert line.startswith(f"error: file {root / 'participant2' / 'Processed_data_H.csv'}: ")
    assert "the same content as participant1/Processed_data_H.csv" in line
    assert "participant 1, task 'H' and participant 2, task 'H' would read one recording" in line
    assert hashes(root) == before


def test_a_task_shorter_than_its_averaged_trials_is_named_in_the_label(tmp_path):
    root = processed_folder(tmp_path / "data", n_rows=40)
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "dataset": {"name": "folder", "params": {"path": str(root)}},
                "algorithms": ["ridge"],
                "selection": {"kind": "averaged_trials", "n_trials": 4, "length": 250},
                "n_jobs": 1,
            }
        )
    )
    out = tmp_path / "study"
    result = runner.invoke(app, ["study", "-c", str(config), "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    words = (
        "warning: averaged trials of 250 points made from fewer rows a trial, most points "
        "interpolated, in 4 of 4 tasks: participant 1 task H (40 rows: 10 a trial)"
    )
    assert words in (out / "summary.md").read_text() or words in (out / "config.yaml").read_text()
    assert words in result.stdout.replace("\n", " ") or words in (out / "summary.json").read_text()
