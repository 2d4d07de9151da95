"""The threshold section (Fig. 5) on the synthetic study, whose transfers are known by
construction (``tests.analysis.synthetic_study``: the best off-diagonal R² is 90%), and the
sweep of every threshold beside it."""

from __future__ import annotations

import pytest

from exogen.report.context import ReportContext
from exogen.report.document import FigureBlock, Paragraph
from exogen.report.sections import threshold
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from tests.analysis.synthetic_study import results_table


def section_at(level: float, tmp_path):
    context = ReportContext(
        StudyOutputs(tmp_path, results_table()), ReportWriter(tmp_path / "r"), level
    )
    return threshold.build(context)


def figures(section) -> list[str]:
    return [block.files.png.stem for block in section.blocks if isinstance(block, FigureBlock)]


def test_with_edges_above_the_threshold_fig5_is_drawn(tmp_path):
    assert figures(section_at(80.0, tmp_path)) == ["fig5_threshold", "threshold_sweep"]


def test_when_no_transfer_reaches_it_a_sentence_replaces_the_empty_panels(tmp_path):
    section = section_at(99.0, tmp_path)
    assert figures(section) == ["threshold_sweep"]
    texts = [block.text for block in section.blocks if isinstance(block, Paragraph)]
    assert "No transfer reaches 99%, so G is 0 for every algorithm and task" in texts[-1]
    assert texts[-1].endswith("the figure below shows where each algorithm's transfers stop.")


def sweep_blocks(section) -> list[FigureBlock]:
    return [
        block
        for block in section.blocks
        if isinstance(block, FigureBlock) and block.files.png.stem == "threshold_sweep"
    ]


@pytest.mark.parametrize("level", [80.0, 99.0])
def test_the_sweep_is_drawn_whether_or_not_a_transfer_reaches_the_threshold(level, tmp_path):
    (sweep,) = sweep_blocks(section_at(level, tmp_path))
    assert (tmp_path / "r" / sweep.files.png).is_file()
    # each algorithm's best transfer is from H (90 - 8 a), to V, the first other task
    assert (
        "Each algorithm's best transfer: LWPR H→V 90.0%; KNN H→V 82.0%; SVR H→V 74.0%; "
        "XGBoost H→V 66.0%; MLP H→V 58.0%; GPR H→V 50.0%." in sweep.caption
    )
    assert "1 of the 180 transfers lie below -100%" in sweep.caption  # GPR's V->LR -150
    assert f"the threshold of this analysis ({level:g}%)" in sweep.caption
    assert "LWPR H→V at 90.0%" in sweep.alt


def test_without_any_transfer_there_is_no_sweep(tmp_path):
    results = results_table()
    diagonal = results[results["home_task"] == results["test_task"]]
    context = ReportContext(StudyOutputs(tmp_path, diagonal), ReportWriter(tmp_path / "r"), 80.0)
    section = threshold.build(context)
    assert sweep_blocks(section) == []
    texts = [block.text for block in section.blocks if isinstance(block, Paragraph)]
    assert texts[-1].endswith("Fig. 5 would be empty bars: it is not drawn.")
