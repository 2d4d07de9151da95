"""The threshold sweep against counts made by hand on small matrices: which transfers and
held-out scores reach each threshold, each algorithm's best transfer, and what lies below
the sweep."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.threshold_sweep import SWEEP, below_sweep, best_transfers, reach_sweep

TASKS = ["H", "V", "LR"]
NAN = np.nan


def matrix(rows: list[list[float]]) -> pd.DataFrame:
    return pd.DataFrame(rows, index=TASKS, columns=TASKS)


#: A: transfers 85, 10, -200, 79.5, 80, 50 (six), held out 90, 95, 60
#: B: transfers 20, 30, 40, 10 (two cells missing), held out 70, 75, 99
MATRICES = {
    "a": matrix([[90, 85, 10], [-200, 95, 79.5], [80, 50, 60]]),
    "b": matrix([[70, NAN, 20], [30, 75, 40], [NAN, 10, 99]]),
}


def at(table: pd.DataFrame, algorithm: str, threshold: float) -> pd.Series:
    rows = table[(table["algorithm"] == algorithm) & (table["threshold"] == threshold)]
    (row,) = rows.itertuples(index=False)
    return pd.Series(row._asdict())


@pytest.mark.parametrize(
    ("algorithm", "threshold", "reached", "transfers", "held_out_reached"),
    [
        ("a", 80.0, 2, 6, 2),  # 85 and 80 (79.5 is below); 90 and 95
        ("a", 79.5, 3, 6, 2),
        ("a", -100.0, 5, 6, 3),  # all but -200
        ("a", 100.0, 0, 6, 0),
        ("b", 25.0, 2, 4, 3),  # 30 and 40 of the four present
        ("b", 80.0, 0, 4, 1),  # 99 alone
    ],
)
def test_counts_and_shares_at_a_threshold(
    algorithm, threshold, reached, transfers, held_out_reached
):
    row = at(reach_sweep(MATRICES, [threshold]), algorithm, threshold)
    assert (row["reached"], row["transfers"]) == (reached, transfers)
    assert row["share"] == pytest.approx(reached / transfers)
    assert (row["held_out_reached"], row["held_out"]) == (held_out_reached, 3)
    assert row["held_out_share"] == pytest.approx(held_out_reached / 3)


def test_the_default_sweep_runs_from_minus_100_to_100_per_algorithm_in_order():
    table = reach_sweep(MATRICES)
    assert SWEEP[0] == -100.0 and SWEEP[-1] == 100.0 and len(SWEEP) == 201
    assert table["algorithm"].tolist() == ["a"] * 201 + ["b"] * 201
    assert table["threshold"].tolist() == list(SWEEP) * 2
    for _, curve in table.groupby("algorithm"):
        assert curve["reached"].is_monotonic_decreasing  # a higher bar, never more


def test_an_algorithm_without_any_transfer_has_no_share():
    lonely = {"c": matrix([[95, NAN, NAN], [NAN, 96, NAN], [NAN, NAN, 97]])}
    row = at(reach_sweep(lonely, [0.0]), "c", 0.0)
    assert row["transfers"] == 0 and math.isnan(row["share"])
    assert row["held_out_share"] == 1.0
    assert best_transfers(lonely).empty


def test_best_transfer_per_algorithm_off_the_diagonal():
    best = best_transfers(MATRICES)
    assert best.to_dict("records") == [
        {"algorithm": "a", "home_task": "H", "test_task": "V", "r2": 85.0},
        {"algorithm": "b", "home_task": "V", "test_task": "LR", "r2": 40.0},
    ]


def test_transfers_below_the_sweep_are_counted():
    assert below_sweep(MATRICES) == (1, 10)  # A's -200, of 6 + 4 transfers
