"""A rollout from a recorded row beside what was recorded there (``exogen plot``'s
``rollout.png``).

From the row ``start`` of a recording, ``FittedModel.simulate(x0, actions)``: ``x0`` the
recorded states of ``start`` and of the rows before it that the model's history reads,
``actions`` the recorded thresholds and efforts of every step, so only the states are
the model's own. Beside each step is the state recorded at that row. Every row of the
rollout lies in one threshold block of one recording (``exogen.samples.segment_ids``),
as a study's rollouts do: across a block's end the thresholds jump and the recorded
states do not follow from the ones before.

The band around a simulated step is the model's one-step conformal interval (the
half-width of its output, a change of that state, around the state it predicts from the
simulated one before): it covers the recorded state when the step before was right, not
the error the steps before piled up, which is what the rollout shows beside it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from exogen.data.schema import ROW, STATE
from exogen.errors import ConfigError, DataError
from exogen.experiments.entry_checks import ACTIONS
from exogen.experiments.simulation import SIMULATED
from exogen.report.prediction_data import TIME, time_axis
from exogen.samples import RowMargin, rows_within_margin, segment_ids

#: the steps of a rollout when none is asked for: 2 s at 20 rows per second
DEFAULT_STEPS = 40


def is_one_step(recipe: Any) -> bool:
    """Whether a rollout can feed the model its own states: it predicts the next change."""
    return bool(recipe.horizon == 1 and recipe.target == "forward_delta")


def recorded_rollout(
    model: Any, frame: pd.DataFrame, start: int | None, steps: int
) -> pd.DataFrame:
    """The rollout of ``steps`` steps from the row ``start`` of ``frame`` (None: the
    first row with the history and the steps in its block). One row per row of the
    recording it spans: ``row``, ``time_s``, ``simulated`` (False for the rows of
    ``x0``), and per state ``recorded_<state>`` and ``simulated_<state>``."""
    if steps < 1:
        raise ConfigError(f"--steps: a rollout takes at least 1 step; got {steps}")
    before = model.recipe.rows_before
    first = _first_position(frame, before, steps, start)
    window = frame.iloc[first : first + before + steps + 1]
    states = window.iloc[: before + 1].loc[:, list(STATE)]
    simulated = model.simulate(states, window.iloc[:-1].loc[:, list(ACTIONS)])
    table = pd.DataFrame(
        {
            ROW: window[ROW].to_numpy(),
            TIME: time_axis(window[ROW]),
            SIMULATED: simulated[SIMULATED].to_numpy(dtype=bool),
        }
    )
    for state in STATE:
        table[f"recorded_{state}"] = window[state].to_numpy(dtype=np.float64)
        table[f"simulated_{state}"] = simulated[state].to_numpy(dtype=np.float64)
    return table


def _first_position(frame: pd.DataFrame, before: int, steps: int, start: int | None) -> int:
    """The frame position of the rollout's first row (``before`` rows ahead of its
    start); a start outside the recording, or too near a block's ends, is refused."""
    fits = rows_within_margin(segment_ids(frame), RowMargin(before=before, after=steps))
    rows = frame[ROW].to_numpy()
    if start is None:
        if not len(fits):
            raise DataError(
                f"no threshold block holds the {before + steps + 1} rows a rollout of "
                f"{steps} steps needs ({before} row(s) of history before its start); "
                "ask for fewer with --steps"
            )
        return int(fits[0]) - before
    found = np.flatnonzero(rows == start)
    if not len(found):
        raise ConfigError(
            f"--start: row {start} is not in the recording; its rows run from {rows[0]} "
            f"to {rows[-1]}"
        )
    if not np.isin(found[0], fits):
        example = f"; e.g. row {rows[fits[0]]}" if len(fits) else ""
        raise ConfigError(
            f"--start: row {start} lacks the {before} row(s) before it or the {steps} "
            f"after it in its threshold block that a rollout of --steps {steps} needs{example}"
        )
    return int(found[0]) - before
