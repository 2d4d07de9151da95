"""A tiny dataset with known dynamics and a small model registry, for the study tests.

``PairsSource``: every task holds pairs of rows (x, x + f(x)); each pair is its own
recording and threshold block, so ``build_samples`` yields exactly one sample per pair with target
f(x). All tasks share f, a linear map of the elbow angle and velocity; tasks differ in
the region those two inputs cover (``REGIONS``): A and B the same square, C a square far
away. A linear model therefore transfers everywhere, a nearest-neighbour model only
between A and B.

``FakeRegistry`` offers the registry interface the study codes against (``model_names``,
``get_spec``, ``build_model``) with scikit-learn models, one of them tuned by inner CV, so
the tests do not depend on the real regressors.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.linear_model import Ridge
from sklearn.neighbors import KNeighborsRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from exogen.data.schema import (
    BACKWARD_DELTAS,
    BLOCK,
    INPUTS,
    PARTICIPANT,
    RECORDING,
    ROW,
    STATE,
    TASK,
)
from exogen.errors import ExogenError, UnknownNameError

#: task -> (low, high) of the elbow angle and velocity
REGIONS: dict[str, tuple[float, float]] = {"A": (-1.0, 1.0), "B": (-1.0, 1.0), "C": (4.0, 6.0)}
#: f: state delta = W @ [elbow_angle, elbow_velocity]
W = np.array([[1.0, 2.0], [1.0, -1.0], [0.5, 0.0], [0.0, 1.5]])
NOISE = 0.01


def dynamics(angle_velocity: np.ndarray) -> np.ndarray:
    return angle_velocity @ W.T


class PairsSource:
    """A DatasetSource of (x, x + f(x)) row pairs; see the module docstring."""

    name = "pairs-test"

    def __init__(
        self,
        n_pairs: int = 300,
        participants: tuple[int, ...] = (1,),
        seed: int = 0,
        noise_slope: float = 0.0,
    ):
        self.n_pairs = n_pairs
        self._participants = participants
        self.seed = seed
        #: the noise's standard deviation grows by this much per unit of |elbow angle|
        self.noise_slope = noise_slope

    def noise_scale(self, elbow_angle: np.ndarray) -> np.ndarray:
        """The known standard deviation of every output's noise at ``elbow_angle``."""
        return NOISE + self.noise_slope * np.abs(elbow_angle)

    def participants(self) -> tuple[int, ...]:
        return self._participants

    def tasks(self) -> tuple[str, ...]:
        return tuple(REGIONS)

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        rng = np.random.default_rng([self.seed, participant, list(REGIONS).index(task)])
        low, high = REGIONS[task]
        n = self.n_pairs
        start = np.zeros((n, len(INPUTS)))
        start[:, :2] = rng.uniform(low, high, size=(n, 2))
        start[:, 4:8] = 30.0  # thresholds: constant
        start[:, 8:] = 20.0  # efforts: constant
        noise = self.noise_scale(start[:, 0])[:, None] * rng.standard_normal((n, 4))
        delta = dynamics(start[:, :2]) + noise
        following = start.copy()
        following[:, :4] += delta
        values = np.empty((2 * n, len(INPUTS)))
        values[0::2], values[1::2] = start, following
        frame = pd.DataFrame(values, columns=list(INPUTS))
        backward = np.zeros((2 * n, 4))
        backward[1::2] = delta
        for j, name in enumerate(BACKWARD_DELTAS):
            frame[name] = backward[:, j]
        frame[PARTICIPANT] = participant
        frame[TASK] = task
        # each pair its own recording: the pairs do not follow one another (the first
        # row of a pair is no change from the row before it)
        frame[RECORDING] = np.repeat(np.arange(n), 2)
        frame[BLOCK] = np.repeat(np.arange(n), 2)
        frame[ROW] = np.arange(2 * n)
        return frame

    def provenance(self) -> dict[str, Any]:
        slope = {"noise_slope": self.noise_slope} if self.noise_slope else {}
        return {"dataset": self.name, "n_pairs": self.n_pairs, "seed": self.seed, **slope}


def true_samples(source: PairsSource, participant: int, task: str) -> tuple[np.ndarray, ...]:
    """The X and Y a correct ``build_samples`` gives for a task (for hand checks)."""
    frame = source.load_task(participant, task)
    X = frame.loc[:, list(INPUTS)].to_numpy()
    Y = frame.loc[:, list(STATE)].to_numpy()
    return X[0::2], Y[1::2] - Y[0::2]


class SleepyRidge(RegressorMixin, BaseEstimator):
    """Ridge that waits ``delay`` seconds per fit, so a test can kill a study mid-way."""

    def __init__(self, delay: float = 0.05, alpha: float = 1e-3):
        self.delay = delay
        self.alpha = alpha

    def fit(self, X, y):
        time.sleep(self.delay)
        self.ridge_ = Ridge(alpha=self.alpha).fit(X, y)
        return self

    def predict(self, X):
        return self.ridge_.predict(X)


@dataclass(frozen=True)
class FakeSpec:
    name: str
    summary: str
    defaults: Mapping[str, Any]
    factory: Any
    tune_grid: Mapping[str, list[Any]] = field(default_factory=dict)
    thread_param: str | None = None
    seed_param: str | None = None


SPECS: dict[str, FakeSpec] = {
    spec.name: spec
    for spec in (
        FakeSpec("ridge", "ridge regression", {"alpha": 1e-3}, Ridge),
        FakeSpec("knn", "5 nearest neighbours", {"n_neighbors": 5}, KNeighborsRegressor),
        FakeSpec(
            "tuned_knn",
            "nearest neighbours, k by inner CV",
            {"n_neighbors": 5},
            KNeighborsRegressor,
            tune_grid={"n_neighbors": [1, 8, 40]},
        ),
        FakeSpec("sleepy", "ridge that sleeps in fit", {"delay": 0.05}, SleepyRidge),
    )
}


class FakeRegistry:
    """The registry interface over ``SPECS``."""

    def model_names(self) -> tuple[str, ...]:
        return tuple(SPECS)

    def get_spec(self, name: str) -> FakeSpec:
        try:
            return SPECS[name]
        except KeyError:
            raise UnknownNameError("algorithm", name, tuple(SPECS)) from None

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Pipeline:
        spec = self.get_spec(name)
        merged = {**spec.defaults, **(params or {})}
        try:
            model = spec.factory(**merged)
        except TypeError as exc:
            raise ExogenError(f"bad parameters for {name!r}: {exc}") from None
        return Pipeline([("scale", StandardScaler()), ("model", model)])
