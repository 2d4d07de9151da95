"""The constants of the gyro Kalman filters (``exogen.kalman``) and the filters' names:
plain values in a leaf of their own, so that the command line offers them as flags
without compiling the filters (numba)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from exogen.errors import ConfigError

#: the filter implementations of ``exogen.preprocess.pipeline.FILTERS``
FilterName = Literal["linear", "unscented"]


@dataclass(frozen=True)
class KalmanParams:
    """Filter constants; the defaults reproduce the published Processed files."""

    #: time step of the transition model, s (constant; the logged times are not used)
    dt: float = 1 / 128
    #: measurement noise variance of the rate, (deg/s)^2
    R: float = 0.1
    #: process noise variance of the angle
    Q_angle: float = 0.0
    #: process noise variance of the rate
    Q_rate: float = 0.001
    #: initial covariance P0 * I
    P0: float = 1.0

    def __post_init__(self) -> None:
        for name in ("dt", "R", "P0"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"Kalman parameter {name} must be > 0, got {getattr(self, name)}")
        for name in ("Q_angle", "Q_rate"):
            if not getattr(self, name) >= 0:
                raise ConfigError(
                    f"Kalman parameter {name} must be >= 0, got {getattr(self, name)}"
                )
