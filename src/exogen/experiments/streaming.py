"""Streaming prediction for a control loop: one row in, one prediction out.

A model with history reads the last K rows of its inputs, and a controller at 20 Hz has
one new row per tick, not a frame. ``Stream`` keeps those rows itself (a fixed buffer of
``rows_before + 1`` rows, shifted in place) and builds the features with the function
that built them for training (``ModelRecipe.features_at``), so a streamed prediction
equals ``FittedModel.predict`` on the same rows (tested). Every row meets the checks of
``predict`` (``exogen.experiments.entry_checks.checked_row``: numbers, finite, within the
device's ranges). It holds mutable state: one stream per loop and thread. Predictions
run in the calling thread; limit BLAS and OpenMP threads
(``threadpoolctl.threadpool_limits(1)``, or ``OMP_NUM_THREADS=1``) for steady latency
(``docs/performance.md``, "Streaming").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from exogen.data.schema import INPUTS
from exogen.experiments.entry_checks import ACTIONS, checked_row
from exogen.models.recipe import ModelRecipe

__all__ = ["ACTIONS", "Stream"]


class Stream:
    """The rows a model has been given since its last ``reset``, and its predictions.

    ``predict`` is the model's prediction of feature rows (``FittedModel.predict_features``)
    and ``recipe`` how it is fed."""

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], recipe: ModelRecipe):
        self._predict = predict
        self._recipe = recipe
        self._rows = np.full((1, recipe.rows_before + 1, len(INPUTS)), np.nan)
        self._seen = 0
        self._missing = np.full(len(recipe.outputs), np.nan)

    def reset(self) -> None:
        """Forget the rows given so far (a new recording, or a threshold change: a
        history never spans one, as the study's never crosses a segment)."""
        self._rows[:] = np.nan
        self._seen = 0

    def step(self, state: Any, actions: Any) -> np.ndarray:
        """The prediction after this row: ``state`` holds the 4 states (``STATE``
        order), ``actions`` the 8 thresholds and efforts (``ACTIONS`` order). NaN for
        every output until the model's history is full."""
        values = self.push(state, actions)
        if values is None:
            return self._missing.copy()
        return np.asarray(self._predict(values), dtype=np.float64).reshape(-1)

    def push(self, state: Any, actions: Any) -> np.ndarray | None:
        """Take this row (checked as ``step`` says) into the history; the model's feature
        row of it (1 x features), or None until the history is full."""
        row = checked_row(state, actions)
        rows = self._rows[0]
        rows[:-1] = rows[1:]
        rows[-1] = row
        self._seen += 1
        if self._seen < len(rows):
            return None
        return self._recipe.features_at(self._rows, len(rows) - 1)
