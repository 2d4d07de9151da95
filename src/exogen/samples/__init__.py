"""Recordings -> model-ready arrays: segments, targets and sample selections."""

from exogen.samples.build import DEFAULT_TARGET, TARGETS, Samples, build_samples, segment_ids
from exogen.samples.selection import SELECTIONS, averaged_trials, subsample, trial_curves

__all__ = [
    "DEFAULT_TARGET",
    "SELECTIONS",
    "TARGETS",
    "Samples",
    "averaged_trials",
    "build_samples",
    "segment_ids",
    "subsample",
    "trial_curves",
]
