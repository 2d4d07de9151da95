"""The report section "Does a model beat naive extrapolation?": absent without skill rows;
with them, a figure (one panel per prediction kind, scope and reference, lines told apart
without colour), the skill table and the conclusion of ``analysis.forecast``."""

from __future__ import annotations

import html
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest

from exogen.analysis.forecast import forecast_conclusion, skill_table
from exogen.report import build_report
from exogen.report.contents import SECTIONS
from exogen.report.context import ReportContext
from exogen.report.document import Bullets, Document, FigureBlock, Section, Table
from exogen.report.figures.forecasting import skill_figure
from exogen.report.html import render_html
from exogen.report.markdown import render_markdown
from exogen.report.sections import forecasting, sensitivity
from exogen.report.sections.forecasting import TITLE
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from tests.analysis.forecast_skills import LEVELS, skill_results
from tests.analysis.synthetic_study import results_table, write_study


def context_of(results: pd.DataFrame, report_dir: Path) -> ReportContext:
    return ReportContext(StudyOutputs(report_dir.parent, results), ReportWriter(report_dir), 80.0)


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> tuple[Section, Path]:
    report_dir = tmp_path_factory.mktemp("forecast") / "report"
    section = forecasting.build(context_of(skill_results(), report_dir))
    assert section is not None
    return section, report_dir


def test_the_section_follows_the_sensitivity_section_among_the_extended_analyses():
    builds = [spec.build for spec in SECTIONS]
    assert builds.index(forecasting.build) == builds.index(sensitivity.build) + 1
    assert SECTIONS[builds.index(forecasting.build)].part == "extended"


def test_absent_without_skill_metrics(tmp_path: Path, small_study: Path):
    assert forecasting.build(context_of(results_table(("knn", "svr")), tmp_path / "r")) is None
    assert TITLE not in (build_report(small_study).parent / "report.md").read_text("utf-8")


def test_figure_written_and_described(built):
    section, report_dir = built
    figures = [b for b in section.blocks if isinstance(b, FigureBlock)]
    assert len(figures) == 1
    image = matplotlib.image.imread(report_dir / figures[0].files.png)
    assert image.shape[0] > 300 and image.shape[1] > 600
    assert np.std(image[..., :3]) > 0.05  # drawn, not blank
    assert (report_dir / figures[0].files.svg).stat().st_size > 10_000
    page = render_html(Document("t", "s", [section]), report_dir)
    assert figures[0].alt.startswith("Line charts of the median skill of 4 algorithms")
    assert html.escape(figures[0].alt) in page  # as the image's alt or the SVG's label
    assert f"## {TITLE}" in render_markdown(Document("t", "s", [section]))


def test_table_has_a_row_per_key_and_the_conclusion_is_the_analysis(built):
    section, report_dir = built
    (table,) = [b for b in section.blocks if isinstance(b, Table)]
    shown = pd.read_csv(report_dir / table.files.csv)
    assert len(shown) == len(LEVELS)
    assert set(shown["algorithm"]) == {"KNN", "Ridge", "same_step", "zero_delta"}
    knn = shown[(shown["algorithm"] == "KNN") & (shown["horizon"] == 1)]
    assert list(knn["reference"]) == ["constant velocity (same_step)", "persistence (zero_delta)"]
    (bullets,) = [b for b in section.blocks if isinstance(b, Bullets)]
    assert list(bullets.items) == forecast_conclusion(skill_table(skill_results()))


def test_figure_panels_and_greyscale_styles():
    table = skill_table(skill_results())
    figure = skill_figure(table)
    # rows: same_step, zero_delta; columns: (direct, rollout) x (within, across)
    assert len(figure.axes) == 2 * 4
    direct_within = figure.axes[0]
    lines = [line for line in direct_within.get_lines() if not line.get_label().startswith("_")]
    assert len(lines) == 3  # KNN, ridge and the zero_delta reference; same_step has no self row
    styles = {(line.get_linestyle(), line.get_marker()) for line in lines}
    assert len(styles) == 3  # told apart without colour
    reference = [line for line in lines if line.get_linestyle() == "--"]
    assert len(reference) == 1 and reference[0].get_fillstyle() == "none"
    # the values drawn are the medians, clipped at the floor: zero_delta at horizons 1 and 5
    assert list(reference[0].get_ydata()) == pytest.approx([-0.43, 0.42])


def test_whole_report_with_skill_rows(tmp_path: Path):
    base = results_table(("knn", "svr")).assign(horizon=1, prediction="direct")
    skill = skill_results().query("metric.str.startswith('skill_vs_')", engine="python")
    skill = skill[skill["algorithm"].isin(["knn", "ridge"])].replace(
        {"algorithm": {"ridge": "svr"}}
    )
    study = write_study(tmp_path / "study", pd.concat([base, skill], ignore_index=True))
    report = build_report(study).parent
    assert f"## {TITLE}" in (report / "report.md").read_text("utf-8")
    assert (report / "figures" / "forecast_skill.png").is_file()
    assert len(pd.read_csv(report / "tables" / "forecast_skill.csv")) == 9
    page = (report / "index.html").read_text("utf-8")
    findings = page[page.index('<section id="findings">') : page.index('<p class="part-name">')]
    assert "Across tasks, a learned model beats on most cells" in findings
    assert '<a class="to" href="#forecasting">' in findings
