"""Are the IMU columns of a Model file aligned in time with the rest of its line?

docs/protocol.md section 2.8 suggests they are not: the IMU looks like a buffered stream
of about 125 Hz logged one sample per ~50 ms line, so IMU line ``k`` would belong near
``t0 + 8 ms * k`` rather than at the line's own time. Two measurements per recording and
device side (E elbow, H hand) test this:

- ``interpolated_fraction``: the share of interior lines whose 9 IMU values (accelerometer,
  gyroscope, magnetometer) are all, to rounding, the midpoint of the lines before and
  after; such lines come in runs of up to hundreds, i.e. stretches where the logger had
  no new IMU sample and filled in a straight line;
- the Pearson correlation of ``|d pose / dt|`` (the device's own position channel, on the
  logged times) with ``|gyro|`` (norm of the 3 gyro axes), both averaged over time bins
  of ``bin_s``, once with the IMU at the logged times (``corr_logged``) and once with IMU
  line ``k`` at ``t0 + imu_period_s * k`` (``corr_stream``). Angular speed and position
  change should go together when the clocks agree. The correlation is taken over the
  time span both series cover. Because a clock offset of a fraction of a movement cycle
  destroys it, the best correlation over lags within ``max_lag_s`` is also reported, for
  both placements alike (a maximum over lags is biased upwards by the same amount in
  both).

Pose is quantised to integer steps, so per-line derivatives are mostly noise: the bins
average it out. A correlation is NaN where either series is constant over the span.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from exogen.data.model_files import ModelRecording
from exogen.data.streams import interpolated_rows

SIDES: dict[str, tuple[str, str]] = {"E": ("time", "pose"), "H": ("time_H", "pose_H")}
IMU_CHANNELS: tuple[str, ...] = tuple(
    f"{sensor}_{axis}" for sensor in ("accl", "gyro", "mag") for axis in "xyz"
)


@dataclass(frozen=True)
class TimingParams:
    """Settings of the diagnostic (all in seconds)."""

    #: assumed IMU sample period of the buffered stream (about 8 ms, docs/protocol.md 2.8)
    imu_period_s: float = 0.008
    #: width of the time bins both series are averaged over
    bin_s: float = 0.25
    #: lags searched for the best correlation, +-max_lag_s in steps of lag_step_s
    max_lag_s: float = 2.0
    lag_step_s: float = 0.05


def binned_correlation(
    t_a: np.ndarray, a: np.ndarray, t_b: np.ndarray, b: np.ndarray, bin_s: float
) -> float:
    """Pearson correlation of two irregular series after averaging each over time bins.

    Only the span both series cover is used, and only bins holding samples of both.
    """
    lo, hi = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    if hi - lo < 2 * bin_s:
        return float("nan")
    edges = np.arange(lo, hi + bin_s, bin_s)
    means, counts = [], []
    for t, x in ((t_a, a), (t_b, b)):
        inside = (t >= lo) & (t <= hi)
        index = np.searchsorted(edges, t[inside], side="right") - 1
        count = np.bincount(index, minlength=len(edges))
        total = np.bincount(index, weights=x[inside], minlength=len(edges))
        counts.append(count)
        means.append(total / np.maximum(count, 1))
    both = (counts[0] > 0) & (counts[1] > 0)
    x, y = means[0][both], means[1][both]
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def _best_over_lags(
    t_pose: np.ndarray, speed: np.ndarray, t_imu: np.ndarray, gyro: np.ndarray, p: TimingParams
) -> tuple[float, float]:
    lags = np.arange(-p.max_lag_s, p.max_lag_s + p.lag_step_s / 2, p.lag_step_s)
    correlations = np.array(
        [binned_correlation(t_pose, speed, t_imu + lag, gyro, p.bin_s) for lag in lags]
    )
    if np.all(np.isnan(correlations)):
        return float("nan"), float("nan")
    best = int(np.nanargmax(correlations))
    return float(lags[best]), float(correlations[best])


def recording_timing(
    recording: ModelRecording, params: TimingParams = TimingParams()
) -> list[dict]:
    """The diagnostic's records (one per device side) for one recording."""
    records = []
    data = recording.frame
    for side, (time_column, pose_column) in SIDES.items():
        t = data[time_column].to_numpy()
        pose = data[pose_column].to_numpy(dtype=np.float64)
        imu = data.loc[:, [f"{c}_{side}" for c in IMU_CHANNELS]].to_numpy()
        gyro = np.linalg.norm(imu[:, 3:6], axis=1)
        t_speed = 0.5 * (t[1:] + t[:-1])
        speed = np.abs(np.diff(pose) / np.diff(t))
        t_stream = t[0] + params.imu_period_s * np.arange(len(t))
        lag_logged, best_logged = _best_over_lags(t_speed, speed, t, gyro, params)
        lag_stream, best_stream = _best_over_lags(t_speed, speed, t_stream, gyro, params)
        records.append(
            {
                "participant": recording.participant,
                "task": recording.task,
                "stamp": recording.stamp,
                "side": side,
                "rows": len(t),
                "interpolated_fraction": float(interpolated_rows(imu)[1:-1].mean()),
                "corr_logged": binned_correlation(t_speed, speed, t, gyro, params.bin_s),
                "corr_stream": binned_correlation(t_speed, speed, t_stream, gyro, params.bin_s),
                "best_lag_logged_s": lag_logged,
                "corr_logged_best": best_logged,
                "best_lag_stream_s": lag_stream,
                "corr_stream_best": best_stream,
                "recording_span_s": float(t[-1] - t[0]),
                "stream_span_s": float(t_stream[-1] - t_stream[0]),
            }
        )
    return records


def imu_timing(
    recordings: Sequence[ModelRecording], params: TimingParams = TimingParams()
) -> pd.DataFrame:
    """Tidy frame: one row per recording and device side (see the module docstring)."""
    return pd.DataFrame.from_records(
        [record for recording in recordings for record in recording_timing(recording, params)]
    )
