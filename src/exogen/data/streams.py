"""Properties of a logged sensor stream that several concerns measure.

Lives in ``exogen.data`` because both the data-quality report and the preprocessing
diagnostics ask it, and data must not depend on preprocessing.
"""

from __future__ import annotations

import numpy as np


def interpolated_rows(imu: np.ndarray) -> np.ndarray:
    """Boolean per line: all channels equal the midpoint of the neighbouring lines.

    "Equal" allows a few units of rounding of the values involved (1e-12 relative): the
    measured second differences of such lines are below 6e-15, those of the others are of
    the order of the sensor noise. First and last lines are never counted.
    """
    out = np.zeros(len(imu), dtype=bool)
    if len(imu) < 3:
        return out
    second = np.abs(imu[2:] - 2.0 * imu[1:-1] + imu[:-2])
    scale = np.maximum(np.maximum(np.abs(imu[2:]), np.abs(imu[1:-1])), np.abs(imu[:-2]))
    out[1:-1] = np.all(second <= 1e-12 * np.maximum(scale, 1.0), axis=1)
    return out
