"""Model recordings -> Processed columns, against the published Processed files."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exogen.data.processed import canonical_from_processed, load_processed
from exogen.data.schema import PROCESSED_COLUMNS
from exogen.errors import ConfigError, DataError
from exogen.kalman_params import KalmanParams
from exogen.preprocess.pipeline import (
    PipelineConfig,
    process_recording,
    process_task,
    write_processed_csv,
)
from exogen.preprocess.reproduction import EXACT_COLUMNS
from tests.preprocess.published_slices import MODEL_FILES, SLICES

#: measured: the linear filter reproduces the published columns to 1.6e-10 (angles, which
#: reach hundreds of degrees; the deltas to 9e-12), the UKF the linear filter to 3.9e-9
#: (`exogen data check-processing [--method unscented]`)
TOLERANCE = 1e-9
UKF_TOLERANCE = 1e-8
FILTERED = tuple(c for c in PROCESSED_COLUMNS if c not in EXACT_COLUMNS)
RL_FIRST, RL_SECOND = (
    "participant1/Model_data_20231212-115301_RightFootLeftEye.csv",
    "participant1/Model_data_20231212-115853_RightFootLeftEye.csv",
)
SMALLEST = sorted(MODEL_FILES, key=lambda relative: SLICES[relative][2])[:3]


def assert_reproduces(ours: pd.DataFrame, theirs: pd.DataFrame) -> None:
    assert list(ours.columns) == list(PROCESSED_COLUMNS)
    assert len(ours) == len(theirs)
    for column in EXACT_COLUMNS:
        assert np.array_equal(ours[column].to_numpy(), theirs[column].to_numpy()), column
    for column in FILTERED:
        a, b = ours[column].to_numpy(), theirs[column].to_numpy()
        assert np.array_equal(np.isnan(a), np.isnan(b)), column
        assert np.nanmax(np.abs(a - b)) <= TOLERANCE, column


@pytest.mark.parametrize("relative", MODEL_FILES)
def test_every_processed_column_is_reproduced(recording_of, published_slice, relative) -> None:
    ours = process_recording(recording_of(relative))
    assert_reproduces(ours, published_slice(relative))
    # the deltas are NaN on the recording's first row only
    assert ours.loc[:, list(FILTERED)].isna().sum(axis=1).to_numpy().nonzero()[0].tolist() == [0]


@pytest.mark.parametrize("relative", SMALLEST)
def test_unscented_filter_agrees_on_whole_files(recording_of, relative) -> None:
    recording = recording_of(relative)
    linear = process_recording(recording)
    unscented = process_recording(recording, PipelineConfig(method="unscented"))
    assert np.nanmax(np.abs(unscented.to_numpy(float) - linear.to_numpy(float))) <= UKF_TOLERANCE


@pytest.mark.parametrize("relative", sorted(set(MODEL_FILES) - set(SMALLEST)))
def test_unscented_filter_agrees_on_the_first_rows_of_larger_files(recording_of, relative):
    # The UKF is pure Python (~0.1 ms a sample, 13 s for all 8 files): the larger files are
    # checked on their first 1000 rows here, in full by `exogen data check-processing
    # --method unscented`.
    recording = recording_of(relative)
    head = dataclasses.replace(recording, frame=recording.frame.iloc[:1000])
    linear = process_recording(head)
    unscented = process_recording(head, PipelineConfig(method="unscented"))
    assert np.nanmax(np.abs(unscented.to_numpy(float) - linear.to_numpy(float))) <= UKF_TOLERANCE


def test_two_recordings_join_in_time_stamp_order(recording_of, published_file) -> None:
    task = process_task([recording_of(RL_SECOND), recording_of(RL_FIRST)])  # given reversed
    assert [r.stamp for r in task.sources] == ["20231212-115301", "20231212-115853"]
    published = published_file("participant1/Processed_data_RL.csv").iloc[:13613]
    assert_reproduces(task.frame, published.reset_index(drop=True))
    assert task.frame.index.equals(pd.RangeIndex(13613))
    assert np.array_equal(task.recording, np.repeat([0, 1], [4176, 9437]))
    # the angle restarts at the join: the second recording's first angle is one filter step
    assert abs(task.frame["psi_gyro_E"].iloc[4176]) < abs(task.frame["psi_gyro_E"].iloc[4175])


def test_segments_agree_with_the_processed_loader(recording_of) -> None:
    task = process_task([recording_of(RL_FIRST), recording_of(RL_SECOND)])
    canonical = canonical_from_processed(task.frame, source="pipeline", participant=1, task="RL")
    assert np.array_equal(canonical["recording"].to_numpy(), task.recording)
    assert np.array_equal(canonical["block"].to_numpy(), task.block)
    thresholds = task.frame.loc[:, ["Bi_cl_E_T", "Tr_op_E_T"]].to_numpy()
    boundary = (thresholds[1:] != thresholds[:-1]).any(axis=1)
    boundary[4176 - 1] = True  # the join starts a block even if the thresholds carry on
    assert task.block.max() + 1 == boundary.sum() + 1


def test_written_file_is_a_drop_in_processed_file(
    tmp_path: Path, pearl_root: Path, recording_of, published_slice
) -> None:
    relative = "participant3/Model_data_20231212-132722_H.csv"
    path = write_processed_csv(process_task([recording_of(relative)]).frame, tmp_path / "p.csv")
    published = pearl_root / SLICES[relative][0]
    assert path.read_text().splitlines()[0] == published.read_text().splitlines()[0]
    ours = load_processed(path, participant=3, task="H")
    theirs = canonical_from_processed(
        published_slice(relative), source=published, participant=3, task="H"
    )
    exact = ["biceps_effort", "hand_open_threshold", "recording", "block", "row"]
    assert ours[exact].equals(theirs[exact])
    signals = ours.select_dtypes("float").columns
    diff = (ours[signals] - theirs[signals]).abs().to_numpy()
    assert np.nanmax(diff) <= TOLERANCE


def test_each_side_has_its_own_filter(recording_of) -> None:
    recording = recording_of("participant1/Model_data_20231212-114813_LeftFootRightEye.csv")
    default = process_recording(recording)
    changed = process_recording(recording, PipelineConfig(hand=KalmanParams(R=10.0)))
    elbow = [c for c in PROCESSED_COLUMNS if c.endswith("_E") or c.startswith(("Bi", "Tr"))]
    hand = [c for c in FILTERED if c not in elbow]
    assert changed[elbow].equals(default[elbow])
    assert (changed[hand] - default[hand]).abs().max().min() > 1e-3


def test_recordings_of_different_tasks_are_refused(recording_of) -> None:
    with pytest.raises(DataError, match="different tasks"):
        process_task(
            [
                recording_of(RL_FIRST),
                recording_of("participant1/Model_data_20231212-125253_Push.csv"),
            ]
        )


def test_the_same_recording_twice_is_refused(recording_of) -> None:
    with pytest.raises(DataError, match="more than once"):
        process_task([recording_of(RL_FIRST), recording_of(RL_FIRST)])


def test_no_recordings_is_refused() -> None:
    with pytest.raises(DataError, match="no recordings"):
        process_task([])


def test_unknown_filter_method_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="valid: \\['linear', 'unscented'\\]"):
        PipelineConfig(method="extended")
