"""The paper's Tables I-VI and the Markdown / LaTeX / CSV renderings."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from exogen.report.tables import (
    METRIC_FORMATS,
    PERCENT,
    format_frame,
    latex_escape,
    latex_table,
    markdown_table,
    paper_table,
    write_table,
)
from tests.analysis.synthetic_study import PARTICIPANT_OFFSET, TASKS, results_table


@pytest.fixture(scope="module")
def knn_table() -> pd.DataFrame:
    return paper_table(results_table(("knn", "gpr")), "knn")


def test_paper_table_shape_and_values(knn_table: pd.DataFrame) -> None:
    assert knn_table.shape == (3 * 6, 3 * 6)  # (participant, training) x (metric, test)
    assert knn_table.index.names == ["participant", "training task"]
    assert list(knn_table.columns.get_level_values(0).unique()) == ["r2", "rmse", "mae"]
    assert list(knn_table["r2"].columns) == list(TASKS)
    # knn off-diagonal cell H -> V is 82, participant 1 offset -3
    r2 = 82 + PARTICIPANT_OFFSET[1]
    assert knn_table.loc[(1, "H"), ("r2", "V")] == pytest.approx(r2)
    assert knn_table.loc[(1, "H"), ("rmse", "V")] == pytest.approx((100 - r2) / 100)
    assert knn_table.loc[(3, "E"), ("r2", "E")] == pytest.approx(95 + PARTICIPANT_OFFSET[3])
    assert knn_table.loc[(2, "P"), ("mae", "H")] == pytest.approx(0.004)


def test_markdown_has_a_row_per_participant_and_training_task(knn_table: pd.DataFrame) -> None:
    text = markdown_table(format_frame(knn_table, METRIC_FORMATS))
    lines = text.strip().splitlines()
    assert len(lines) == 2 + 18
    assert lines[0].startswith("| participant | training task | R² (%) H |")
    assert lines[2].split(" | ")[:4] == ["| 1", "H", "92.00", "79.00"]


def test_latex_is_booktabs_with_grouped_metric_headers(knn_table: pd.DataFrame) -> None:
    text = latex_table(format_frame(knn_table, METRIC_FORMATS), "KNN: R2, RMSE, MAE", "tab:knn")
    assert r"\begin{tabular}{ll" + "r" * 18 + "}" in text
    for command in (r"\toprule", r"\midrule", r"\bottomrule"):
        assert command in text
    assert r"\multicolumn{6}{c}{R\textsuperscript{2} (\%)} & \multicolumn{6}{c}{RMSE}" in text
    assert r"\cmidrule(lr){3-8} \cmidrule(lr){9-14} \cmidrule(lr){15-20}" in text
    rows = [line for line in text.splitlines() if line.endswith(r"\\") and "&" in line]
    assert len(rows) == 2 + 18  # two header rows
    # the participant is printed once per group of six training tasks
    assert sum(1 for r in rows[2:] if not r.startswith(" &")) == 3


def test_latex_escaping() -> None:
    assert latex_escape("50% of a_b & {c} #1 $x") == r"50\% of a\_b \& \{c\} \#1 \$x"


def test_missing_values_and_write_table(tmp_path, knn_table: pd.DataFrame) -> None:
    values = pd.DataFrame({"task": ["H", "V"], "G": [16.11, math.nan]})
    text = format_frame(values, {"G": PERCENT}, str)
    assert text["G"].tolist() == ["16.11", "n/a"]
    files = write_table(values, text, tmp_path, "g", "G per task", index=False)
    assert (tmp_path / files.markdown).read_text().splitlines()[2] == "| H | 16.11 |"
    assert r"\caption{G per task}" in (tmp_path / files.latex).read_text()
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / files.csv), values)
    wide = write_table(knn_table, format_frame(knn_table, METRIC_FORMATS), tmp_path, "knn", "k")
    back = pd.read_csv(tmp_path / wide.csv)
    assert len(back) == 18
    assert back.loc[0, "r2_V"] == pytest.approx(79.0)
