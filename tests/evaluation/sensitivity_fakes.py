"""A dataset with a known answer for the sensitivity tests: strongly autocorrelated series.

``DriftSource``: in every task the four state columns are random walks whose steps are
AR(1) processes with coefficient ``PHI`` (0.995: a step is almost the previous step), and
thresholds and efforts are constant. The forward-delta target is the next step: no
function of the current inputs gives it, but it is almost the target of the neighbouring
samples in time. A nearest-neighbour model therefore scores high when shuffled folds put
a held-out sample's neighbours in time into the training set, and near or below zero
when contiguous folds hold out whole blocks (a random walk in 4 dimensions seldom comes
back to where it was). Task ``B`` is task ``A``'s walk continued from where ``A`` ended,
so its inputs lie partly outside ``A``'s range.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from sklearn.pipeline import Pipeline

from exogen.config.sensitivity import SensitivityConfig, build_sensitivity_config
from exogen.data.schema import BACKWARD_DELTAS, BLOCK, INPUTS, PARTICIPANT, RECORDING, ROW, TASK
from exogen.models.scaling import GuardedStandardScaler
from tests.evaluation.study_fakes import FakeRegistry

PHI = 0.995
TASKS = ("A", "B")


class DriftSource:
    """A DatasetSource of autocorrelated random walks; see the module docstring."""

    name = "drift-test"

    def __init__(self, n_rows: int = 600, seed: int = 0) -> None:
        self.n_rows = n_rows
        self.seed = seed

    def participants(self) -> tuple[int, ...]:
        return (1,)

    def tasks(self) -> tuple[str, ...]:
        return TASKS

    def _walk(self) -> np.ndarray:
        rng = np.random.default_rng(self.seed)
        n = self.n_rows * len(TASKS)
        steps = np.zeros((n, 4))
        steps[0] = rng.standard_normal(4) * 10.0
        for t in range(1, n):
            steps[t] = PHI * steps[t - 1] + rng.standard_normal(4)
        return np.cumsum(steps, axis=0)

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        start = TASKS.index(task) * self.n_rows
        states = self._walk()[start : start + self.n_rows]
        values = np.empty((self.n_rows, len(INPUTS)))
        values[:, :4] = states
        values[:, 4:8] = 30.0
        values[:, 8:] = 20.0
        frame = pd.DataFrame(values, columns=list(INPUTS))
        backward = np.vstack([np.full((1, 4), np.nan), np.diff(states, axis=0)])
        for j, name in enumerate(BACKWARD_DELTAS):
            frame[name] = backward[:, j]
        frame[PARTICIPANT] = participant
        frame[TASK] = task
        frame[RECORDING] = 0
        frame[BLOCK] = 0
        frame[ROW] = np.arange(self.n_rows)
        return frame

    def provenance(self) -> dict[str, Any]:
        return {"dataset": self.name, "n_rows": self.n_rows, "seed": self.seed}


class GuardedRegistry(FakeRegistry):
    """``FakeRegistry`` with exogen's guarded scaler in front, as the real registry builds
    its models: a study with history differences sets that scaler's floor per column."""

    def build_model(
        self, name: str, params: Mapping[str, Any] | None = None, **options: Any
    ) -> Pipeline:
        model = super().build_model(name, params, **options)
        model.steps[0] = ("scale", GuardedStandardScaler())
        return model


#: a small grid: 8 variants, the all-samples ones restricted
GRID: list[dict[str, list[str]]] = [
    {
        "folds": ["contiguous", "shuffled"],
        "target": ["forward_delta", "next_state"],
        "selection": ["averaged_trials", "all"],
        "inputs": ["paper"],
    }
]
RESTRICTIONS = {"all": {"max_train_samples": {"ridge": 200}, "max_test_samples": 300}}


def small_config(
    out: Path, base_fields: Mapping[str, Any] | None = None, **fields: Any
) -> SensitivityConfig:
    """Base: ridge and knn (``study_fakes.FakeRegistry``), averaged trials of 60 points,
    updated by ``base_fields``; ``fields`` replace the grid and restrictions."""
    base = {
        "algorithms": ["ridge", "knn"],
        "selection": {"kind": "averaged_trials", "n_trials": 4, "length": 60},
        "n_jobs": 1,
        "out": str(out),
        **(base_fields or {}),
    }
    block = {"grid": GRID, "restrictions": RESTRICTIONS, **fields}
    return build_sensitivity_config({**base, "sensitivity": block})


#: the history and horizon axes on every sample: history [0, 1] x horizon [1, 3], the
#: first of them the base (4 variants)
STEPS_BLOCK: dict[str, list[Any]] = {
    "folds": ["contiguous"],
    "target": ["forward_delta"],
    "selection": ["all"],
    "inputs": ["paper"],
    "history": [0, 1],
    "horizon": [1, 3],
}


def steps_config(out: Path) -> SensitivityConfig:
    """Every sample of the drift walks, the grid ``STEPS_BLOCK``, nothing restricted."""
    return small_config(out, {"selection": {"kind": "all"}}, grid=[STEPS_BLOCK], restrictions={})
