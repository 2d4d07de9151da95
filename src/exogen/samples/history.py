"""The model inputs at a time step: the inputs now, and K steps of history.

One function builds them from a recorded frame (every sample at once) and from a rollout
trajectory (every start at one step), so that a model is fed in a rollout exactly what
it was trained on. History enters in one of two forms (``HISTORY_FORMS``):

- ``differences`` (default): ``c[t-j+1] - c[t-j]`` for j = 1..K, the steps that led to
  the current values. The first one of a state is the last step that constant-velocity
  extrapolation (``same_step``) repeats, so a learned model sees what the naive reference
  uses; differences are also centred near zero whatever the drift of an integrated angle.
- ``lagged``: the raw values ``c[t-j]``, as a NARX model would take them.

``docs/forecasting.md`` measures both on PeARL.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

HISTORY_FORMS: tuple[str, ...] = ("differences", "lagged")
#: rows per second of the recordings (PeARL and the synthetic MyoPro log at about 20 Hz)
STEPS_PER_SECOND = 20


def is_difference(name: str) -> bool:
    """Whether a feature is a history difference (``elbow_angle_diff1``): a change per
    step, in units 1/STEPS_PER_SECOND of the rate its column's units imply."""
    head, _, tail = name.rpartition("_diff")
    return bool(head) and tail.isdigit()


def history_names(columns: Sequence[str], history: int, form: str) -> tuple[str, ...]:
    """The names of the history features, step by step back (``elbow_angle_diff1``:
    ``x[t] - x[t-1]``; ``elbow_angle_lag1``: ``x[t-1]``)."""
    suffix = "diff" if form == "differences" else "lag"
    return tuple(f"{c}_{suffix}{j}" for j in range(1, history + 1) for c in columns)


def at_time(values: np.ndarray, index: np.ndarray | int) -> np.ndarray:
    """``values`` at time ``index``: the time axis is the first of a (T, c) frame and the
    second of an (S, T, c) stack of trajectories."""
    return values[index] if values.ndim == 2 else values[:, index]


def model_inputs(
    values: np.ndarray, index: np.ndarray | int, history: int, form: str
) -> np.ndarray:
    """The inputs at ``index`` followed by ``history`` steps of history.

    ``values`` holds the input columns over time ((T, c), or (S, T, c) for S
    trajectories); ``index`` must have ``history`` earlier rows in ``values``."""
    if form not in HISTORY_FORMS:
        raise ValueError(f"unknown history form {form!r}; valid: {', '.join(HISTORY_FORMS)}")
    blocks = [at_time(values, index)]
    for j in range(1, history + 1):
        earlier = at_time(values, index - j)
        if form == "lagged":
            blocks.append(earlier)
        else:
            blocks.append(at_time(values, index - j + 1) - earlier)
    return np.concatenate(blocks, axis=-1)
