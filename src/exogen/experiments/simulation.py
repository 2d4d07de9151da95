"""A rollout from any initial state: ``FittedModel.simulate(x0, actions)``.

What pysindy's ``simulate(x0, t, u)`` does for a discrete-time model: from the initial
state ``x0``, feed the one-step model its own predicted states, with the thresholds and
efforts given for every step (the device's and the wearer's actions). A model with
``history`` K reads K earlier rows, so ``x0`` may hold the first rows' states (at least
``recipe.rows_before + 1``; one row, a vector of the 4 states, when the model reads no
earlier row), each with its row of ``actions``.

It runs the study's rollout (``exogen.evaluation.rollout.roll_out``) on one trajectory
whose states after ``x0`` are unknown, so the features at each step are built by the
function that builds them for training and for ``step`` (``ModelRecipe.features_at``):
the result equals a loop of ``model.step`` calls, each fed the state the last returned
(tested). The given values meet the checks of every entry (numbers, finite, within the
device's ranges); the simulated states are what the model predicts, not held to them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from exogen.data.device import check_device_values
from exogen.data.schema import INPUTS, STATE
from exogen.errors import ConfigError, DataError
from exogen.evaluation.rollout import STATE_COLUMNS, roll_out
from exogen.experiments.entry_checks import ACTIONS
from exogen.models.recipe import ModelRecipe
from exogen.samples import Windows

#: the column that tells a simulated row from a given one
SIMULATED = "simulated"
ACTION_COLUMNS = np.array([INPUTS.index(name) for name in ACTIONS])


class Predicts:
    """The model as ``roll_out`` calls it (``predict`` of feature rows)."""

    def __init__(self, model: Any) -> None:
        self.predict = model.predict_features


def simulate_from(model: Any, x0: Any, actions: Any) -> pd.DataFrame:
    """The states from ``x0`` on, one row per step: ``step`` (0 the first row of
    ``x0``), ``simulated`` (False for the rows of ``x0``) and the 4 states
    (``exogen.data.schema.STATE``). ``x0``: the 4 states (``STATE`` order), or m rows of
    them; ``actions``: n >= m rows of the 8 thresholds and efforts
    (``exogen.experiments.streaming.ACTIONS`` order, or a frame with those columns), row
    i the actions of step i. Steps m to n are simulated: step i + 1 is step i plus the
    predicted change after step i."""
    recipe = model.recipe
    _check_one_step(recipe)
    states = _rows_of(x0, STATE, "x0")
    moves = _rows_of(actions, ACTIONS, "actions")
    given, n = len(states), len(moves)
    if given < recipe.rows_before + 1:
        raise ConfigError(
            f"argument 'x0': the model reads {recipe.rows_before} earlier row(s), so x0 "
            f"holds the states of the first {recipe.rows_before + 1} rows (shape "
            f"({recipe.rows_before + 1}, {len(STATE)})); got {given}"
        )
    if n < given:
        raise ConfigError(
            f"argument 'actions': a row of actions per row of x0 ({given}), then one per "
            f"step to simulate; got {n}"
        )
    path = np.full((n + 1, len(INPUTS)), np.nan)  # the states after x0 are unknown
    path[:given, STATE_COLUMNS] = states
    path[:n, ACTION_COLUMNS] = moves
    start = Windows(
        rows=np.zeros(1, dtype=np.int64), values=path[None], before=given - 1, steps=n - given + 1
    )
    rolled = roll_out(Predicts(model), start, recipe)[0][:, STATE_COLUMNS]
    table = pd.DataFrame(rolled, columns=list(STATE))
    table.insert(0, SIMULATED, np.arange(n + 1) >= given)
    table.insert(0, "step", np.arange(n + 1))
    return table


def _check_one_step(recipe: ModelRecipe) -> None:
    """A rollout feeds back predicted states: the model predicts their next change."""
    if recipe.horizon != 1 or recipe.target != "forward_delta":
        raise ConfigError(
            f"simulate(x0, actions) feeds the model its own next states, so it takes a "
            f"model of the one-step state changes (horizon 1, target forward_delta); "
            f"this one has horizon {recipe.horizon}, target {recipe.target!r}"
        )


def _rows_of(values: Any, names: tuple[str, ...], argument: str) -> np.ndarray:
    """``values`` as rows of the ``names`` columns (a vector is one row; a frame is read
    by column name), finite and within the device's ranges."""
    if isinstance(values, pd.DataFrame):
        missing = [name for name in names if name not in values.columns]
        if missing:
            raise ConfigError(
                f"argument {argument!r}: the frame lacks the column(s) {missing}; it holds "
                f"{', '.join(names)}"
            )
        values = values.loc[:, list(names)]
    try:
        rows = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        rows = np.empty((0, 0))
    rows = rows[None, :] if rows.ndim == 1 else rows
    if rows.ndim != 2 or rows.shape[1] != len(names) or len(rows) == 0:
        raise ConfigError(
            f"argument {argument!r}: rows of the {len(names)} values {', '.join(names)} "
            f"(one row: a vector of {len(names)}); got {type(values).__name__}"
            + (f" of shape {rows.shape}" if rows.size else "")
        )
    try:
        check_device_values(pd.DataFrame(rows, columns=list(names)), "simulate")
    except DataError as exc:  # the loaders' message, of the row given
        raise DataError(
            f"argument {argument!r} of simulate: {exc.reason}", column=exc.column, row=exc.row
        ) from None
    return rows
