"""Recorded stretches of a task around rollout starts: what a rollout is fed and scored on.

A rollout from row ``t0`` feeds a one-step model its own predicted states for ``steps``
steps, with the recorded thresholds and efforts as exogenous inputs, and compares the
predicted states with the recorded ones. It needs, for each start, the recorded inputs
from ``t0 - before`` (the history) to ``t0 + steps``, all inside one segment (a rollout
never crosses a threshold change or a recording join). Starts are every ``stride``-th
row that has that margin, in time order: rollouts from neighbouring rows would repeat
almost the same trajectory at ``stride`` times the cost.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from exogen.data.schema import INPUTS, ROW
from exogen.samples.build import RowMargin, rows_within_margin, segment_ids


@dataclass(frozen=True)
class Windows:
    """Recorded ``INPUTS`` around each rollout start: ``values[s, before + k]`` is row
    ``rows[s] + k`` of the task (k from ``-before`` to ``steps``)."""

    rows: np.ndarray
    values: np.ndarray
    before: int
    steps: int

    def __len__(self) -> int:
        return len(self.rows)

    def within(self, rows: np.ndarray) -> Windows:
        """The windows that start at one of ``rows`` and lie whole within their span (a
        held-out block of a contiguous fold: a rollout never reads a training row)."""
        if len(rows) == 0:
            return replace(self, rows=self.rows[:0], values=self.values[:0])
        keep = (
            np.isin(self.rows, rows)
            & (self.rows - self.before >= rows.min())
            & (self.rows + self.steps <= rows.max())
        )
        return replace(self, rows=self.rows[keep], values=self.values[keep])


def rollout_windows(frame: pd.DataFrame, *, before: int, steps: int, stride: int) -> Windows:
    """The windows of every ``stride``-th row with ``before`` rows of history and
    ``steps`` rows ahead in its own segment."""
    if stride < 1 or steps < 1 or before < 0:
        raise ValueError(f"need stride >= 1, steps >= 1, before >= 0; got {stride}, {steps}")
    starts = rows_within_margin(segment_ids(frame), RowMargin(before=before, after=steps))[::stride]
    values = frame.loc[:, list(INPUTS)].to_numpy(dtype=np.float64)
    if len(starts):
        windows = values[starts[:, None] + np.arange(-before, steps + 1)[None, :]]
    else:  # no start: no offsets either (steps=10**9 allocated 8 GB of them for nothing)
        windows = np.empty((0, before + steps + 1, len(INPUTS)))
    return Windows(
        rows=frame[ROW].to_numpy()[starts],
        values=windows,
        before=before,
        steps=steps,
    )
