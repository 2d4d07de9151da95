"""Recordings -> model-ready arrays: segments, targets and sample selections."""

from exogen.samples.build import (
    DEFAULT_TARGET,
    DELTA_TARGETS,
    TARGETS,
    Features,
    RowMargin,
    Samples,
    build_features,
    build_samples,
    default_margin,
    output_names,
    output_quantities,
    pool,
    rows_within_margin,
    segment_ids,
)
from exogen.samples.history import (
    HISTORY_FORMS,
    STEPS_PER_SECOND,
    history_names,
    is_difference,
    model_inputs,
)
from exogen.samples.selection import SELECTIONS, averaged_trials, subsample, trial_curves
from exogen.samples.windows import Windows, rollout_windows

__all__ = [
    "DEFAULT_TARGET",
    "DELTA_TARGETS",
    "HISTORY_FORMS",
    "SELECTIONS",
    "STEPS_PER_SECOND",
    "TARGETS",
    "Features",
    "RowMargin",
    "Samples",
    "Windows",
    "averaged_trials",
    "build_features",
    "build_samples",
    "default_margin",
    "history_names",
    "is_difference",
    "model_inputs",
    "output_names",
    "output_quantities",
    "pool",
    "rollout_windows",
    "rows_within_margin",
    "segment_ids",
    "subsample",
    "trial_curves",
]
