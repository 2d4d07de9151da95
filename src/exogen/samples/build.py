"""A loaded task frame -> model-ready samples (X, Y) with a segment id and time order.

A *segment* is one threshold block within one recording: the device pauses at every
threshold change and every recording restarts its filters, so a difference taken across a
segment boundary is not a step of the dynamics. Targets and history are therefore only
built within a segment: a row is a sample only if the rows its history and its target
need (its ``RowMargin``) lie in its own segment.

Targets (``TARGETS``), at a horizon of ``h`` steps (default 1):

- ``forward_delta`` (default, the paper's equation): ``x[t+h] - x[t]`` of the 4 states;
- ``backward_delta``: the published ``del_*`` columns, ``x[t] - x[t-1]`` on row t, as the
  files carry them (for comparison with the paper; horizon 1 only);
- ``next_state``: ``x[t+h]``;
- ``next_all`` / ``delta_all``: the value / the forward delta of all 12 inputs at t+h
  (the paper's text says the model approximates "twelve different features").

With ``history`` K > 0 the inputs also hold K steps of history (``exogen.samples.history``).
For the forward-delta targets a sample with a predecessor also carries its ``last_step``,
``x[t] - x[t-1]`` of the outputs' quantities: what the naive reference ``same_step``
extrapolates, never read by a learned model unless it is among its inputs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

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
from exogen.samples.history import HISTORY_FORMS, history_names, model_inputs

TARGETS: tuple[str, ...] = (
    "forward_delta",
    "backward_delta",
    "next_state",
    "next_all",
    "delta_all",
)
DEFAULT_TARGET = "forward_delta"
#: the targets whose naive references (persistence, constant velocity) are defined
DELTA_TARGETS: tuple[str, ...] = ("forward_delta", "delta_all")


@dataclass(frozen=True)
class RowMargin:
    """How many rows a sample needs before and after it within its segment.

    A study gives every task one margin (its longest history and horizon), so that every
    horizon and every algorithm of it is scored on exactly the same samples."""

    before: int = 0
    after: int = 1


def default_margin(target: str, history: int = 0, horizon: int = 1) -> RowMargin:
    """The least margin of a target, history and horizon."""
    if target == "backward_delta":
        return RowMargin(before=max(history, 1), after=0)
    return RowMargin(before=history, after=horizon)


@dataclass(frozen=True)
class Samples:
    """Model-ready samples of one participant and task, in time order.

    ``segment`` identifies the (recording, threshold block) of each row and ``row`` its
    row in the loaded frame, so that protocols can cut contiguous folds and trace a sample
    back to its file. After a selection that averages trials, ``segment`` is all zeros and
    ``row`` counts the averaged points. ``last_step`` (or None) is ``x[t] - x[t-1]`` of the
    outputs' quantities, and ``horizon`` the steps ahead the targets look.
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
    last_step: np.ndarray | None = None
    horizon: int = 1

    def __post_init__(self) -> None:
        n = len(self.X)
        shapes_agree = len(self.Y) == n and len(self.segment) == n and len(self.row) == n
        if not shapes_agree or self.X.shape[1] != len(self.input_names):
            raise ValueError("Samples: X, Y, segment and row must agree in length and names")
        if self.Y.shape[1] != len(self.output_names):
            raise ValueError("Samples: Y must have one column per output name")
        if self.last_step is not None and self.last_step.shape != self.Y.shape:
            raise ValueError("Samples: last_step must have the shape of Y")

    def __len__(self) -> int:
        return len(self.X)

    def take(self, index: np.ndarray, note: str | None = None) -> Samples:
        """The samples at ``index`` (an integer or boolean array), in that order."""
        return replace(
            self,
            X=self.X[index],
            Y=self.Y[index],
            segment=self.segment[index],
            row=self.row[index],
            notes=self.notes + ((note,) if note else ()),
            last_step=None if self.last_step is None else self.last_step[index],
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


def rows_within_margin(segment: np.ndarray, margin: RowMargin) -> np.ndarray:
    """The rows with ``margin.before`` rows before and ``margin.after`` after them in their
    own segment (``segment`` ids in time order)."""
    if len(segment) == 0:
        return np.zeros(0, dtype=np.int64)
    first = np.r_[0, np.flatnonzero(segment[1:] != segment[:-1]) + 1]
    lengths = np.diff(np.r_[first, len(segment)])
    position = np.arange(len(segment)) - np.repeat(first, lengths)
    remaining = np.repeat(lengths, lengths) - 1 - position
    return np.flatnonzero((position >= margin.before) & (remaining >= margin.after))


def build_samples(
    frame: pd.DataFrame,
    *,
    inputs: str | tuple[str, ...] = "paper",
    target: str = DEFAULT_TARGET,
    history: int = 0,
    history_form: str = "differences",
    horizon: int = 1,
    margin: RowMargin | None = None,
    step_at_rest: bool = False,
) -> Samples:
    """Samples of one loaded task frame; see the module docstring for the arguments.

    ``margin`` (default: the least the target, history and horizon need) decides which
    rows are samples; a margin shorter than they need is a ``ValueError``. With
    ``step_at_rest`` and no row of margin before, a sample at a segment's first row still
    carries a ``last_step``: 0, the device at rest (``StudyConfig.reference_start``)."""
    if target not in TARGETS:
        raise UnknownNameError("target", target, TARGETS)
    if history_form not in HISTORY_FORMS:
        raise UnknownNameError("history form", history_form, HISTORY_FORMS)
    margin = margin if margin is not None else default_margin(target, history, horizon)
    _check_margin(target, history, horizon, margin)
    input_names = resolve_inputs(inputs)
    segment = segment_ids(frame)
    keep = rows_within_margin(segment, margin)
    values = frame.loc[:, list(input_names)].to_numpy(dtype=np.float64)
    X = model_inputs(values, keep, history, history_form)
    Y, output_names, last_step = _targets(frame, target, keep, horizon, margin)
    if step_at_rest and last_step is None and target in DELTA_TARGETS:
        last_step = _step_at_rest(frame, target, keep, segment)
    return Samples(
        X=X,
        Y=Y,
        input_names=input_names + history_names(input_names, history, history_form),
        output_names=output_names,
        segment=segment[keep],
        row=frame[ROW].to_numpy()[keep],
        participant=int(frame[PARTICIPANT].iloc[0]),
        task=str(frame[TASK].iloc[0]),
        last_step=last_step,
        horizon=horizon,
    )


def _check_margin(target: str, history: int, horizon: int, margin: RowMargin) -> None:
    if history < 0 or horizon < 1:
        raise ValueError(f"history must be >= 0 and horizon >= 1, got {history}, {horizon}")
    if target == "backward_delta" and horizon != 1:
        raise ValueError("target backward_delta looks one step back: horizon must be 1")
    least = default_margin(target, history, horizon)
    if margin.before < least.before or margin.after < least.after:
        raise ValueError(f"margin {margin} is shorter than the {least} these samples need")


def _targets(
    frame: pd.DataFrame, target: str, keep: np.ndarray, horizon: int, margin: RowMargin
) -> tuple[np.ndarray, tuple[str, ...], np.ndarray | None]:
    """The targets of the kept rows, their names, and their last step (or None)."""
    if target == "backward_delta":
        Y = frame.loc[:, list(BACKWARD_DELTAS)].to_numpy(dtype=np.float64)[keep]
        return Y, BACKWARD_DELTAS, None
    outputs = output_quantities(target)
    values = frame.loc[:, list(outputs)].to_numpy(dtype=np.float64)
    ahead = values[keep + horizon]
    is_delta = target in DELTA_TARGETS
    Y = ahead - values[keep] if is_delta else ahead
    last_step = values[keep] - values[keep - 1] if is_delta and margin.before >= 1 else None
    return Y, output_names(target), last_step


def _step_at_rest(
    frame: pd.DataFrame, target: str, keep: np.ndarray, segment: np.ndarray
) -> np.ndarray:
    """``x[t] - x[t-1]`` of the outputs' quantities at the kept rows, 0 at a row that
    starts its segment (no step of the dynamics leads to it)."""
    values = frame.loc[:, list(output_quantities(target))].to_numpy(dtype=np.float64)
    starts = np.r_[True, segment[1:] != segment[:-1]][keep]
    previous = np.where(starts, keep, keep - 1)
    return values[keep] - values[previous]


def output_quantities(target: str) -> tuple[str, ...]:
    """The columns whose future a (forward) target predicts: the 4 states or all 12 inputs."""
    return STATE if target in ("forward_delta", "next_state") else INPUTS


def output_names(target: str) -> tuple[str, ...]:
    """The names of a target's outputs: its quantities' ``_delta`` or ``_next``, or the
    published backward deltas."""
    if target == "backward_delta":
        return BACKWARD_DELTAS
    suffix = "_delta" if target in DELTA_TARGETS else "_next"
    return tuple(f"{name}{suffix}" for name in output_quantities(target))


@dataclass(frozen=True)
class Features:
    """What a model reads at every row of a frame that has the history it needs: the
    inputs (with their history), and the last step of the target's quantities (what
    constant-velocity extrapolation reads). ``row`` holds the frame rows they belong to."""

    row: np.ndarray
    X: np.ndarray
    last_step: np.ndarray
    input_names: tuple[str, ...]


def build_features(
    frame: pd.DataFrame,
    *,
    inputs: str | tuple[str, ...] = "paper",
    target: str = DEFAULT_TARGET,
    history: int = 0,
    history_form: str = "differences",
    before: int = 0,
) -> Features:
    """The features of the rows of ``frame`` with ``before`` (at least ``history``) rows
    before them in their segment, built as ``build_samples`` builds them but without
    targets: what a fitted model is fed to predict (no future row is needed)."""
    if target not in TARGETS:
        raise UnknownNameError("target", target, TARGETS)
    input_names = resolve_inputs(inputs)
    keep = rows_within_margin(segment_ids(frame), RowMargin(before=max(before, history), after=0))
    values = frame.loc[:, list(input_names)].to_numpy(dtype=np.float64)
    quantities = frame.loc[:, list(output_quantities(target))].to_numpy(dtype=np.float64)
    has_previous = keep >= 1
    last_step = np.full((len(keep), quantities.shape[1]), np.nan)
    last_step[has_previous] = quantities[keep[has_previous]] - quantities[keep[has_previous] - 1]
    return Features(
        row=frame[ROW].to_numpy()[keep],
        X=model_inputs(values, keep, history, history_form),
        last_step=last_step,
        input_names=input_names + history_names(input_names, history, history_form),
    )


def pool(parts: Sequence[Samples]) -> Samples:
    """Several tasks' samples as one training set, in the order given: each part keeps
    its own segments (renumbered so that no two parts share one) and rows."""
    if not parts:
        raise ValueError("pool: no samples to pool")
    first = parts[0]
    names = (first.input_names, first.output_names)
    if any((part.input_names, part.output_names) != names for part in parts):
        raise ValueError("pool: the samples must have the same inputs and outputs")
    offsets = np.cumsum([0] + [int(part.segment.max()) + 1 if len(part) else 0 for part in parts])
    steps = [part.last_step for part in parts if part.last_step is not None]
    return replace(
        first,
        X=np.concatenate([part.X for part in parts]),
        Y=np.concatenate([part.Y for part in parts]),
        segment=np.concatenate([part.segment + offsets[i] for i, part in enumerate(parts)]),
        row=np.concatenate([part.row for part in parts]),
        task="+".join(part.task for part in parts),
        notes=tuple(note for part in parts for note in part.notes),
        last_step=np.concatenate(steps) if len(steps) == len(parts) else None,
    )
