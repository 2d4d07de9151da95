"""The section "Which tasks to record?" and its figure, from a plan written to disk."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.plan_summary import plan_record
from exogen.analysis.planner import plan_table
from exogen.config.planning import PlanQuestion
from exogen.experiments.planning import write_plan
from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Bullets, FigureBlock, Table
from exogen.report.figures.planning import plan_figure
from exogen.report.sections import planning
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from tests.analysis.planner_tables import COVERS, TASKS, coverage_score, subsets_table

QUESTION = PlanQuestion(metric="r2", horizon=1, budgets=(1, 2, 3), bootstrap=50)


def two_algorithm_plan() -> pd.DataFrame:
    results = pd.concat(
        [
            subsets_table(coverage_score(COVERS), algorithm="knn"),
            subsets_table(coverage_score(COVERS), algorithm="svr").assign(
                value=lambda t: t["value"] - 5
            ),
        ]
    )
    return plan_table(results, TASKS, QUESTION)


def context(directory) -> ReportContext:
    study = StudyOutputs(directory=directory, results=pd.DataFrame())
    return ReportContext(study, ReportWriter(directory / "report"), threshold=0.0)


def test_the_figure_has_a_panel_per_objective_and_a_line_per_algorithm_and_scope():
    figure = plan_figure(two_algorithm_plan(), "r2")
    axes = figure.axes
    assert [axis.get_title() for axis in axes] == [
        "mean over the unrecorded tasks",
        "worst unrecorded task",
    ]
    for axis in axes:
        assert len(axis.lines) == 2 * 2  # algorithms x (in sample, held out)
        assert len(axis.collections) == 2 * 2  # their shaded intervals
        assert all(line.get_xdata().tolist() == [1.0, 2.0, 3.0] for line in axis.lines)
    assert "R²" in axes[0].get_ylabel()


def test_the_section_shows_the_figure_table_and_conclusion(tmp_path):
    table = two_algorithm_plan()
    folder = StudyDir(tmp_path).plan
    write_plan(folder, table, plan_record(table, QUESTION, list(TASKS)))
    assert folder.record.is_file() and folder.table_csv.is_file()
    assert (folder.path / "figures" / "plan_scores.png").is_file()
    section = planning.build(context(tmp_path))
    assert section is not None and section.title == "Which tasks to record?"
    figure = next(b for b in section.blocks if isinstance(b, FigureBlock))
    assert (tmp_path / "report" / figure.files.png).is_file()
    assert "the highest mean held out is 90, KNN recording 2 task(s)" in figure.alt
    shown = next(b for b in section.blocks if isinstance(b, Table)).text
    assert len(shown) == 2 * 3  # algorithms x budgets
    assert list(shown["chosen"][:2]) == ["A", "A+B"]
    bullets = next(b for b in section.blocks if isinstance(b, Bullets))
    assert "the best held-out plan is KNN trained on A" in bullets.items[0]
    (finding,) = planning.findings(context(tmp_path))
    assert finding.startswith("Which tasks to record: ")
    assert finding == "Which tasks to record: " + " ".join(bullets.items[:3])  # one per budget


def test_no_plan_no_section(tmp_path):
    assert planning.build(context(tmp_path)) is None
    assert planning.findings(context(tmp_path)) == []
