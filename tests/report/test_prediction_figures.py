"""The data of ``exogen plot``'s figures, on a predictions table made by hand: the
coverage of each level is the count of residuals inside the interval done by hand, the
trajectories are the table's columns, and every figure draws exactly those numbers (the
lines' data read back from the matplotlib artists)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.errors import DataError
from exogen.report.figures.predictions import (
    reliability_figure,
    rollout_figure,
    trajectories_figure,
)
from exogen.report.prediction_data import PredictionColumns, coverage, trajectories

NAN = float("nan")
#: two outputs, the changes of two quantities; row 0 lacks its history, row 4 the
#: recorded value (its block ended)
OUTPUT = {"elbow_angle_delta": [NAN, 1.0, 2.0, 0.0, 1.0], "wrist_angle_delta": [NAN] + [0.0] * 4}
RESIDUAL = {"elbow_angle": [NAN, 0.5, 3.0, -0.1, NAN], "wrist_angle": [NAN, 0.3, -0.9, 1.5, 0.0]}
#: half-widths of the intervals per level
HALF = {"0.5": 0.2, "0.9": 1.0}


def hand_table() -> pd.DataFrame:
    columns: dict[str, list[float]] = {"row": [10, 11, 12, 13, 14], **OUTPUT}
    for values, quantity in zip(OUTPUT.values(), RESIDUAL, strict=True):
        predicted = [100.0 + v for v in values]
        columns[f"predicted_{quantity}"] = predicted
        columns[f"recorded_{quantity}"] = [
            p + r for p, r in zip(predicted, RESIDUAL[quantity], strict=True)
        ]
        columns[f"residual_{quantity}"] = RESIDUAL[quantity]
    for level, q in HALF.items():
        for output, values in OUTPUT.items():
            columns[f"lower_{level}_{output}"] = [v - q for v in values]
            columns[f"upper_{level}_{output}"] = [v + q for v in values]
    table = pd.DataFrame(columns)
    table["reason"] = ["no history", "", "", "", ""]
    return table


#: counted by hand from RESIDUAL and HALF: |residual| <= q among the rows with a residual
HAND_COVERAGE = {
    ("0.5", "elbow_angle"): (1, 3),  # 0.5 out, 3.0 out, -0.1 in
    ("0.5", "wrist_angle"): (1, 4),  # 0.3, -0.9, 1.5 out, 0.0 in
    ("0.9", "elbow_angle"): (2, 3),  # 0.5 in, 3.0 out, -0.1 in
    ("0.9", "wrist_angle"): (3, 4),  # 0.3 in, -0.9 in, 1.5 out, 0.0 in
}


def test_the_columns_say_the_outputs_quantities_and_levels():
    columns = PredictionColumns.of(hand_table(), "p.csv")
    assert columns.outputs == tuple(OUTPUT)
    assert columns.quantities == ("elbow_angle", "wrist_angle")
    assert columns.levels == ("0.5", "0.9")


def test_coverage_is_the_hand_count():
    table = hand_table()
    measured = coverage(table, PredictionColumns.of(table, "p.csv"))
    for (level, quantity), (covered, n) in HAND_COVERAGE.items():
        row = measured[(measured["level"] == float(level)) & (measured["quantity"] == quantity)]
        assert (int(row["covered"].iloc[0]), int(row["n"].iloc[0])) == (covered, n)
        assert row["coverage"].iloc[0] == pytest.approx(covered / n, rel=1e-15)


def test_the_reliability_diagram_draws_the_diagonal_and_the_coverage():
    table = hand_table()
    figure = reliability_figure(coverage(table, PredictionColumns.of(table, "p.csv")), "t")
    diagonal, *lines = figure.axes[0].get_lines()
    assert list(diagonal.get_xdata()) == [0, 1] == list(diagonal.get_ydata())
    for line, quantity in zip(lines, ("elbow_angle", "wrist_angle"), strict=True):
        assert list(line.get_xdata()) == [0.5, 0.9]
        expected = [HAND_COVERAGE[(level, quantity)] for level in ("0.5", "0.9")]
        np.testing.assert_allclose(line.get_ydata(), [c / n for c, n in expected], rtol=1e-15)
        assert line.get_label().startswith(quantity)


def test_the_trajectories_are_the_tables_columns_against_time():
    table = hand_table()
    series = trajectories(table, PredictionColumns.of(table, "p.csv"))
    figure = trajectories_figure(series, "t")
    assert len(figure.axes) == 2
    for axis, quantity in zip(figure.axes, ("elbow_angle", "wrist_angle"), strict=True):
        recorded, predicted = axis.get_lines()
        time = np.array([10, 11, 12, 13, 14]) / 20  # 20 rows per second
        np.testing.assert_array_equal(recorded.get_xdata(), time)
        np.testing.assert_array_equal(recorded.get_ydata(), table[f"recorded_{quantity}"])
        np.testing.assert_array_equal(predicted.get_ydata(), table[f"predicted_{quantity}"])


def test_the_rollout_band_is_the_half_width_around_each_simulated_step():
    rollout = pd.DataFrame(
        {
            "row": [4, 5, 6, 7],
            "time_s": [0.2, 0.25, 0.3, 0.35],
            "simulated": [False, False, True, True],
            "recorded_elbow_angle": [1.0, 2.0, 3.0, 4.0],
            "simulated_elbow_angle": [1.0, 2.0, 3.5, 5.0],
        }
    )
    figure = rollout_figure(rollout, {"0.9": {"elbow_angle": 0.25}}, "t")
    axis = figure.axes[0]
    recorded, simulated = axis.get_lines()[:2]
    np.testing.assert_array_equal(recorded.get_ydata(), rollout["recorded_elbow_angle"])
    np.testing.assert_array_equal(simulated.get_ydata(), rollout["simulated_elbow_angle"])
    (band,) = axis.collections
    vertices = band.get_paths()[0].vertices
    for time, centre in ((0.3, 3.5), (0.35, 5.0)):
        at = vertices[np.isclose(vertices[:, 0], time), 1]
        assert (at.min(), at.max()) == (centre - 0.25, centre + 0.25)
    assert vertices[:, 0].min() == 0.3  # no band over the recorded states fed in


@pytest.mark.parametrize(
    ("drop", "words"),
    [
        ("row", "no 'row' column"),
        ("predicted_", "no predicted_<quantity> column"),
        ("residual_wrist_angle", "column 'residual_wrist_angle': missing beside predicted_"),
        ("wrist_angle_delta", "1 output column(s) before predicted_elbow_angle for 2"),
    ],
)
def test_a_table_without_the_layout_of_exogen_predict_is_one_data_error(drop, words):
    table = hand_table()
    table = table.loc[:, [c for c in table.columns if not c.startswith(drop)]]
    with pytest.raises(DataError, match=r"^file p\.csv") as caught:
        PredictionColumns.of(table, "p.csv")
    assert words in str(caught.value)
