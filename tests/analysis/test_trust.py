"""The trust tables on a hand-made results table: one participant, one-task training on
H and V, two folds whose values average to round numbers; every expected value below is
computed by hand from the table's construction."""

from __future__ import annotations

import numpy as np
import pandas as pd

from exogen.analysis.trust import (
    coverage_table,
    difficulty_table,
    ood_table,
    task_coverage_table,
    trust_finding,
    worst_cells,
    worst_finding,
)
from exogen.results import RESULT_COLUMNS, validate_results

#: (home, test) -> (coverage_0.9, interval_width_0.9, ood_share, ood_auroc), fold means
CELLS = {
    ("H", "H"): (0.90, 2.0, 0.05, np.nan),
    ("V", "V"): (0.92, 1.0, 0.07, 0.55),
    ("H", "V"): (0.88, 2.0, 0.50, 0.70),
    ("V", "H"): (0.40, 1.0, 0.90, 0.90),
}
METRICS = ("coverage_0.9", "interval_width_0.9", "ood_share", "ood_auroc")


def table() -> pd.DataFrame:
    rows = []
    for (home, test), values in CELLS.items():
        for fold, offset in ((0, -0.01), (1, 0.01)):
            for metric, value in zip(METRICS, values, strict=True):
                where = (1, "ridge", "1", home, home, fold, test, 0, 1, "direct", "all")
                rows.append((*where, metric, value + offset))
    return validate_results(pd.DataFrame(rows, columns=list(RESULT_COLUMNS)))


def test_coverage_seen_and_unseen_are_the_medians_of_the_cells():
    row = coverage_table(table()).iloc[0]
    assert row["level"] == "0.9" and row["seen_cells"] == 2 and row["unseen_cells"] == 2
    np.testing.assert_allclose(row["seen_coverage"], 0.91)  # median of 0.90, 0.92
    np.testing.assert_allclose(row["unseen_coverage"], 0.64)  # of 0.88, 0.40
    np.testing.assert_allclose(row["unseen_coverage_min"], 0.40)
    assert row["unseen_below"] == 0.5  # 0.40 is below 0.9 - 0.05, 0.88 is not
    np.testing.assert_allclose([row["seen_width"], row["unseen_width"]], [1.5, 1.5])


def test_the_ood_table_skips_an_undefined_auroc_and_reads_only_unseen_cells():
    row = ood_table(table()).iloc[0]
    np.testing.assert_allclose(row["seen_flagged"], 0.06)
    np.testing.assert_allclose(row["unseen_flagged"], 0.70)
    np.testing.assert_allclose(row["unseen_auroc"], 0.80)
    assert row["auroc_cells"] == 2


def test_the_finding_quotes_the_table():
    results = table()
    text = trust_finding(coverage_table(results), ood_table(results))
    assert text is not None
    assert "ridge 91% seen, 64% unseen (OOD AUROC 0.80)" in text
    assert text.endswith(
        "within a task at least the level, on a new task up to 26 point(s) under it."
    )


def test_a_table_without_intervals_has_no_trust_rows():
    results = table()
    plain = results[~results["metric"].isin(METRICS)]
    assert coverage_table(plain).empty and ood_table(plain).empty
    assert trust_finding(coverage_table(plain), ood_table(plain)) is None


def test_the_summary_lines_quote_the_cells():
    from exogen.analysis.trust import trust_lines, trust_record

    record = trust_record(table())
    assert record is not None
    lines = trust_lines(record)
    assert lines[0].startswith("Trust: 90% intervals at horizon 1")
    assert lines[1] == (
        "Trust: The tasks never seen that the 90% intervals cover least: H (ridge, horizon "
        "1: 40%, lowest cell 40%)."
    )
    assert lines[2] == (
        "Coverage ridge direct horizon 1 at 0.9: seen 91% (2 cells), unseen 64% "
        "(2 cells, lowest 40%)"
    )
    assert trust_record(table()[~table()["metric"].isin(METRICS)]) is None


def test_the_coverage_per_task_never_seen_is_of_its_unseen_cells_only():
    """Test task V is unseen only when trained on H (0.88), H only from V (0.40)."""
    tasks = task_coverage_table(table()).set_index("test_task")
    np.testing.assert_allclose(tasks.loc[["V", "H"], "coverage"], [0.88, 0.40])
    np.testing.assert_allclose(tasks.loc[["V", "H"], "lowest"], [0.88, 0.40])
    assert list(tasks["cells"]) == [1, 1] and set(tasks["level"]) == {"0.9"}


def test_the_worst_cells_come_lowest_first_and_name_who_and_what():
    worst = worst_cells(table())
    assert list(worst["test_task"]) == ["H", "V"]
    np.testing.assert_allclose(worst["coverage"], [0.40, 0.88])
    assert list(worst["participant"]) == [1, 1] and list(worst["algorithm"]) == ["ridge"] * 2


def test_the_worst_finding_names_only_tasks_under_the_level_by_more_than_five_points():
    tasks = task_coverage_table(table())
    assert worst_finding(tasks) == (
        "The tasks never seen that the 90% intervals cover least: H (ridge, horizon 1: 40%, "
        "lowest cell 40%)."
    )
    fine = tasks.assign(coverage=0.87, lowest=0.86)
    assert worst_finding(fine) == (
        "No task never seen falls more than 5 points under the 90% level (median over its cells)."
    )


def test_the_difficulty_table_is_the_median_auroc_of_the_unseen_cells():
    """Unseen cells' difficulty AUROC 0.70 and 0.90 (fold means): median 0.80, lowest
    0.70; the seen cells' 0.99 is not read; a table without the metric has no rows."""
    results = table()
    auroc = results[results["metric"] == "ood_auroc"].copy()
    auroc["metric"] = "difficulty_auroc"
    seen = auroc["home_task"] == auroc["test_task"]
    auroc.loc[seen, "value"] = 0.99
    row = difficulty_table(pd.concat([results, auroc], ignore_index=True)).iloc[0]
    np.testing.assert_allclose([row["unseen_auroc"], row["unseen_auroc_min"]], [0.80, 0.70])
    assert row["cells"] == 2
    assert difficulty_table(results).empty
