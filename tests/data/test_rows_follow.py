"""Recordings whose rows must follow one another (``exogen.data.continuity``): a file
decimated (one row in 5 kept, its row index renumbered) or cut (rows taken out and the
rest joined) is refused by the loaders and by ``exogen predict`` and reported by ``exogen
data quality`` (a ``rows_follow`` warning, as issue 37 asks) at the first row where the
rows stop following; so are a frame filtered
in memory and handed to ``FittedModel.predict``, time stamps with a gap inside a
threshold block, and a Model file of every other line. PeARL's published files, whose
deltas are the changes of their signals on every row, load as before (tests/data runs
them through the same loaders)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.data.folder import FolderDataset
from exogen.data.model_files import load_model_file
from exogen.data.processed import load_processed
from exogen.datasets import resolve_dataset
from exogen.errors import DataError
from tests.data.folder_helpers import describe, hashes, processed_frame, write_csv
from tests.data.model_file_lines import NAME as MODEL_NAME
from tests.data.model_file_lines import synthetic_lines, write
from tests.data.synthetic_cache import SMALL, cache_dir  # noqa: F401 (autouse)

runner = CliRunner()


@pytest.fixture(scope="module")
def raw() -> pd.DataFrame:
    """Task E of the small synthetic MyoPro as a Processed file holds it (one recording,
    its deltas the changes of its signals)."""
    return resolve_dataset("synthetic", SMALL).processed_frame(1, "E")


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> exogen.FittedModel:
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    )
    return exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)


def refused_everywhere(tmp_path: Path, model, text: str, where: tuple[int, str], words: str) -> str:
    """``text`` written as a Processed file: the loader and ``exogen predict`` (exit 3)
    refuse it, and ``exogen data quality`` warns of it (a ``rows_follow`` warning, exit 0,
    as issue 37 asks), each naming row and column ``where``; the file is unchanged and
    nothing is written."""
    path = tmp_path / "data" / "participant1" / "Processed_data_E.csv"
    path.parent.mkdir(parents=True)
    path.write_text(text)
    before = hashes(path.parent)
    with pytest.raises(DataError) as caught:
        load_processed(path, participant=1, task="E")
    assert (caught.value.row, caught.value.column) == where
    assert words in str(caught.value) and "\n" not in str(caught.value)
    saved = tmp_path / "model.skops"
    model.save(saved)
    out = tmp_path / "out" / "predictions.csv"
    result = runner.invoke(app, ["predict", str(saved), str(path), "-o", str(out)])
    assert result.exit_code == 3 and result.stderr.strip() == f"error: {caught.value}"
    quality = runner.invoke(app, ["data", "quality", str(path), "--json"])
    assert quality.exit_code == 0, quality.output  # a warning: no check failed
    (finding,) = json.loads(quality.stdout)
    assert (finding["severity"], finding["check"], finding["row"], finding["column"]) == (
        "warning",
        "rows_follow",
        *where,
    )
    assert finding["message"] == (
        f"{caught.value.reason}; every loader, exogen fit, predict and a study refuse the "
        "file until it holds its rows as recorded (its other checks did not run)"
    )
    assert hashes(path.parent) == before and not out.exists()
    return str(caught.value)


def renumbered(frame: pd.DataFrame) -> str:
    """``frame`` as a Processed file whose row index counts its own rows 0, 1, 2, ..."""
    return frame.reset_index(drop=True).to_csv()


def test_a_decimated_file_is_refused_at_its_second_row(tmp_path, model, raw):
    decimated = renumbered(raw.iloc[::5])
    where = (1, "del_psi_gyro_E")
    message = refused_everywhere(tmp_path, model, decimated, where, "one row in 5 kept?")
    # the numbers of the message, from the file itself: row 1 is the original row 5
    delta = raw["del_psi_gyro_E"].iloc[5]
    change = raw["psi_gyro_E"].iloc[5] - raw["psi_gyro_E"].iloc[0]
    assert f"backward delta {delta:g}, but psi_gyro_E changed by {change:g}" in message


def test_a_file_with_rows_cut_out_is_refused_where_they_were(tmp_path, model, raw):
    cut = pd.concat([raw.iloc[:40], raw.iloc[60:]])
    assert raw["psi_gyro_E"].iloc[60] != raw["psi_gyro_E"].iloc[40]  # it moved meanwhile
    words = "rows were taken out here, or the file joined"
    refused_everywhere(tmp_path, model, renumbered(cut), (40, "del_psi_gyro_E"), words)


@pytest.mark.parametrize(
    ("edit", "row", "words"),
    [
        (lambda f: pd.concat([f.iloc[:40], f.iloc[60:]]), 40, "row index 60 after 39: 20 line"),
        (lambda f: pd.concat([f.iloc[:6], f.iloc[5:]]), 6, "row index 5 after 5: the index"),
    ],
    ids=["rows cut out, the index kept", "a line written twice"],
)
def test_a_row_index_that_does_not_count_one_by_one_is_refused_where_it_breaks(
    tmp_path, model, raw, edit, row, words
):
    """The published files' first column numbers the rows 0, 1, 2, ...: a gap or a
    repeat in it is where the rows stop following one another."""
    refused_everywhere(tmp_path, model, edit(raw).to_csv(), (row, "(row index)"), words)


def test_a_file_whose_rows_follow_loads(tmp_path, raw):
    path = write_csv(raw, tmp_path / "Processed_data_E.csv")
    frame = load_processed(path, participant=1, task="E")
    assert len(frame) == len(raw) and frame["row"].tolist() == list(range(len(raw)))


def test_deltas_rounded_to_four_decimals_still_follow(tmp_path, raw):
    """A user's file written with four decimals: its deltas and its signals each rounded."""
    path = tmp_path / "Processed_data_E.csv"
    raw.to_csv(path, float_format="%.4f")
    assert len(load_processed(path, participant=1, task="E")) == len(raw)


# ---- a frame changed in memory, handed to predict ---------------------------------------


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return resolve_dataset("synthetic", SMALL).load_task(1, "E")


@pytest.mark.parametrize(
    ("edit", "at", "words"),
    [
        (lambda f: f.iloc[::5], 1, "row 5 follows row 0 within one threshold block of a "),
        (lambda f: f.drop(index=range(20, 30)), 20, "row 30 follows row 19 within one"),
        (
            lambda f: pd.concat([f.iloc[:10], f.iloc[9:]]),
            10,
            "row 9 appears twice (positions 9 and 10)",  # exogen.experiments.entry_checks
        ),
    ],
    ids=["every 5th row", "rows 20-29 dropped", "a row twice"],
)
def test_a_frame_whose_rows_do_not_follow_is_refused_by_predict(model, frame, edit, at, words):
    with pytest.raises(DataError) as caught:
        model.predict(edit(frame))
    assert (caught.value.column, caught.value.row) == ("row", at)
    assert words in str(caught.value)


def test_a_frame_renumbered_after_rows_were_cut_is_refused_by_its_deltas(model, frame):
    cut = pd.concat([frame.iloc[:40], frame.iloc[60:]]).reset_index(drop=True)
    cut["row"] = np.arange(len(cut))
    with pytest.raises(DataError) as caught:
        model.predict(cut)
    assert (caught.value.column, caught.value.row) == ("elbow_angle_backward_delta", 40)


def test_a_slice_of_a_frame_and_one_block_of_it_are_predicted(model, frame):
    """Rows that follow one another within each block: nothing was taken out of a block."""
    whole = model.predict(frame).set_index("row")
    for part in (frame.iloc[30:90], frame[frame["block"] == frame["block"].iloc[-1]]):
        predicted = model.predict(part).set_index("row")
        rows = predicted.index[predicted["reason"] == ""]
        assert len(rows) and np.allclose(
            predicted.loc[rows, model.outputs], whole.loc[rows, model.outputs]
        )


def test_nan_put_in_a_frame_is_not_blamed_on_a_file_or_the_model(model, frame):
    edited = frame.copy()
    edited.loc[5, "elbow_angle"] = np.nan
    with pytest.raises(DataError) as caught:
        model.predict(edited)
    message = str(caught.value)
    assert (caught.value.column, caught.value.row) == ("elbow_angle", 5)
    assert "non-finite value nan: no recording has one there" in message
    assert "put in the frame after it was read" in message and "damaged" not in message


# ---- time stamps ------------------------------------------------------------------------


def test_a_gap_in_the_time_stamps_inside_a_block_is_refused(tmp_path):
    root = tmp_path / "data"
    path = root / "participant1" / "Processed_data_H.csv"
    times = np.arange(12) * 0.05
    times[8:] += 2.0  # 2 s missing in the second threshold block (rows 6 to 11)
    write_csv(processed_frame(12).assign(t=times), path)
    describe(root, {"time_column": "t"})
    before = hashes(root)
    with pytest.raises(DataError) as caught:
        FolderDataset(root).load_task(1, "H")
    assert (caught.value.column, caught.value.row) == ("t", 8)
    assert "time stamps 2.05 s apart within a threshold block" in str(caught.value)
    quality = runner.invoke(app, ["data", "quality", "--data", str(root), "--json"])
    assert quality.exit_code == 0, quality.output
    (finding,) = [f for f in json.loads(quality.stdout) if f["check"] == "rows_follow"]
    assert (finding["severity"], finding["file"], finding["column"], finding["row"]) == (
        "warning",
        str(path),
        "t",
        8,
    )
    assert hashes(root) == before


def test_a_pause_between_threshold_blocks_is_read(tmp_path):
    """The device pauses at every threshold change (PeARL: 0.21 to 0.41 s)."""
    root = tmp_path / "data"
    path = root / "participant1" / "Processed_data_H.csv"
    times = np.arange(12) * 0.05
    times[6:] += 0.3  # the thresholds change at row 6
    write_csv(processed_frame(12).assign(t=times), path)
    describe(root, {"time_column": "t"})
    assert len(FolderDataset(root).load_task(1, "H")) == 12


def test_a_model_file_of_every_other_line_is_refused(tmp_path):
    lines = synthetic_lines(12)
    path = write(tmp_path / MODEL_NAME, lines[::2])
    with pytest.raises(DataError) as caught:
        load_model_file(path)
    assert caught.value.column == "time"
    assert "time stamps 0.1 s apart (median), but the MyoPro logs at about 20 Hz" in str(
        caught.value
    )
    assert "one row in 2 kept" in str(caught.value)
    quality = runner.invoke(app, ["data", "quality", str(path), "--json"])
    assert quality.exit_code == 0, quality.output
    (finding,) = json.loads(quality.stdout)
    assert (finding["severity"], finding["check"], finding["column"]) == (
        "warning",
        "rows_follow",
        "time",
    )
