"""IMU-timing diagnostic: on series with a known answer, then the finding on the real files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exogen.data.model_files import NUMERIC_COLUMNS, ModelRecording
from exogen.data.streams import interpolated_rows
from exogen.preprocess.imu_timing import TimingParams, binned_correlation, imu_timing
from tests.preprocess.published_slices import MODEL_FILES


def test_interpolated_rows_are_exactly_the_midpoints() -> None:
    rng = np.random.default_rng(0)
    imu = rng.normal(0.0, 10.0, (40, 9))
    imu[5] = 0.5 * (imu[4] + imu[6])
    imu[20:24] = np.linspace(imu[19], imu[24], 6)[1:-1]  # a straight run of 4 lines
    expected = np.zeros(40, dtype=bool)
    expected[[5, 20, 21, 22, 23]] = True
    assert np.array_equal(interpolated_rows(imu), expected)


def test_one_channel_off_the_line_is_not_interpolated() -> None:
    imu = np.linspace(np.zeros(9), np.arange(9.0) + 1, 5)
    assert interpolated_rows(imu).tolist() == [False, True, True, True, False]
    imu[2, 7] += 1e-6  # breaks line 2, and the midpoints of its neighbours 1 and 3
    assert not interpolated_rows(imu).any()


def test_binned_correlation_of_related_series() -> None:
    t_a, t_b = np.arange(0.0, 60.0, 0.05), np.arange(0.013, 60.0, 0.008)
    wave = lambda t: np.sin(t) + 0.5 * np.sin(2.7 * t)  # noqa: E731
    assert binned_correlation(t_a, wave(t_a), t_b, wave(t_b), 0.25) > 0.99
    assert binned_correlation(t_a, wave(t_a), t_b, -wave(t_b), 0.25) < -0.99
    assert np.isnan(binned_correlation(t_a, wave(t_a), t_b, np.ones_like(t_b), 0.25))
    assert np.isnan(binned_correlation(t_a, wave(t_a), t_b + 100.0, wave(t_b), 0.25))


def synthetic_stream_recording(period: float, n: int = 3000) -> ModelRecording:
    """Lines every 50 ms whose pose follows a movement, and whose IMU is a stream sampled
    every ``period`` s (line k holds the sample of t0 + period * k)."""
    t = 10.0 + 0.05 * np.arange(n)
    speed = lambda s: 40 * np.sin(1.3 * s) + 25 * np.sin(0.41 * s + 1)  # noqa: E731
    frame = pd.DataFrame({name: np.zeros(n) for name in NUMERIC_COLUMNS})
    for side, time_name, pose_name in (("E", "time", "pose"), ("H", "time_H", "pose_H")):
        frame[time_name] = t
        # pose integrates the angular speed (deg) and is logged in whole degrees
        frame[pose_name] = np.round(np.cumsum(speed(t)) * 0.05)
        stream_time = t[0] + period * np.arange(n)
        frame[f"gyro_z_{side}"] = np.deg2rad(speed(stream_time))
        frame[f"accl_z_{side}"] = 9.81 + 0.01 * np.sin(t)
    return ModelRecording(Path("synthetic"), "20240101-000000", "V", None, frame)


def test_a_buffered_stream_correlates_only_when_placed_at_its_own_rate() -> None:
    frame = imu_timing([synthetic_stream_recording(period=0.008)])
    assert frame["side"].tolist() == ["E", "H"]
    elbow = frame.iloc[0]
    assert elbow["corr_stream"] > 0.95
    assert abs(elbow["corr_logged"]) < 0.3
    assert elbow["best_lag_stream_s"] == pytest.approx(0.0, abs=0.06)
    assert elbow["interpolated_fraction"] == 0.0
    assert elbow["stream_span_s"] == pytest.approx(0.008 * 2999)


def test_an_aligned_stream_correlates_as_logged() -> None:
    recording = synthetic_stream_recording(period=0.05)
    elbow = imu_timing([recording], TimingParams(imu_period_s=0.05)).iloc[0]
    assert elbow["corr_logged"] > 0.95
    assert elbow["corr_logged"] == pytest.approx(elbow["corr_stream"])  # the same times
    assert imu_timing([recording]).iloc[0]["corr_stream"] < 0.3


def test_stream_period_is_a_parameter() -> None:
    recording = synthetic_stream_recording(period=0.02)
    assert imu_timing([recording], TimingParams(imu_period_s=0.02)).iloc[0]["corr_stream"] > 0.95
    assert imu_timing([recording]).iloc[0]["corr_stream"] < 0.5


NO_INTERPOLATION = {"114813", "115301", "115853", "125253"}


def test_real_files_interpolated_lines_and_elbow_alignment(recording_of) -> None:
    frame = imu_timing([recording_of(relative) for relative in MODEL_FILES])
    assert len(frame) == 2 * len(MODEL_FILES)
    clean = frame["stamp"].str[-6:].isin(NO_INTERPOLATION)
    assert (frame.loc[clean, "interpolated_fraction"] == 0).all()
    assert frame.loc[~clean, "interpolated_fraction"].between(0.1, 0.6).all()
    elbow = frame[frame["side"] == "E"]
    # the elbow's gyro follows its pose only once the IMU is put on its own ~8 ms clock
    assert (elbow["corr_stream_best"] > elbow["corr_logged_best"] + 0.1).all()
    assert elbow["corr_logged_best"].max() < 0.2
