"""Multi-step prediction by rollout: a one-step model fed its own predicted states.

From each start ``t0`` of a task's ``Windows`` the horizon-1 model predicts the change
of the 4 states; the predicted state replaces the recorded one, while the thresholds and
efforts stay as recorded (they are the device's and the wearer's actions, known to a
controller or a simulator). The history features are rebuilt from the predicted states
with the very function that built them for training (``exogen.samples.model_inputs``),
so the model never sees a recorded state after ``t0``. All starts roll out together, one
batched prediction per step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from exogen.data.schema import INPUTS, STATE
from exogen.models.residual import stack_features
from exogen.samples import Windows, model_inputs

STATE_COLUMNS = np.array([INPUTS.index(name) for name in STATE])


def roll_out(
    model: Any,
    windows: Windows,
    *,
    input_columns: Sequence[str],
    history: int,
    history_form: str,
    features: str = "inputs",
) -> np.ndarray:
    """The trajectories of ``windows`` with every state after ``t0`` predicted:
    (starts, before + 1 + steps, len(INPUTS)).

    ``features`` is what the model reads: ``inputs`` (the study's input columns and their
    history), ``last_step`` (the last step of each state, constant-velocity
    extrapolation) or both (``exogen.models.residual.stack_features``), all rebuilt from
    the trajectory at every step."""
    trajectory = windows.values.copy()
    columns = [INPUTS.index(name) for name in input_columns]
    for step in range(windows.steps):
        now = windows.before + step
        last_step = None
        if features != "inputs":
            last_step = trajectory[:, now, STATE_COLUMNS] - trajectory[:, now - 1, STATE_COLUMNS]
        inputs = None
        if features != "last_step":
            inputs = model_inputs(trajectory[:, :, columns], now, history, history_form)
        X = stack_features(features, inputs, last_step)
        delta = np.asarray(model.predict(X), dtype=np.float64).reshape(len(X), len(STATE))
        trajectory[:, now + 1, STATE_COLUMNS] = trajectory[:, now, STATE_COLUMNS] + delta
    return trajectory


def rollout_targets(windows: Windows, trajectory: np.ndarray, horizon: int) -> tuple:
    """(recorded, predicted) ``x[t0+h] - x[t0]`` of the states, and the recorded last step
    ``x[t0] - x[t0-1]`` (None without a row of history)."""
    start = windows.before
    recorded = windows.values[:, :, STATE_COLUMNS]
    predicted = trajectory[:, :, STATE_COLUMNS]
    truth = recorded[:, start + horizon] - recorded[:, start]
    guess = predicted[:, start + horizon] - predicted[:, start]
    last = recorded[:, start] - recorded[:, start - 1] if start >= 1 else None
    return truth, guess, last
