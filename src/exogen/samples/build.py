"""A loaded task frame -> model-ready samples (X, Y) with a segment id and time order.

A *segment* is one threshold block within one recording: the device pauses at every
threshold change and every recording restarts its filters, so a difference taken across a
segment boundary is not a step of the dynamics. Targets are therefore only built within
a segment, and a row whose target would cross a boundary is dropped.

Targets (``TARGETS``):

- ``forward_delta`` (default, the paper's equation): ``x[t+1] - x[t]`` of the 4 states;
- ``backward_delta``: the published ``del_*`` columns, ``x[t] - x[t-1]`` on row t, as the
  files carry them (for comparison with the paper; a segment's first row is dropped);
- ``next_state``: ``x[t+1]``;
- ``next_all`` / ``delta_all``: the next value / the forward delta of all 12 inputs (the
  paper's text says the model approximates "twelve different features").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from exogen.data.schema import (
    BACKWARD_DELTAS,
    BLOCK,
    INPUTS,
    PARTICIPANT,
    RECORDING,
    ROW,
    STATE,
    TASK,
    resolve_inputs,
)
from exogen.errors import UnknownNameError

TARGETS: tuple[str, ...] = (
    "forward_delta",
    "backward_delta",
    "next_state",
    "next_all",
    "delta_all",
)
DEFAULT_TARGET = "forward_delta"


@dataclass(frozen=True)
class Samples:
    """Model-ready samples of one participant and task, in time order.

    ``segment`` identifies the (recording, threshold block) of each row and ``row`` its
    row in the loaded frame, so that protocols can cut contiguous folds and trace a sample
    back to its file. After a selection that averages trials, ``segment`` is all zeros and
    ``row`` counts the averaged points.
    """

    X: np.ndarray
    Y: np.ndarray
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    segment: np.ndarray
    row: np.ndarray
    participant: int
    task: str
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        n = len(self.X)
        shapes_agree = len(self.Y) == n and len(self.segment) == n and len(self.row) == n
        if not shapes_agree or self.X.shape[1] != len(self.input_names):
            raise ValueError("Samples: X, Y, segment and row must agree in length and names")
        if self.Y.shape[1] != len(self.output_names):
            raise ValueError("Samples: Y must have one column per output name")

    def __len__(self) -> int:
        return len(self.X)

    def take(self, index: np.ndarray, note: str | None = None) -> Samples:
        """The samples at ``index`` (an integer or boolean array), in that order."""
        return Samples(
            X=self.X[index],
            Y=self.Y[index],
            input_names=self.input_names,
            output_names=self.output_names,
            segment=self.segment[index],
            row=self.row[index],
            participant=self.participant,
            task=self.task,
            notes=self.notes + ((note,) if note else ()),
        )

    def frame(self) -> pd.DataFrame:
        """Inputs and outputs side by side (outputs prefixed ``target:``), with bookkeeping."""
        data = {name: self.X[:, i] for i, name in enumerate(self.input_names)}
        data.update({f"target:{name}": self.Y[:, i] for i, name in enumerate(self.output_names)})
        data.update({"segment": self.segment, ROW: self.row})
        return pd.DataFrame(data)


def segment_ids(frame: pd.DataFrame) -> np.ndarray:
    """One id per (recording, block), 0, 1, ... in time order."""
    keys = frame[RECORDING].to_numpy() * (int(frame[BLOCK].max()) + 1) + frame[BLOCK].to_numpy()
    changed = np.ones(len(keys), dtype=bool)
    changed[1:] = keys[1:] != keys[:-1]
    return np.cumsum(changed) - 1


def build_samples(
    frame: pd.DataFrame,
    *,
    inputs: str | tuple[str, ...] = "paper",
    target: str = DEFAULT_TARGET,
) -> Samples:
    """Samples of one loaded task frame; see the module docstring for ``target``."""
    if target not in TARGETS:
        raise UnknownNameError("target", target, TARGETS)
    input_names = resolve_inputs(inputs)
    segment = segment_ids(frame)
    same_as_next = np.zeros(len(frame), dtype=bool)
    same_as_next[:-1] = segment[1:] == segment[:-1]

    X_all = frame.loc[:, list(input_names)].to_numpy(dtype=np.float64)
    if target == "backward_delta":
        same_as_previous = np.zeros(len(frame), dtype=bool)
        same_as_previous[1:] = segment[1:] == segment[:-1]
        keep = np.flatnonzero(same_as_previous)
        Y = frame.loc[:, list(BACKWARD_DELTAS)].to_numpy(dtype=np.float64)[keep]
        output_names = BACKWARD_DELTAS
    else:
        keep = np.flatnonzero(same_as_next)
        outputs = STATE if target in ("forward_delta", "next_state") else INPUTS
        values = frame.loc[:, list(outputs)].to_numpy(dtype=np.float64)
        following = values[keep + 1]
        is_delta = target in ("forward_delta", "delta_all")
        Y = following - values[keep] if is_delta else following
        suffix = "_delta" if is_delta else "_next"
        output_names = tuple(f"{name}{suffix}" for name in outputs)
    return Samples(
        X=X_all[keep],
        Y=Y,
        input_names=input_names,
        output_names=output_names,
        segment=segment[keep],
        row=frame[ROW].to_numpy()[keep],
        participant=int(frame[PARTICIPANT].iloc[0]),
        task=str(frame[TASK].iloc[0]),
    )
