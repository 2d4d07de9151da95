"""The threshold section (Fig. 5) on the synthetic study, whose transfers are known by
construction (``tests.analysis.synthetic_study``: the best off-diagonal R² is 90%)."""

from __future__ import annotations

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


def test_with_edges_above_the_threshold_fig5_is_drawn(tmp_path):
    section = section_at(80.0, tmp_path)
    assert any(isinstance(block, FigureBlock) for block in section.blocks)


def test_when_no_transfer_reaches_it_a_sentence_replaces_the_empty_panels(tmp_path):
    section = section_at(99.0, tmp_path)
    assert not any(isinstance(block, FigureBlock) for block in section.blocks)
    texts = [block.text for block in section.blocks if isinstance(block, Paragraph)]
    assert "No transfer reaches 99%, so G is 0 for every algorithm and task" in texts[-1]
