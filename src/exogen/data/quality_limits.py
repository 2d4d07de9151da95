"""The severities of a finding of ``exogen.data.quality`` and where each of its checks
draws the line: plain values outside that package, so that the command line can offer
them as flags without loading the checks (numpy, pandas)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class Severity(StrEnum):
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"

    @property
    def rank(self) -> int:
        return _RANK[self]


_RANK = {Severity.INFO: 0, Severity.WARNING: 1, Severity.ERROR: 2}


@dataclass(frozen=True)
class QualityLimits:
    """Where each check draws the line. Units are the column's own (effort units for
    efforts and thresholds, degrees for angles, seconds for time).

    A channel is *near-constant* when its population standard deviation is below
    ``min_std`` or its most common value covers at least ``max_mode_fraction`` of the
    rows. 0.5 effort units is half the sEMG effort quantum (efforts are integers), and the
    threshold below which ``GuardedStandardScaler`` refuses to divide.
    """

    min_std: float = 0.5
    max_mode_fraction: float = 0.99
    effort_bounds: tuple[float, float] = (0.0, 100.0)
    saturation_info: float = 0.10
    saturation_warning: float = 0.50
    max_angle_range: float = 180.0
    max_angle_drift: float = 90.0
    restart_tolerance: float = 5.0
    min_block_rows: int = 50
    threshold_grid: tuple[float, ...] = tuple(float(v) for v in range(10, 55, 5))
    max_time_step: float = 0.2
    max_interpolated_fraction: float = 0.05
