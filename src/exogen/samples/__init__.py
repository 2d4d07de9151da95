"""Recordings -> model-ready arrays: segments, targets and sample selections."""

from exogen.samples.build import (
    DEFAULT_TARGET,
    DELTA_TARGETS,
    TARGETS,
    Reach,
    Samples,
    build_samples,
    default_reach,
    rows_within_reach,
    segment_ids,
)
from exogen.samples.history import HISTORY_FORMS, history_names, model_inputs
from exogen.samples.selection import SELECTIONS, averaged_trials, subsample, trial_curves

__all__ = [
    "DEFAULT_TARGET",
    "DELTA_TARGETS",
    "HISTORY_FORMS",
    "SELECTIONS",
    "TARGETS",
    "Reach",
    "Samples",
    "averaged_trials",
    "build_samples",
    "default_reach",
    "history_names",
    "model_inputs",
    "rows_within_reach",
    "segment_ids",
    "subsample",
    "trial_curves",
]
