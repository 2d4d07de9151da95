"""Which samples of a task a study trains and tests on.

- ``all``: every valid sample (about 15k per task on PeARL).
- ``subsample``: a seeded random subset of N samples, kept in time order.
- ``averaged_trials``: our interpretation of the paper's "four separate trials ...
  averaged ... one-dimensional linear interpolation to a similar interval length"
  (docs/protocol.md section 4.3): cut the samples in time order into K consecutive trials of equal
  count, interpolate every column of each trial over normalised time [0, 1] onto L
  points, and average the K trials point by point. Targets stay deltas per original step.
  The files show no visible structure of four trials, so this is labelled as ours.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from exogen.errors import ConfigError
from exogen.samples.build import Samples

#: the most points the resampled trials of one task may hold (``n_trials x length``):
#: 2e6 points of 16 signals take 256 MB; the paper's 4 trials of 250 points take 1000
MAX_TRIAL_POINTS = 2_000_000

SELECTIONS: tuple[str, ...] = ("averaged_trials", "all", "subsample")


def subsample(samples: Samples, n: int, seed: int) -> Samples:
    """A seeded random subset of ``n`` samples in time order (all of them if fewer)."""
    if n <= 0:
        raise ValueError(f"subsample size must be positive, got {n}")
    if n >= len(samples):
        return samples
    rng = np.random.default_rng(seed)
    index = np.sort(rng.choice(len(samples), size=n, replace=False))
    return samples.take(index, note=f"seeded subsample of {n} of {len(samples)} (seed {seed})")


def trial_curves(
    samples: Samples, n_trials: int = 4, length: int = 250
) -> tuple[np.ndarray, np.ndarray]:
    """The K trials of a task resampled onto ``length`` points: arrays (K, L, d) of inputs
    and (K, L, k) of targets. The samples are cut in time order into K consecutive trials of
    equal count (a remainder of fewer than K samples at the end is dropped)."""
    return resample_trials(samples.X, n_trials, length), resample_trials(
        samples.Y, n_trials, length
    )


def check_trial_size(n_trials: int, length: int) -> None:
    """Refuse (``ConfigError``), before anything is allocated, trials that would hold
    more than ``MAX_TRIAL_POINTS`` points (``length: 10000000`` grew to 10 GB)."""
    if n_trials * length > MAX_TRIAL_POINTS:
        raise ConfigError(
            f"field 'selection.length': {n_trials} trials of {length} points are "
            f"{n_trials * length} points per task, above the bound of {MAX_TRIAL_POINTS} "
            "(n_trials x length); choose fewer points"
        )


def resample_trials(values: np.ndarray, n_trials: int, length: int) -> np.ndarray:
    """``values`` (n, c) cut into ``n_trials`` consecutive trials, each interpolated over
    normalised time onto ``length`` points: (K, L, c)."""
    if n_trials < 1 or length < 2:
        raise ValueError(f"need n_trials >= 1 and length >= 2, got {n_trials}, {length}")
    check_trial_size(n_trials, length)
    per_trial = len(values) // n_trials
    if per_trial < 2:
        raise ValueError(f"{len(values)} samples are too few for {n_trials} trials")
    grid = np.linspace(0.0, 1.0, length)
    own_time = np.linspace(0.0, 1.0, per_trial)
    trials = values[: per_trial * n_trials].reshape(n_trials, per_trial, values.shape[1])
    return np.stack(
        [
            np.column_stack([np.interp(grid, own_time, trial[:, j]) for j in range(trial.shape[1])])
            for trial in trials
        ]
    )


def averaged_trials(samples: Samples, n_trials: int = 4, length: int = 250) -> Samples:
    """The point-by-point mean of the K resampled trials (see the module docstring)."""
    if len(samples) // n_trials < 2:
        raise ValueError(
            f"{len(samples)} samples of participant {samples.participant}, task "
            f"{samples.task} are too few for {n_trials} trials"
        )
    X, Y = trial_curves(samples, n_trials, length)
    last = samples.last_step
    return replace(
        samples,
        X=X.mean(axis=0),
        Y=Y.mean(axis=0),
        segment=np.zeros(length, dtype=np.int64),
        row=np.arange(length, dtype=np.int64),
        last_step=None if last is None else resample_trials(last, n_trials, length).mean(axis=0),
        notes=(
            *samples.notes,
            f"averaged trials (our interpretation of the paper): {n_trials} consecutive "
            f"trials of {len(samples) // n_trials} samples, each interpolated onto {length} "
            "points and averaged",
        ),
    )
