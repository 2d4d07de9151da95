"""Datasets and models with a known forecasting answer, for the forecasting tests.

``canonical_frame`` lays out states and exogenous inputs (thresholds, efforts) the way a
loader does (``exogen.data.schema``), each row in the segment its ``block`` says;
``FrameSource`` serves such frames as a dataset. ``ForecastRegistry`` is the real model
registry (its references and regressors) plus test estimators such as ``Oracle``, which
are built without a scaler, so that they read the inputs as recorded.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.pipeline import Pipeline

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
from exogen.data.synthetic import SyntheticDataset, true_dynamics
from exogen.errors import UnknownNameError
from exogen.models import registry as real
from exogen.models.registry import ModelSpec


def canonical_frame(
    states: np.ndarray, exogenous: np.ndarray, block: np.ndarray, *, task: str = "A"
) -> pd.DataFrame:
    """A loaded task frame of participant 1: ``states`` (T, 4) in ``STATE`` order,
    ``exogenous`` (T, 8) the thresholds then the efforts, ``block`` (T,) the threshold
    block of each row (one recording)."""
    values = np.hstack([states, exogenous])
    frame = pd.DataFrame(values, columns=list(INPUTS))
    backward = np.vstack([np.full((1, len(STATE)), np.nan), np.diff(states, axis=0)])
    for j, name in enumerate(BACKWARD_DELTAS):
        frame[name] = backward[:, j]
    frame[PARTICIPANT] = 1
    frame[TASK] = task
    frame[RECORDING] = 0
    frame[BLOCK] = np.asarray(block)
    frame[ROW] = np.arange(len(frame))
    return frame


def blocks_of(lengths: list[int]) -> np.ndarray:
    """The block id of each row, for consecutive blocks of these lengths."""
    return np.repeat(np.arange(len(lengths)), lengths)


class FrameSource:
    """A DatasetSource of participant 1 with one given frame per task."""

    def __init__(self, name: str, frames: Mapping[str, pd.DataFrame]) -> None:
        self.name = name
        self.frames = dict(frames)

    def participants(self) -> tuple[int, ...]:
        return (1,)

    def tasks(self) -> tuple[str, ...]:
        return tuple(self.frames)

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        return self.frames[task].copy()

    def provenance(self) -> dict[str, Any]:
        return {"dataset": self.name, "rows": {t: len(f) for t, f in self.frames.items()}}


class Oracle(RegressorMixin, BaseEstimator):
    """The synthetic MyoPro's true one-step dynamics of ``participant``: learns nothing,
    predicts the expected forward delta of the states from the first 12 inputs (the
    ``paper`` inputs now; history columns after them are ignored)."""

    def __init__(self, participant: int = 1) -> None:
        self.participant = participant

    def fit(self, X: np.ndarray, y: np.ndarray) -> Oracle:
        source = SyntheticDataset(participants=self.participant)
        self.truth_ = true_dynamics(source, self.participant)
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        return self.truth_(np.asarray(X, dtype=np.float64)[:, : len(INPUTS)])


def oracle_spec(name: str, participant: int) -> ModelSpec:
    return ModelSpec(
        name=name,
        display_name=name,
        summary=f"the synthetic MyoPro's true dynamics of participant {participant}",
        defaults={"participant": participant},
        factory=Oracle,
    )


#: the truth of the data's participant 1, and of participant 2 (another limb and device)
TEST_MODELS: dict[str, ModelSpec] = {
    "oracle": oracle_spec("oracle", 1),
    "other_oracle": oracle_spec("other_oracle", 2),
}


class ForecastRegistry:
    """The real registry plus ``TEST_MODELS`` (the registry interface of the study)."""

    def model_names(self) -> tuple[str, ...]:
        return real.model_names() + tuple(TEST_MODELS)

    def get_spec(self, name: str) -> ModelSpec:
        if name in TEST_MODELS:
            return TEST_MODELS[name]
        try:
            return real.get_spec(name)
        except UnknownNameError:
            raise UnknownNameError("algorithm", name, self.model_names()) from None

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Pipeline:
        if name not in TEST_MODELS:
            return real.build_model(name, params, n_threads=n_threads, random_state=random_state)
        spec = TEST_MODELS[name]
        return Pipeline([("model", spec.factory(**{**spec.defaults, **(params or {})}))])
