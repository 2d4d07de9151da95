"""The fast check of one row (``device_row_ok``, what a controller's stream runs every
tick) passes exactly the rows ``check_device_values`` passes: every bound tested on both
sides, and random rows near the bounds."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.device import ABSURD_MAGNITUDE, RANGES, check_device_values, device_row_ok
from exogen.data.schema import INPUTS, ROBOT_ACTION
from exogen.errors import DataError


def frame_passes(row: np.ndarray) -> bool:
    try:
        check_device_values(pd.DataFrame([row], columns=list(INPUTS)), "a row")
    except DataError:
        return False
    return True


def bounds() -> list[tuple[str, float]]:
    """Each column's bound as the module states it: a range, the thresholds' 0..100, or
    the absurd magnitude."""
    found = []
    for column in INPUTS:
        if column in RANGES:
            found.append((column, RANGES[column][0]))
        elif column in ROBOT_ACTION:
            found.append((column, 100.0))
        else:
            found.append((column, ABSURD_MAGNITUDE))
    return found


@pytest.mark.parametrize(("column", "bound"), bounds())
def test_each_bound_is_met_on_both_sides(column, bound):
    for value, passes in [(bound, True), (np.nextafter(bound, np.inf), False), (-bound, None)]:
        row = np.zeros(len(INPUTS))
        row[INPUTS.index(column)] = value
        expected = frame_passes(row)
        if passes is not None:
            assert expected is passes  # the bound is where the module says
        assert device_row_ok(row) is expected


def test_a_fractional_threshold_fails_both():
    row = np.zeros(len(INPUTS))
    row[INPUTS.index("biceps_threshold")] = 12.5
    assert not frame_passes(row) and not device_row_ok(row)


def test_random_rows_near_the_bounds_agree():
    rng = np.random.default_rng(7)
    scale = np.array([bound for _, bound in bounds()])
    for _ in range(500):
        row = scale * rng.uniform(-1.05, 1.05, size=len(INPUTS))
        thresholds = [INPUTS.index(c) for c in ROBOT_ACTION]
        row[thresholds] = np.round(row[thresholds]) if rng.random() < 0.7 else row[thresholds]
        assert device_row_ok(row) is frame_passes(row)
