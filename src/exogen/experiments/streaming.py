"""Streaming prediction for a control loop: one row in, one prediction out.

A model with history reads the last K rows of its inputs, and a controller at 20 Hz has
one new row per tick, not a frame. ``Stream`` keeps those rows itself (a fixed buffer of
``rows_before + 1`` rows, shifted in place) and builds the features with the function
that built them for training (``exogen.samples.model_inputs``), so a streamed prediction
equals ``FittedModel.predict`` on the same rows (tested). It holds mutable state: one
stream per loop and thread. Predictions run in the calling thread; limit BLAS and OpenMP
threads (``threadpoolctl.threadpool_limits(1)``, or ``OMP_NUM_THREADS=1``) for steady
latency (``docs/performance.md``, "Streaming").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from exogen.data.schema import INPUTS, STATE
from exogen.errors import DataError
from exogen.models.residual import stack_features
from exogen.samples import model_inputs, output_quantities

#: what ``step`` takes as its second argument, in this order
ACTIONS: tuple[str, ...] = INPUTS[len(STATE) :]


class Stream:
    """The rows a model has been given since its last ``reset``, and its predictions.

    ``predict`` is the model's prediction of feature rows (``FittedModel.predict_features``)
    and ``metadata`` its metadata (inputs, target, history, what it reads)."""

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], metadata: dict[str, Any]):
        self._predict = predict
        self._meta = metadata
        self._columns = np.array([INPUTS.index(name) for name in metadata["inputs"]])
        self._quantities = np.array(
            [INPUTS.index(name) for name in output_quantities(metadata["target"])]
        )
        self._rows = np.full((int(metadata["rows_before"]) + 1, len(INPUTS)), np.nan)
        self._seen = 0
        self._missing = np.full(len(metadata["outputs"]), np.nan)

    def reset(self) -> None:
        """Forget the rows given so far (a new recording, or a threshold change: a
        history never spans one, as the study's never crosses a segment)."""
        self._rows[:] = np.nan
        self._seen = 0

    def step(self, state: Any, actions: Any) -> np.ndarray:
        """The prediction after this row: ``state`` holds the 4 states (``STATE``
        order), ``actions`` the 8 thresholds and efforts (``ACTIONS`` order). NaN for
        every output until the model's history is full."""
        row = np.concatenate([np.asarray(state, float).ravel(), np.asarray(actions, float).ravel()])
        if row.shape != (len(INPUTS),) or not np.all(np.isfinite(row)):
            raise DataError(
                f"step takes {len(STATE)} finite states ({', '.join(STATE)}) and "
                f"{len(ACTIONS)} finite actions ({', '.join(ACTIONS)}); got {row.size} values"
            )
        rows = self._rows
        rows[:-1] = rows[1:]
        rows[-1] = row
        self._seen += 1
        if self._seen < len(rows):
            return self._missing.copy()
        now = len(rows) - 1
        meta = self._meta
        inputs = model_inputs(rows[:, self._columns], now, meta["history"], meta["history_form"])
        last_step = rows[now, self._quantities] - rows[now - 1, self._quantities] if now else None
        values = stack_features(meta["reads"], inputs[None, :], _row(last_step))
        return np.asarray(self._predict(values), dtype=np.float64).reshape(-1)


def _row(values: np.ndarray | None) -> np.ndarray | None:
    """``values`` as one row of a 2-D array (None stays None)."""
    return None if values is None else values[None, :]
