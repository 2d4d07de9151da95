"""The timing sentence's numbers against hand-made tables: the fastest and slowest
algorithm by median, their ratio, and the counts the medians are made of; and, from a
hand-made results table, the medians ``scores.timings`` gives them."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from exogen.analysis.scores import timings
from exogen.analysis.timing import timing_extremes


def table(medians: dict[str, float], fits: dict[str, int]) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "algorithm": list(medians),
            "fits": [fits[a] for a in medians],
            "median": list(medians.values()),
        }
    )


def test_fastest_slowest_and_how_many_times_as_long():
    found = timing_extremes(
        table({"knn": 0.02, "gpr": 3.0, "ridge": 0.005}, {"knn": 90, "gpr": 30, "ridge": 90})
    )
    assert found is not None
    assert (found.fastest, found.fastest_seconds) == ("ridge", 0.005)
    assert (found.slowest, found.slowest_seconds) == ("gpr", 3.0)
    assert found.ratio == pytest.approx(600.0)
    assert (found.fewest, found.most) == (30, 90)


def test_a_tie_goes_to_the_first_and_a_zero_median_has_no_ratio():
    found = timing_extremes(table({"a": 0.0, "b": 0.0, "c": 1.0}, {"a": 1, "b": 1, "c": 1}))
    assert found is not None and found.fastest == "a" and found.slowest == "c"
    assert math.isnan(found.ratio)
    assert timing_extremes(table({"a": math.nan}, {"a": 0})) is None


def test_the_medians_come_from_every_fit_once():
    """Two fits of knn (1 s and 3 s, each repeated on two test tasks) and three of gpr
    (2, 4 and 9 s): medians 2 and 4, so gpr takes twice as long."""
    rows = []
    for algorithm, seconds in {"knn": [1.0, 3.0], "gpr": [2.0, 4.0, 9.0]}.items():
        for fold, value in enumerate(seconds):
            for test in ("H", "V"):
                rows.append(
                    {"participant": 1, "algorithm": algorithm, "home_task": "H", "fold": fold}
                    | {"test_task": test, "output": "all", "metric": "fit_seconds", "value": value}
                )
    found = timing_extremes(timings(pd.DataFrame(rows)))
    assert found is not None
    assert (found.fastest, found.fastest_seconds, found.slowest, found.slowest_seconds) == (
        "knn",
        2.0,
        "gpr",
        4.0,
    )
    assert (found.fewest, found.most, found.ratio) == (2, 3, 2.0)
