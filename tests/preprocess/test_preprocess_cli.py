"""`exogen data process | check-processing | imu-timing` on the real files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.processed import canonical_from_processed, load_processed

runner = CliRunner()
WIDE = {"COLUMNS": "200"}
RL = (
    "participant1/Model_data_20231212-115853_RightFootLeftEye.csv",
    "participant1/Model_data_20231212-115301_RightFootLeftEye.csv",
)


def test_process_writes_the_published_rows(tmp_path: Path, pearl_root: Path, published_file):
    out = tmp_path / "Processed_data_RL.csv"
    result = runner.invoke(
        app, ["data", "process", *(str(pearl_root / r) for r in RL), "--out", str(out)], env=WIDE
    )
    assert result.exit_code == 0, result.output
    said = " ".join(result.output.split())  # the console may wrap long paths
    assert "13613 rows, 2 recording(s)" in said
    assert "dropped row 4176 ('F'" in said
    ours = load_processed(out, participant=1, task="RL")
    theirs = canonical_from_processed(
        published_file("participant1/Processed_data_RL.csv").iloc[:13613],
        source="published",
        participant=1,
        task="RL",
    )
    assert list(ours.columns) == list(theirs.columns)
    floats = ours.select_dtypes("float").columns
    assert np.nanmax((ours[floats] - theirs[floats]).abs().to_numpy()) <= 1e-9  # measured 7.4e-11
    others = [c for c in ours.columns if c not in floats and c != "task"]
    assert ours[others].equals(theirs[others])


def test_process_reports_a_bad_file_with_status_3(tmp_path: Path) -> None:
    bad = tmp_path / "Model_data_20240101-000000_V.csv"
    bad.write_text("device_type,time\nE,1.0\n")
    result = runner.invoke(app, ["data", "process", str(bad), "--out", str(tmp_path / "o.csv")])
    assert result.exit_code == 3  # a data error
    assert str(bad) in result.output and "missing column" in result.output
    assert "Traceback" not in result.output


def test_check_processing_passes_on_the_real_files(pearl_root: Path) -> None:
    result = runner.invoke(app, ["data", "check-processing"], env=WIDE)
    assert result.exit_code == 0, result.output
    assert "all 8 recordings reproduced" in result.output
    assert "[14028, 14798)" in result.output  # participant 1 LR, the second recording


def test_check_processing_fails_when_the_tolerance_is_below_rounding(pearl_root: Path) -> None:
    result = runner.invoke(app, ["data", "check-processing", "--tolerance", "1e-14"], env=WIDE)
    assert result.exit_code == 4  # a check failed
    assert "over tolerance" in result.output


def test_imu_timing_of_one_file(pearl_root: Path) -> None:
    path = pearl_root / "participant1/Model_data_20231212-104544_V.csv"
    result = runner.invoke(app, ["data", "imu-timing", str(path)], env=WIDE)
    assert result.exit_code == 0, result.output
    rows = [line.split() for line in result.output.splitlines() if "104544" in line]
    assert [row[3] for row in rows] == ["E", "H"]
    assert float(rows[0][5]) > 0.5  # over half of the elbow IMU lines are interpolated


def test_process_never_overwrites_a_raw_recording(tmp_path: Path, pearl_root: Path) -> None:
    import hashlib
    import os
    import shutil

    raw = tmp_path / Path(RL[1]).name
    shutil.copy(pearl_root / RL[1], raw)
    os.link(raw, tmp_path / "hard_link.csv")
    before = hashlib.sha256(raw.read_bytes()).hexdigest()
    for out in (raw, tmp_path / "hard_link.csv"):
        result = runner.invoke(app, ["data", "process", str(raw), "--out", str(out)], env=WIDE)
        assert result.exit_code == 2, result.output
        assert "is the input recording" in result.output and "Traceback" not in result.output
    assert hashlib.sha256(raw.read_bytes()).hexdigest() == before


def test_a_non_finite_output_names_its_row_and_column_and_writes_nothing(tmp_path: Path):
    import pytest

    from exogen.data.schema import PROCESSED_COLUMNS
    from exogen.errors import DataError
    from exogen.preprocess.pipeline import write_processed_csv

    frame = pd.DataFrame({c: np.arange(5.0) for c in PROCESSED_COLUMNS})
    frame.loc[0, [c for c in PROCESSED_COLUMNS if c.startswith("del_")]] = np.nan  # a start
    write_processed_csv(frame, tmp_path / "ok.csv")  # a recording's first deltas are NaN
    frame.loc[3, "filtered_gyro_z_E"] = np.inf
    out = tmp_path / "bad.csv"
    with pytest.raises(DataError, match="non-finite value inf") as caught:
        write_processed_csv(frame, out)
    assert caught.value.row == 3 and caught.value.column == "filtered_gyro_z_E"
    assert not out.exists() and not list(tmp_path.glob(".bad.csv*"))
