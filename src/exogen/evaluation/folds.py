"""How a home task (or a training set of several tasks) is cut into cross-validation folds.

``contiguous`` (default) is scikit-learn's ``KFold(n, shuffle=False)``: blocks in time
order, so a held-out fold is not surrounded by its own 20 Hz neighbours in the training
set. ``shuffled`` is ``KFold(n, shuffle=True, random_state=seed)``, offered for
comparison: it leaks neighbouring samples into the test fold. ``whole`` is one "fold" that
trains on every sample and holds none out: a model of the whole training set, scored only
on tasks it never saw (a choice among models reads nothing else, at a fifth of the cost of
five folds). A training set of several tasks is cut per task (``pooled_fold_indices``):
fold k is the union of every task's fold k, so no fold spans two recordings.

A scikit-learn splitter (``exogen.config.folds.FoldSplitter``) cuts each task as it cuts
any data: ``split(X, groups=...)`` with the task's samples in time order and, for a
splitter that needs groups, each sample's segment (``FoldSplitter.groups``: its recording
and threshold block); ``y`` is not passed (a continuous target has no classes to
stratify). ``check_splits`` refuses, when
the study is resolved, a splitter that cannot cut a task or leaves a fold too small.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.model_selection import KFold

from exogen.config.folds import FOLD_MODES, WHOLE, FoldSplitter, fold_count
from exogen.config.parts import MIN_SCORED
from exogen.errors import ConfigError
from exogen.samples import Samples

Folds = list[tuple[np.ndarray, np.ndarray]]


def sample_folds(samples: Samples, n_folds: int, mode: str | FoldSplitter, seed: int) -> Folds:
    """``(train, test)`` index arrays into ``samples`` of each fold, in fold order: a fold
    mode's (``fold_indices``), or a splitter's, given the samples' grouping it names."""
    if isinstance(mode, FoldSplitter):
        groups = getattr(samples, mode.groups) if mode.needs_groups else None
        return list(mode.make().split(np.zeros((len(samples), 1)), groups=groups))
    return fold_indices(len(samples), n_folds, mode, seed)


def check_splits(samples: Samples, n_folds: int, splitter: FoldSplitter) -> None:
    """A ``ConfigError`` naming field ``folds`` unless the splitter cuts the task's
    samples into ``n_folds`` folds, each training on one sample or more and holding out
    at least ``MIN_SCORED`` (R^2 on fewer is no score)."""
    where = f"participant {samples.participant}, task {samples.task}"
    groups = len(np.unique(getattr(samples, splitter.groups)))
    counted = (
        f"{len(samples)} samples in {groups} {splitter.groups}(s) (recording, threshold block)"
    )
    try:
        folds = sample_folds(samples, n_folds, splitter, 0)
    except ValueError as exc:
        raise ConfigError(
            f"field 'folds': {splitter} cannot cut {where}, {counted}: "
            f"{' '.join(str(exc).split())}; valid: a "
            "splitter that fits them, or a selection that keeps the segments (kind 'all' "
            "or 'subsample'; 'averaged_trials' leaves one)"
        ) from None
    if len(folds) != n_folds:
        raise ConfigError(
            f"field 'folds': {splitter} cuts {where} into {len(folds)} folds, not the "
            f"{n_folds} its get_n_splits() announced"
        )
    for k, (train, test) in enumerate(folds):
        if len(train) == 0 or len(test) < MIN_SCORED:
            raise ConfigError(
                f"field 'folds': fold {k} of {splitter} on {where} ({counted}) trains on "
                f"{len(train)} and holds out {len(test)} sample(s); valid: a splitter whose "
                f"every fold trains on one sample or more and holds out at least {MIN_SCORED}"
            )


def fold_indices(n_samples: int, n_folds: int, mode: str = "contiguous", seed: int = 0) -> Folds:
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
