"""The trial curves behind the report's Fig. 3, as a long table.

For each participant and task: the K trials of the task (``exogen.samples.trial_curves``
on its forward-delta samples with the paper's 12 inputs) resampled onto L points, for the
elbow angle and elbow velocity. The report draws their mean and 99% band per task.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from exogen.samples import build_samples, trial_curves

TRIAL_COLUMNS: tuple[str, ...] = ("participant", "task", "trial", "point", "column", "value")
CURVE_COLUMNS: tuple[str, ...] = ("elbow_angle", "elbow_velocity")


def trial_table(
    frames: Mapping[tuple[int, str], pd.DataFrame], n_trials: int = 4, length: int = 250
) -> pd.DataFrame:
    """One row per (participant, task, trial, point, column)."""
    parts = []
    for (participant, task), frame in frames.items():
        samples = build_samples(frame)
        curves, _ = trial_curves(samples, n_trials, length)
        trial, point = np.meshgrid(np.arange(n_trials), np.arange(length), indexing="ij")
        for column in CURVE_COLUMNS:
            values = curves[:, :, samples.input_names.index(column)]
            parts.append(
                pd.DataFrame(
                    {
                        "participant": participant,
                        "task": task,
                        "trial": trial.ravel(),
                        "point": point.ravel(),
                        "column": column,
                        "value": values.ravel(),
                    }
                )
            )
    if not parts:
        return pd.DataFrame(columns=list(TRIAL_COLUMNS))
    return pd.concat(parts, ignore_index=True).loc[:, list(TRIAL_COLUMNS)]
