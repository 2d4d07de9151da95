"""Model recordings -> the published Processed columns (docs/protocol.md section 2.7).

Per recording (a ``ModelRecording``: its elbow-device lines, malformed trailing lines
already dropped by the loader) and per side (E elbow, H hand):

1. rate in deg/s: ``numpy.rad2deg(gyro_z)`` (the gyro is logged in rad/s);
2. the two-state Kalman filter (``exogen.kalman``), started afresh: angle
   ``psi_gyro`` and filtered rate ``filtered_gyro_z``;
3. backward differences ``del_* = x[t] - x[t-1]`` of those two, NaN on the recording's
   first row (which is how a Processed file marks where a recording starts).

Efforts and thresholds are copied verbatim. A task is its recordings in time-stamp order,
joined with the index reset, as the published files are.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.atomic import replace_atomically
from exogen.data.model_files import ModelRecording
from exogen.data.outputs import PROCESSED, check_output_file, mark_output
from exogen.data.schema import PROCESSED_COLUMNS
from exogen.errors import ConfigError, DataError
from exogen.kalman import linear_kalman, unscented_kalman
from exogen.kalman_params import FilterName, KalmanParams

#: a filter of ``exogen.kalman``: rate (deg/s) -> angle (deg) and filtered rate (deg/s)
KalmanFilter = Callable[[np.ndarray, KalmanParams], tuple[np.ndarray, np.ndarray]]
FILTERS: dict[FilterName, KalmanFilter] = {
    "linear": linear_kalman,
    "unscented": unscented_kalman,
}


def filter_name(text: str) -> FilterName:
    """The filter a text (a command-line option) names, checked and typed, or a
    ``ConfigError`` listing the valid names."""
    for name in FILTERS:
        if name == text:
            return name
    raise ConfigError(f"unknown filter method {text!r}; valid: {list(FILTERS)}")


@dataclass(frozen=True)
class Side:
    """Where one device's inputs are in a Model file and its outputs in a Processed file."""

    gyro: str
    angle: str
    rate: str
    angle_delta: str
    rate_delta: str
    copied: tuple[str, ...]  # efforts and thresholds, verbatim


ELBOW = Side(
    gyro="gyro_z_E",
    angle="psi_gyro_E",
    rate="filtered_gyro_z_E",
    angle_delta="del_psi_gyro_E",
    rate_delta="del_gyro_z_deg_E",
    copied=("Bi_cl_effort", "Tr_op_effort", "Bi_cl_E_T", "Tr_op_E_T"),
)
HAND = Side(
    gyro="gyro_z_H",
    angle="psi_gyro_H",
    rate="filtered_gyro_z_H",
    angle_delta="del_psi_gyro_H",
    rate_delta="del_gyro_z_deg_H",
    copied=("Cl_cl_effort", "Op_op_effort", "Cl_cl_E_T", "Op_op_E_T"),
)
#: the Processed threshold columns, whose changes delimit threshold blocks
THRESHOLDS: tuple[str, ...] = ELBOW.copied[2:] + HAND.copied[2:]


@dataclass(frozen=True)
class PipelineConfig:
    """The filter per side; the defaults reproduce the published files."""

    elbow: KalmanParams = field(default_factory=KalmanParams)
    hand: KalmanParams = field(default_factory=KalmanParams)
    #: ``linear`` (fast) or ``unscented`` (filterpy UKF, the paper's name; same numbers)
    method: FilterName = "linear"

    def __post_init__(self) -> None:
        filter_name(self.method)  # the annotation is not enforced at run time


@dataclass(frozen=True)
class ProcessedTask:
    """A task's recordings as one Processed frame, with the segment bookkeeping.

    ``frame`` has exactly the published columns ``schema.PROCESSED_COLUMNS`` and a
    RangeIndex; ``recording[i]`` (0, 1, ... in time-stamp order) and ``block[i]`` (threshold
    block, counted over the task) say which segment row ``i`` belongs to.
    """

    frame: pd.DataFrame
    recording: np.ndarray
    block: np.ndarray
    sources: tuple[ModelRecording, ...]

    @property
    def task(self) -> str:
        return self.sources[0].task

    @property
    def participant(self) -> int | None:
        return self.sources[0].participant


def process_recording(
    recording: ModelRecording, config: PipelineConfig = PipelineConfig()
) -> pd.DataFrame:
    """One recording as a frame with the published Processed columns, in their order."""
    run = FILTERS[config.method]
    data = recording.frame
    columns: dict[str, np.ndarray] = {}
    for side, params in ((ELBOW, config.elbow), (HAND, config.hand)):
        angle, rate = run(np.rad2deg(data[side.gyro].to_numpy(dtype=np.float64)), params)
        columns[side.angle] = angle
        columns[side.rate] = rate
        columns[side.angle_delta] = _backward_difference(angle)
        columns[side.rate_delta] = _backward_difference(rate)
        for name in side.copied:
            columns[name] = data[name].to_numpy()
    return pd.DataFrame({name: columns[name] for name in PROCESSED_COLUMNS})


def process_task(
    recordings: Sequence[ModelRecording], config: PipelineConfig = PipelineConfig()
) -> ProcessedTask:
    """A task's recordings (any order) joined in time-stamp order, each filtered afresh."""
    if not recordings:
        raise DataError("no recordings to process")
    ordered = tuple(sorted(recordings, key=lambda r: r.stamp))
    _check_one_task(ordered)
    frames = [process_recording(r, config) for r in ordered]
    frame = pd.concat(frames, ignore_index=True)
    recording = np.repeat(np.arange(len(frames)), [len(f) for f in frames])
    return ProcessedTask(
        frame=frame,
        recording=recording,
        block=_block_index(frame, recording),
        sources=ordered,
    )


def write_processed_csv(
    frame: pd.DataFrame, path: str | Path, *, inputs: Sequence[str | Path] = ()
) -> Path:
    """Write a drop-in Processed file: unnamed row-index column, then the published ones.

    Never over a raw recording: ``path`` may not be (or be a hard link of) any of
    ``inputs``, nor any existing file but a Processed file exogen wrote
    (``exogen.data.outputs``). A frame with a non-finite value (other than the backward
    differences a recording starts with) is refused naming its first bad row and column,
    and nothing is written; the file appears whole or not at all."""
    for source in inputs:
        if _same_file(Path(path), Path(source)):
            raise ConfigError(
                f"output {path} is the input recording {source}: a raw recording is never "
                "overwritten; choose another --out"
            )
    path = check_output_file(path, PROCESSED, new_in_dataset=True)
    missing = [c for c in PROCESSED_COLUMNS if c not in frame.columns]
    if missing:
        raise DataError(f"cannot write a Processed file without column(s) {missing}", file=path)
    table = frame.loc[:, list(PROCESSED_COLUMNS)].reset_index(drop=True)
    _check_finite(table, path)
    replace_atomically(path, lambda target: table.to_csv(target))
    mark_output(path, PROCESSED)
    return path


def _same_file(path: Path, source: Path) -> bool:
    if path.resolve() == source.resolve():
        return True
    return path.exists() and source.exists() and os.path.samefile(path, source)


def _check_finite(table: pd.DataFrame, path: Path) -> None:
    """Every value finite, but the backward differences of a recording's first row."""
    values = table.to_numpy(dtype=np.float64)
    deltas = [table.columns.get_loc(c) for c in table.columns if c.startswith("del_")]
    bad = ~np.isfinite(values)
    starts = np.isnan(values[:, deltas]).all(axis=1)
    bad[np.ix_(starts, deltas)] = False
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise DataError(
            f"non-finite value {values[row, column]} in the processed output; nothing was written",
            file=path,
            row=int(row),
            column=str(table.columns[column]),
        )


def _backward_difference(values: np.ndarray) -> np.ndarray:
    out = np.empty_like(values)
    out[0] = np.nan
    np.subtract(values[1:], values[:-1], out=out[1:])
    return out


def _check_one_task(ordered: tuple[ModelRecording, ...]) -> None:
    first = ordered[0]
    for other in ordered[1:]:
        if (other.task, other.participant) != (first.task, first.participant):
            raise DataError(
                f"recordings of different tasks or participants cannot form one task: "
                f"{first.name} (participant {first.participant}, task {first.task}) and "
                f"{other.name} (participant {other.participant}, task {other.task})",
                file=other.path,
            )
    stamps = [r.stamp for r in ordered]
    duplicated = sorted({s for s in stamps if stamps.count(s) > 1})
    if duplicated:
        raise DataError(f"the same recording stamp {duplicated[0]} given more than once")


def _block_index(frame: pd.DataFrame, recording: np.ndarray) -> np.ndarray:
    thresholds = frame.loc[:, list(THRESHOLDS)].to_numpy()
    boundary = np.ones(len(frame), dtype=bool)
    boundary[1:] = (thresholds[1:] != thresholds[:-1]).any(axis=1) | (
        recording[1:] != recording[:-1]
    )
    return np.cumsum(boundary) - 1
