"""Checks on a raw device stream (a Model file's elbow rows): time gaps and interpolated
IMU samples, which the Processed files no longer show.

The input is a plain frame with a ``time`` column in seconds and the IMU fields of
docs/protocol.md 2.3 (``accl_x_E``, ..., ``mag_z_H``); threshold columns, under their published
(``Bi_cl_E_T``) or canonical (``biceps_threshold``) names, are optional and let a pause at
a threshold change be told apart from a real gap. A ``row`` column, if present, gives the
file row of each sample; otherwise the position is used.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from exogen.data.quality.findings import Finding, Where
from exogen.data.quality_limits import QualityLimits, Severity
from exogen.data.schema import PROCESSED_TO_CANONICAL, ROBOT_ACTION, ROW
from exogen.data.streams import interpolated_rows
from exogen.errors import DataError

TIME = "time"
IMU_SENSORS: tuple[str, ...] = ("accl", "gyro", "mag")
SIDES: tuple[str, ...] = ("E", "H")


def imu_fields(side: str) -> tuple[str, ...]:
    return tuple(f"{sensor}_{axis}_{side}" for sensor in IMU_SENSORS for axis in "xyz")


def _rows(frame: pd.DataFrame) -> np.ndarray:
    return frame[ROW].to_numpy() if ROW in frame else np.arange(len(frame))


def _threshold_changes(frame: pd.DataFrame) -> np.ndarray | None:
    """Per step i -> i+1: did any threshold change? None if the frame has no thresholds."""
    canonical = frame.rename(columns=PROCESSED_TO_CANONICAL)
    present = [c for c in ROBOT_ACTION if c in canonical]
    if not present:
        return None
    thresholds = canonical[present].to_numpy()
    return (thresholds[1:] != thresholds[:-1]).any(axis=1)


def time_gaps(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    """Steps longer than ``max_time_step`` or not increasing, apart from threshold pauses.

    The device pauses at every threshold change (docs/protocol.md 2.8), so a long step there is
    expected and reported once, as info; any other long or backward step is a warning.
    """
    if TIME not in frame:
        raise DataError(f"a device stream needs a {TIME!r} column", file=where.file, column=TIME)
    step = np.diff(frame[TIME].to_numpy(dtype=np.float64))
    rows = _rows(frame)[1:]
    bad = (step > limits.max_time_step) | (step <= 0)
    changes = _threshold_changes(frame)
    at_change = np.zeros_like(bad) if changes is None else changes
    findings = []
    unexplained = np.flatnonzero(bad & ~at_change)
    if len(unexplained):
        worst = unexplained[np.argmax(np.abs(step[unexplained]))]
        findings.append(
            where.finding(
                Severity.WARNING,
                "time_gap",
                f"{len(unexplained)} time step(s) over {limits.max_time_step:g} s or not "
                f"increasing away from a threshold change (largest {step[worst]:.3g} s at row "
                f"{rows[worst]}): a filter or a difference across it treats the gap as one "
                "sample step",
                column=TIME,
                row=int(rows[worst]),
                value=float(step[worst]),
            )
        )
    if changes is not None and changes.any():
        paused = changes & bad
        pauses = step[paused]
        span = f" of {pauses.min():.2g} to {pauses.max():.2g} s" if len(pauses) else ""
        findings.append(
            where.finding(
                Severity.INFO,
                "threshold_pause",
                f"{int(paused.sum())} of {int(changes.sum())} threshold changes carry a pause"
                f"{span}: a threshold block is a contiguous segment; no difference or window "
                "may cross its boundary",
                column=TIME,
                value=float(paused.sum() / changes.sum()),
            )
        )
    return findings


def interpolated_imu(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    """Per side, the fraction of interior IMU rows that are the midpoint of their two
    neighbours (``exogen.data.streams.interpolated_rows``, to rounding).

    Such rows are not measurements but a buffered, resampled stream (docs/protocol.md 2.8): the
    IMU-derived state may be shifted in time against the efforts and thresholds.
    """
    findings = []
    for side in SIDES:
        columns = [c for c in imu_fields(side) if c in frame]
        if not columns or len(frame) < 3:
            continue
        interpolated = interpolated_rows(frame[columns].to_numpy(dtype=np.float64))
        fraction = float(interpolated[1:-1].mean())
        if fraction >= limits.max_interpolated_fraction:
            findings.append(
                where.finding(
                    Severity.WARNING,
                    "interpolated_imu",
                    f"{fraction:.1%} of the {side}-side IMU rows are exact linear "
                    "interpolations of their neighbours: the IMU stream is buffered and "
                    "resampled, so the gyro-derived state may lag the efforts and thresholds",
                    column=f"IMU_{side}",
                    value=fraction,
                )
            )
    return findings
