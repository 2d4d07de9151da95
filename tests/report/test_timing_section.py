"""The timing section on the synthetic study, whose fit times are known by construction
(``FIT_SECONDS``: 0.01 s for LWPR to 0.06 s for GPR, the fold offsets cancelling in the
median; every prediction 0.001 s): its figure, caption and tables."""

from __future__ import annotations

from exogen.report.context import ReportContext
from exogen.report.document import FigureBlock, Table
from exogen.report.sections import timing
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from tests.analysis.synthetic_study import results_table


def build(tmp_path, results):
    context = ReportContext(StudyOutputs(tmp_path, results), ReportWriter(tmp_path / "r"), 80.0)
    return timing.build(context)


def test_the_figure_and_its_caption_state_the_extremes(tmp_path):
    section = build(tmp_path, results_table())
    (figure,) = [block for block in section.blocks if isinstance(block, FigureBlock)]
    assert figure.files.png.name == "fit_and_predict_seconds.png"
    assert (tmp_path / "r" / figure.files.png).is_file()
    assert figure.caption == (
        "Median seconds per fit (90 fits each): fastest LWPR 0.01 s, slowest GPR 0.06 s, "
        "6 times as long. Median seconds per prediction (model x test task) (90 models "
        "each): 0.001 s for every algorithm."
    )
    assert "(fit, predict)" in figure.alt and "6 algorithms" in figure.alt
    tables = [block for block in section.blocks if isinstance(block, Table)]
    assert len(tables) == 2


def test_without_prediction_times_the_figure_has_the_fit_alone(tmp_path):
    results = results_table()
    section = build(tmp_path, results[results["metric"] != "predict_seconds"])
    (figure,) = [block for block in section.blocks if isinstance(block, FigureBlock)]
    assert "prediction" not in figure.caption and "(fit)" in figure.alt


def test_without_fit_times_there_is_no_section(tmp_path):
    results = results_table()
    assert build(tmp_path, results[~results["metric"].str.endswith("_seconds")]) is None
