"""The states a fitted model's predictions stand for, beside the recorded ones.

A model of the state changes predicts ``x[t+h] - x[t]``; what a user plots is the state
itself against what was recorded. ``state_columns`` adds, per output, the predicted
state (``predicted_<quantity>``), the recorded one (``recorded_<quantity>``) and their
difference (``residual_<quantity>``, recorded minus predicted) to a table of
``FittedModel.predict`` or ``predict_interval``, right after the output columns, so the
columns that were there keep their names and values.

The state a row's prediction is of is the one ``horizon`` rows later in the same
recording and threshold block (the row itself for ``backward_delta``, whose output is
the change into the row): NaN where that row is not in the frame (the last rows of a
block), as the study never pairs rows across a block either
(``exogen.samples.segment_ids``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from exogen.data.schema import STATE
from exogen.models.recipe import ModelRecipe
from exogen.samples import DELTA_TARGETS, output_quantities, segment_ids

#: the prefixes of the three columns each output adds
PREFIXES: tuple[str, ...] = ("predicted_", "recorded_", "residual_")


def state_names(recipe: ModelRecipe) -> tuple[str, ...]:
    """The quantity of each output, in the outputs' order (the 4 states, or all 12
    inputs for the ``_all`` targets)."""
    return STATE if recipe.target == "backward_delta" else output_quantities(recipe.target)


def state_column_names(recipe: ModelRecipe) -> list[str]:
    """The columns ``state_columns`` adds: per quantity, predicted, recorded, residual."""
    return [prefix + name for name in state_names(recipe) for prefix in PREFIXES]


def state_columns(table: pd.DataFrame, frame: pd.DataFrame, recipe: ModelRecipe) -> pd.DataFrame:
    """``table`` (one row per row of ``frame``, a column per output) with the predicted
    state, the recorded state and the residual of every output after the outputs."""
    names = state_names(recipe)
    values = frame.loc[:, list(names)].to_numpy(dtype=np.float64)
    segment = segment_ids(frame)
    ahead = 0 if recipe.target == "backward_delta" else recipe.horizon
    recorded = _shifted(values, segment, ahead)
    predicted = table.loc[:, list(recipe.outputs)].to_numpy(dtype=np.float64)
    if recipe.target in DELTA_TARGETS:
        predicted = values + predicted
    elif recipe.target == "backward_delta":
        predicted = _shifted(values, segment, -1) + predicted
    columns: dict[str, np.ndarray] = {}
    for j, name in enumerate(names):
        columns[f"predicted_{name}"] = predicted[:, j]
        columns[f"recorded_{name}"] = recorded[:, j]
        columns[f"residual_{name}"] = recorded[:, j] - predicted[:, j]
    at = list(table.columns).index(recipe.outputs[-1]) + 1
    added = pd.DataFrame(columns, index=table.index)
    return pd.concat([table.iloc[:, :at], added, table.iloc[:, at:]], axis=1)


def _shifted(values: np.ndarray, segment: np.ndarray, by: int) -> np.ndarray:
    """``values`` of the row ``by`` rows later (earlier, for ``by < 0``) in the frame,
    NaN where that row is outside the frame or in another segment."""
    shifted = np.full_like(values, np.nan)
    n = len(values)
    source = np.arange(n) + by
    inside = (source >= 0) & (source < n)
    inside[inside] = segment[source[inside]] == segment[inside]
    shifted[inside] = values[source[inside]]
    return shifted
