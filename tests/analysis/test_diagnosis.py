"""Diagnosis: input shift against hand-computed answers, R^2 per output on the known
synthetic table, and the shift-vs-transfer rank correlation on constructed pairs."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.diagnosis import (
    input_shift,
    output_cells,
    output_summary,
    pair_shift,
    shift_table,
    shift_transfer_correlation,
)
from exogen.results import RESULT_COLUMNS, TRAINING_COLUMNS
from exogen.samples import Samples
from tests.analysis.synthetic_study import ALGORITHMS, OUTPUTS, known_matrix, results_table

NAMES = ("angle", "threshold", "effort")


def columns(shifted: float, n: int = 101) -> np.ndarray:
    """``angle`` on [shifted, shifted + 1], a constant ``threshold``, ``effort`` on [0, 2]."""
    return np.column_stack(
        [np.linspace(shifted, shifted + 1.0, n), np.full(n, 30.0), np.linspace(0.0, 2.0, n)]
    )


def test_a_shifted_destination_has_the_known_out_of_range_fraction_and_smd():
    home, dest = columns(0.0), columns(0.5)
    shift = input_shift(home, dest, NAMES).set_index("input")
    # dest angles 0.5, 0.51, ..., 1.5: the 50 above 1.0 lie outside home's [0, 1]
    assert shift.loc["angle", "out_of_range"] == pytest.approx(50 / 101)
    sd = math.sqrt(sum((x - 0.5) ** 2 for x in np.linspace(0, 1, 101)) / 100)
    assert shift.loc["angle", "smd"] == pytest.approx(0.5 / sd)
    assert shift.loc["threshold", "out_of_range"] == 0 and shift.loc["threshold", "smd"] == 0
    assert shift.loc["effort", "out_of_range"] == 0 and shift.loc["effort", "smd"] == 0
    back = input_shift(dest, home, NAMES).set_index("input")
    assert back.loc["angle", "out_of_range"] == pytest.approx(50 / 101)
    assert back.loc["angle", "smd"] == pytest.approx(-0.5 / sd)
    moved = input_shift(columns(0.0), columns(0.0) + np.array([0.0, 5.0, 0.0]), NAMES).set_index(
        "input"
    )
    assert moved.loc["threshold", "out_of_range"] == 1 and moved.loc["threshold", "smd"] == np.inf


def samples(task: str, X: np.ndarray) -> Samples:
    n = len(X)
    return Samples(X, np.zeros((n, 1)), NAMES, ("y",), np.zeros(n, int), np.arange(n), 1, task)


def test_shift_table_covers_every_ordered_pair_and_pair_shift_averages_inputs():
    data = {(1, "A"): samples("A", columns(0.0)), (1, "B"): samples("B", columns(0.5))}
    table = shift_table(data)
    assert len(table) == 2 * len(NAMES)
    assert set(zip(table["home_task"], table["test_task"], strict=True)) == {("A", "B"), ("B", "A")}
    pairs = pair_shift(table)
    assert pairs.loc[(1, "A", "B"), "out_of_range"] == pytest.approx((50 / 101) / 3)
    only_angle = pair_shift(table, ["angle"])
    assert only_angle.loc[(1, "A", "B"), "out_of_range"] == pytest.approx(50 / 101)
    smd = table.set_index(["home_task", "input"]).loc[("A", "angle"), "smd"]
    assert only_angle.loc[(1, "A", "B"), "abs_smd"] == pytest.approx(abs(smd))


def pair_results(r2: dict[tuple[str, str], float]) -> pd.DataFrame:
    rows = []
    for (home, dest), value in r2.items():
        for fold in range(2):
            rows.append((1, "knn", home, fold, dest, 1, "direct", "all", "r2", value + fold - 0.5))
    for home in {h for h, _ in r2}:
        rows.append((1, "knn", home, 0, home, 1, "direct", "all", "r2", 99.0))
    return pd.DataFrame(
        rows,
        columns=[c for c in RESULT_COLUMNS if c not in TRAINING_COLUMNS],
    )


def test_transfer_falls_with_shift_gives_rho_minus_one():
    pairs = pd.DataFrame(
        {
            "participant": 1,
            "home_task": ["A", "A", "B", "B"],
            "test_task": ["B", "C", "A", "C"],
            "out_of_range": [0.1, 0.2, 0.3, 0.4],
            "abs_smd": [1.0, 1.0, 1.0, 1.0],  # constant: no rank correlation
        }
    ).set_index(["participant", "home_task", "test_task"])
    results = pair_results({("A", "B"): 80.0, ("A", "C"): 50.0, ("B", "A"): 0.0, ("B", "C"): -9.0})
    table = shift_transfer_correlation(pairs, results).set_index("measure")
    assert table.loc["out_of_range", "rho"] == pytest.approx(-1.0)
    assert table.loc["out_of_range", "pairs"] == 4  # the diagonal cells are not pairs
    assert math.isnan(table.loc["abs_smd", "rho"])


def test_r2_per_output_from_the_known_table():
    table = results_table()
    cells = output_cells(table)
    assert set(cells["output"]) == set(OUTPUTS)
    # 3 participants x 6 algorithms x 36 cells x 2 outputs
    assert len(cells) == 3 * len(ALGORITHMS) * 36 * len(OUTPUTS)
    summary = output_summary(table).set_index(["algorithm", "output"])
    for algorithm in ALGORITHMS:
        matrix = known_matrix(algorithm).to_numpy()
        off = matrix[~np.eye(6, dtype=bool)]
        for output in OUTPUTS:
            # the per-output rows are the averaged rows minus 500 (see synthetic_study)
            row = summary.loc[(algorithm, output)]
            assert row["within_task_r2"] == pytest.approx(95.0 - 500.0)
            assert row["cross_task_r2"] == pytest.approx(off.mean() - 500.0)
            assert row["cross_task_median_r2"] == pytest.approx(np.median(off) - 500.0)
    assert list(summary.index.get_level_values(0).unique()) == list(ALGORITHMS)
