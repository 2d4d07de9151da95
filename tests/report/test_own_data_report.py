"""A report of another dataset than PeARL (one's own recordings, the synthetic MyoPro)
compares nothing with the paper, whose numbers were measured on PeARL alone."""

from __future__ import annotations

from exogen.report import build_report
from tests.analysis.synthetic_study import CONFIG_YAML, write_study


def test_a_study_of_other_data_has_no_comparison_with_the_paper(tmp_path):
    study = write_study(tmp_path / "mine")
    config = CONFIG_YAML.replace("dataset: pearl-myopro-2023", "dataset: {name: synthetic}")
    (study / "config.yaml").write_text(config)
    page = build_report(study).read_text(encoding="utf-8")
    assert "How our numbers compare with the paper" not in page
    assert "Against the published scores" not in page
    assert "beside the paper" not in page
    assert "Scores per algorithm (%)" in page  # the scores themselves stay on the first screen
    findings = page[page.index("<main>") : page.index('<p class="part-name">')]
    assert "paper (%)" not in findings


def test_a_pearl_study_keeps_it(tmp_path):
    page = build_report(write_study(tmp_path / "pearl")).read_text(encoding="utf-8")
    assert "How our numbers compare with the paper" in page
    assert "Our cross-task scores beside the paper" in page


def test_the_first_line_counts_in_the_singular_and_the_plural(tmp_path):
    from exogen.report.context import ReportContext
    from exogen.report.sections import findings
    from exogen.report.study import StudyOutputs
    from exogen.report.writer import ReportWriter
    from tests.analysis.synthetic_study import results_table

    table = results_table(("knn",))
    one = table[table["participant"] == 1]
    context = ReportContext(StudyOutputs(tmp_path, one), ReportWriter(tmp_path / "r"), 80.0)
    assert findings._scope(context).startswith("1 participant, 1 algorithm, 6 tasks, ")
    context = ReportContext(StudyOutputs(tmp_path, table), ReportWriter(tmp_path / "r"), 80.0)
    assert findings._scope(context).startswith("3 participants, 1 algorithm, 6 tasks, ")
