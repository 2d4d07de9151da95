"""The synthetic dataset: the simulation laid out as the PeARL recordings, and its truth.

``SyntheticDataset`` (registered as ``synthetic``) generates each task's recording with
``model.simulate`` on the motions and sweep of ``tasks`` and lays it out in the published
Processed columns; ``true_dynamics`` and ``delta_noise`` give the known forward delta and
its noise, from which a model's ceiling on a task is computed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict
from typing import Any

import numpy as np
import pandas as pd

from exogen.data.device import check_device_values
from exogen.data.processed import canonical_from_processed
from exogen.data.schema import (
    BACKWARD_DELTAS,
    CANONICAL_TO_PROCESSED,
    PROCESSED_COLUMNS,
    ROBOT_ACTION,
    SIGNALS,
    STATE,
    TASK_CODES,
    USER_ACTION,
)
from exogen.data.schema import task as task_by_code
from exogen.data.synthetic.model import (
    DT,
    Participant,
    delta_noise_std,
    expected_delta,
    participant_params,
    simulate,
)
from exogen.data.synthetic.tasks import SWEEP_BLOCKS, reference, threshold_sweep
from exogen.errors import ConfigError, UnknownNameError
from exogen.kalman_params import KalmanParams
from exogen.version import __version__

NAME = "synthetic"
#: bump whenever a change makes the same parameters and seed give different data
GENERATOR_VERSION = "1"
BLOCK_ROWS = 196
#: bounds of a dataset that fits in memory: 81 blocks of 10,000 rows are 810,000 rows a
#: task (100 MB); a billion rows a block asked for 1.2 TB at once
MAX_BLOCK_ROWS = 10_000
#: a study reads every participant of a dataset by default
MAX_PARTICIPANTS = 1000

Dynamics = Callable[[np.ndarray], np.ndarray]


class SyntheticDataset:
    """The synthetic MyoPro. Frames are generated on first use and kept per instance.

    ``participants``: how many (numbered 1..n; each one's limb and noise are fixed by its
    number, not by the seed); ``tasks``: task codes (default all six); ``blocks``: the first
    ``blocks`` settings of the 81-setting sweep; ``block_rows``: rows per setting; ``noise``:
    scale of every noise source (0: deterministic); ``seed``: the noise.
    """

    name = NAME

    def __init__(
        self,
        participants: int = 3,
        tasks: Sequence[str] | str = TASK_CODES,
        blocks: int = SWEEP_BLOCKS,
        block_rows: int = BLOCK_ROWS,
        noise: float = 1.0,
        seed: int = 0,
    ) -> None:
        self.n_participants = _checked_int("participants", participants, 1, MAX_PARTICIPANTS)
        self.blocks = _checked_int("blocks", blocks, 1, SWEEP_BLOCKS)
        self.block_rows = _checked_int("block_rows", block_rows, 2, MAX_BLOCK_ROWS)
        self.seed = _checked_int("seed", seed, 0)
        if isinstance(noise, bool) or not isinstance(noise, int | float) or not noise >= 0:
            raise ConfigError(f"synthetic dataset: noise must be a number >= 0, got {noise!r}")
        if not math.isfinite(noise):
            raise ConfigError(f"synthetic dataset: noise must be finite, got {noise!r}")
        self.noise = float(noise)
        codes = tasks.split(",") if isinstance(tasks, str) else list(tasks)
        self._tasks = tuple(task_by_code(code.strip()).code for code in codes)
        if not self._tasks:
            raise ConfigError(f"synthetic dataset: tasks must name at least one of {TASK_CODES}")
        self._frames: dict[tuple[int, str], pd.DataFrame] = {}

    def participants(self) -> tuple[int, ...]:
        return tuple(range(1, self.n_participants + 1))

    def tasks(self) -> tuple[str, ...]:
        return self._tasks

    def participant(self, participant: int) -> Participant:
        """The simulated wearer's parameters (limb, control, noise at this ``noise``)."""
        if participant not in self.participants():
            raise UnknownNameError(
                f"participant of {NAME}", str(participant), [str(p) for p in self.participants()]
            )
        return participant_params(participant, self.noise)

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        """The canonical frame of one participant and task (a copy of the cached one)."""
        key = (participant, self._checked_task(task))
        if key not in self._frames:
            source = f"{NAME} (seed {self.seed}, noise {self.noise:g})"
            frame = canonical_from_processed(
                self._generate(*key), source=source, participant=participant, task=key[1]
            )
            # the checks of every recording (a noise of 1e300 makes values no device has)
            check_device_values(frame, source)
            self._frames[key] = frame
        return self._frames[key].copy()

    def processed_frame(self, participant: int, task: str) -> pd.DataFrame:
        """The task in the published Processed columns, as a file of the real dataset has
        them (write it with ``to_csv`` and ``load_processed`` reads it back)."""
        frame = self.load_task(participant, task)
        counts = list(ROBOT_ACTION + USER_ACTION)
        frame[counts] = frame[counts].astype(np.int64)  # integers, as the device logs them
        return frame.loc[:, list(SIGNALS)].rename(columns=CANONICAL_TO_PROCESSED)[
            list(PROCESSED_COLUMNS)
        ]

    def provenance(self) -> dict[str, Any]:
        return {
            "dataset": NAME,
            "generator": "exogen.data.synthetic",
            "generator_version": GENERATOR_VERSION,
            "exogen_version": __version__,
            "seed": self.seed,
            "participants": list(self.participants()),
            "tasks": list(self._tasks),
            "blocks": self.blocks,
            "block_rows": self.block_rows,
            "noise": self.noise,
            "dt": DT,
            "kalman": asdict(KalmanParams()),
        }

    def _checked_task(self, code: str) -> str:
        if code not in self._tasks:
            raise UnknownNameError(f"task of this {NAME} dataset", code, self._tasks)
        return code

    def _generate(self, participant: int, task_code: str) -> pd.DataFrame:
        """Simulate one recording and lay it out in the published Processed columns."""
        wearer = self.participant(participant)
        thresholds = threshold_sweep(self.blocks, self.block_rows)
        ref = reference(task_code, len(thresholds), DT)
        rng = np.random.default_rng([self.seed, participant, TASK_CODES.index(task_code)])
        states, efforts = simulate(wearer, ref, thresholds, rng)
        backward = np.vstack([np.full((1, 4), np.nan), np.diff(states, axis=0)])
        columns = {
            **dict(zip(STATE, states.T, strict=True)),
            **dict(zip(ROBOT_ACTION, thresholds.T, strict=True)),
            **dict(zip(USER_ACTION, efforts.astype(np.int64).T, strict=True)),
            **dict(zip(BACKWARD_DELTAS, backward.T, strict=True)),
        }
        return pd.DataFrame({CANONICAL_TO_PROCESSED[name]: columns[name] for name in SIGNALS})[
            list(PROCESSED_COLUMNS)
        ]


def true_dynamics(source: SyntheticDataset, participant: int) -> Dynamics:
    """The ground truth of ``source`` for one participant: a function of ``X`` (n, 12), the
    canonical inputs in ``schema.INPUTS`` order (``build_samples(frame).X``), returning
    (n, 4): the expected forward delta ``x[t+1] - x[t]`` of the 4 logged states, in
    ``schema.STATE`` order and units (``build_samples(frame).Y`` with the default target).

    "Expected" is over the gyro noise of the next sample, the only randomness left once
    the inputs at t are known: the simulated deltas are this function plus independent
    noise of standard deviation ``delta_noise(source, participant)``. Its R^2 on a task
    is therefore the best that any model of the 12 inputs can reach there.
    """
    wearer = source.participant(participant)
    return lambda X: expected_delta(wearer, X)


def delta_noise(source: SyntheticDataset, participant: int) -> np.ndarray:
    """Standard deviation of the simulated forward deltas around ``true_dynamics``, (4,)
    in ``schema.STATE`` order."""
    return delta_noise_std(source.participant(participant))


def _checked_int(field: str, value: Any, low: int, high: int | None = None) -> int:
    valid = f">= {low}" if high is None else f"in {low}..{high}"
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ConfigError(f"synthetic dataset: {field} must be an integer {valid}, got {value!r}")
    if value < low or (high is not None and value > high):
        raise ConfigError(f"synthetic dataset: {field} must be {valid}, got {value}")
    return int(value)
