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
