"""Multi-step prediction by rollout: a one-step model fed its own predicted states.

From each start ``t0`` of a task's ``Windows`` the horizon-1 model predicts the change
of the 4 states; the predicted state replaces the recorded one, while the thresholds and
efforts stay as recorded (they are the device's and the wearer's actions, known to a
controller or a simulator). The history features are rebuilt from the predicted states
with the very function that built them for training (``ModelRecipe.features_at``),
so the model never sees a recorded state after ``t0``. All starts roll out together, one
batched prediction per step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exogen.data.schema import INPUTS, STATE
from exogen.models.recipe import ModelRecipe
from exogen.samples import Windows

STATE_COLUMNS = np.array([INPUTS.index(name) for name in STATE])


def roll_out(model: Any, windows: Windows, recipe: ModelRecipe) -> np.ndarray:
    """The trajectories of ``windows`` with every state after ``t0`` predicted:
    (starts, before + 1 + steps, len(INPUTS)).

    The model is fed what its ``recipe`` says it reads (the inputs and their history, the
    last step of each state, or both), rebuilt from the trajectory at every step
    (``ModelRecipe.features_at``)."""
    trajectory = windows.values.copy()
    for step in range(windows.steps):
        now = windows.before + step
        X = recipe.features_at(trajectory, now)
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
