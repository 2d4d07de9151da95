"""How a home task (or a training set of several tasks) is cut into cross-validation folds.

``contiguous`` (default) is scikit-learn's ``KFold(n, shuffle=False)``: blocks in time
order, so a held-out fold is not surrounded by its own 20 Hz neighbours in the training
set. ``shuffled`` is ``KFold(n, shuffle=True, random_state=seed)``, offered for
comparison: it leaks neighbouring samples into the test fold. ``whole`` is one "fold" that
trains on every sample and holds none out: a model of the whole training set, scored only
on tasks it never saw (a choice among models reads nothing else, at a fifth of the cost of
five folds). A training set of several tasks is cut per task (``pooled_fold_indices``):
fold k is the union of every task's fold k, so no fold spans two recordings.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.model_selection import KFold

from exogen.config.study import FOLD_MODES, WHOLE, fold_count
from exogen.errors import ConfigError


def fold_indices(
    n_samples: int, n_folds: int, mode: str = "contiguous", seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``(train, test)`` index arrays of each fold, in fold order (``whole``: one fold
    training on every sample, its test part empty)."""
    if mode not in FOLD_MODES:
        raise ConfigError(
            f"field 'folds': unknown fold mode {mode!r}; valid: {', '.join(FOLD_MODES)}"
        )
    if mode == WHOLE:
        return [(np.arange(n_samples), np.zeros(0, dtype=np.int64))]
    if n_samples < n_folds:
        raise ConfigError(
            f"field 'n_folds': {n_folds} folds need at least {n_folds} samples, got {n_samples}"
        )
    shuffled = mode == "shuffled"
    splitter = KFold(n_folds, shuffle=shuffled, random_state=seed if shuffled else None)
    return list(splitter.split(np.zeros((n_samples, 1))))


def pooled_fold_indices(
    lengths: Sequence[int], n_folds: int, mode: str = "contiguous", seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``(train, test)`` indices into tasks of ``lengths`` samples placed one after the
    other, each task cut into its own folds (``fold_indices``); for one task, its folds."""
    offsets = np.cumsum([0, *lengths[:-1]])
    per_task = [fold_indices(n, n_folds, mode, seed) for n in lengths]
    pooled = []
    for k in range(fold_count(mode, n_folds)):
        train = [folds[k][0] + offset for folds, offset in zip(per_task, offsets, strict=True)]
        test = [folds[k][1] + offset for folds, offset in zip(per_task, offsets, strict=True)]
        pooled.append((np.concatenate(train), np.concatenate(test)))
    return pooled
