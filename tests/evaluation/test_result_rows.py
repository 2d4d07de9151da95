"""The results table built as columns: every scored test set's rows, in order, with the
values computed by hand from its sufficient statistics, whichever sets it is scored with
(other outputs, other references, with or without a prediction time, other rows between)."""

from __future__ import annotations

import math

import pytest

from exogen.evaluation.table import ResultRows
from exogen.results import RESULT_COLUMNS

KEY = (1, "ridge", "1", "H", "H", 0, "V", 0, 1, "direct")


def key(test_task: str) -> tuple:
    return (*KEY[:6], test_task, *KEY[7:])


#: two outputs, the constant-velocity reference exact on the second (no skill there)
TWO = {
    "n": 4,
    "sse": [1.0, 2.0],
    "sst": [4.0, 8.0],
    "sae": [2.0, 3.0],
    "reference_sse": {"same_step": [2.0, 0.0], "zero_delta": [4.0, 4.0]},
    "predict_seconds": 0.25,
}
#: one output, no reference, no prediction time
ONE = {"n": 2, "sse": [3.0], "sst": [0.0], "sae": [1.0]}


def rows_of(table, test_task):
    own = table[table["test_task"] == test_task]
    return list(zip(own["output"], own["metric"], own["value"], strict=True))


def same_rows(found: list[tuple], expected: list[tuple]) -> bool:
    """The same (output, metric) in order, the values equal up to rounding (NaN as NaN)."""
    names = [(output, metric) for output, metric, _ in found]
    values = [value for _, _, value in found]
    return names == [row[:2] for row in expected] and values == pytest.approx(
        [row[2] for row in expected], nan_ok=True
    )


def test_each_set_has_its_rows_in_order_with_the_values_of_its_statistics():
    rows = ResultRows("uniform")
    rows.add(key("H"), ["all"], ["fit_seconds"], [0.5])
    rows.add_scores(key("V"), ["a", "b"], TWO)
    rows.add_scores(key("LR"), ["a"], ONE)
    rows.add(key("LR"), ["all"], ["predict_seconds"], [0.125])
    rows.add_scores(key("RL"), ["a", "b"], {**TWO, "sse": [0.0, 8.0]})
    table = rows.table()
    assert list(table.columns) == list(RESULT_COLUMNS)
    assert list(table["test_task"].unique()) == ["H", "V", "LR", "RL"]
    assert rows_of(table, "H") == [("all", "fit_seconds", 0.5)]
    # V by hand: R^2 = 100 (1 - sse/sst), RMSE = sqrt(sse/n), MAE = sae/n,
    # skill = 1 - sse/sse_ref (none where the reference is exact)
    r2, rmse, mae = [75.0, 75.0], [0.5, math.sqrt(0.5)], [0.5, 0.75]
    same_step, zero_delta = [0.5, math.nan], [0.75, 0.5]
    expected = []
    for j, output in enumerate("ab"):
        expected += [(output, "r2", r2[j]), (output, "rmse", rmse[j]), (output, "mae", mae[j])]
        expected += [(output, "skill_vs_same_step", same_step[j])]
        expected += [(output, "skill_vs_zero_delta", zero_delta[j])]
    expected += [
        ("all", "r2", 75.0),
        ("all", "rmse", (0.5 + math.sqrt(0.5)) / 2),
        ("all", "mae", 0.625),
        ("all", "skill_vs_same_step", 0.5),  # the outputs where it is defined
        ("all", "skill_vs_zero_delta", 0.625),
        ("all", "predict_seconds", 0.25),
    ]
    assert same_rows(rows_of(table, "V"), expected)
    # a constant truth (sst 0) predicted with errors scores 0, as scikit-learn's r2_score
    assert same_rows(
        rows_of(table, "LR"),
        [
            ("a", "r2", 0.0),
            ("a", "rmse", math.sqrt(1.5)),
            ("a", "mae", 0.5),
            ("all", "r2", 0.0),
            ("all", "rmse", math.sqrt(1.5)),
            ("all", "mae", 0.5),
            ("all", "predict_seconds", 0.125),
        ],
    )
    perfect = {metric: value for output, metric, value in rows_of(table, "RL") if output == "a"}
    assert perfect["r2"] == 100.0 and perfect["skill_vs_same_step"] == 1.0


def test_variance_weighted_r2_pools_the_outputs_sums():
    rows = ResultRows("variance_weighted")
    rows.add_scores(key("V"), ["a", "b"], {**TWO, "sse": [1.0, 6.0]})
    averaged = {metric: v for output, metric, v in rows_of(rows.table(), "V") if output == "all"}
    assert averaged["r2"] == pytest.approx(100 * (1 - 7.0 / 12.0))  # uniform: (75 + 25) / 2


def test_no_rows_is_an_empty_table_of_the_result_columns():
    table = ResultRows("uniform").table()
    assert table.empty and list(table.columns) == list(RESULT_COLUMNS)
    assert str(table["value"].dtype) == "float64" and str(table["fold"].dtype) == "int64"
