"""The report section "Does the published result hold?" from a small sensitivity run:
figures drawn, tables written, and a conclusion whose numbers are those of the table."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest

from exogen.experiments.sensitivity import run_sensitivity
from exogen.layout import StudyDir
from exogen.parquet import read_parquet
from exogen.report import build_report
from exogen.report.sections.sensitivity import TITLE
from tests.analysis.synthetic_study import results_table, write_study
from tests.evaluation.sensitivity_fakes import (
    DriftSource,
    GuardedRegistry,
    small_config,
    steps_config,
)
from tests.evaluation.study_fakes import FakeRegistry


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("sensitivity_report") / "out"
    run_sensitivity(small_config(out), dataset=DriftSource(), registry=FakeRegistry())
    return build_report(out).parent


def markdown(report: Path) -> str:
    return (report / "report.md").read_text(encoding="utf-8")


def test_section_has_its_figures_and_tables(report):
    assert f"## {TITLE}" in markdown(report)
    assert TITLE in (report / "index.html").read_text(encoding="utf-8")
    for name in ("sensitivity_scores", "sensitivity_shift"):
        image = matplotlib.image.imread(report / "figures" / f"{name}.png")
        assert image.shape[0] > 200 and image.shape[1] > 400
        assert np.std(image[..., :3]) > 0.05  # drawn, not blank
        assert (report / "figures" / f"{name}.svg").stat().st_size > 10_000
    for name in ("sensitivity_variants", "sensitivity_cross_task", "sensitivity_output_r2"):
        assert (report / "tables" / f"{name}.csv").is_file()
    shown = pd.read_csv(report / "tables" / "sensitivity_cross_task.csv", index_col=0)
    assert len(shown) == 8 and list(shown.columns) == ["KNN", "Ridge"]  # display names (registry)


def test_conclusion_is_computed_from_the_table(report):
    text = markdown(report).replace("\\", "")  # Markdown escapes of _ and <
    table = read_parquet(StudyDir(report.parent).sensitivity.table)
    per_variant = table.groupby("variant", sort=False)
    below = per_variant["cross_task_r2"].apply(lambda s: (s < 0).sum() > len(s) / 2)
    assert f"In {int(below.sum())} of {len(below)} variants most algorithms score below zero" in (
        text
    )
    median = per_variant["cross_task_median_r2"].apply(lambda s: (s < 0).sum() > len(s) / 2)
    assert f"instead of the mean, in {int(median.sum())} of {len(median)}." in text
    mad = per_variant["mean_abs_difference"].first()
    assert f"The variant closest to the published scores is {mad.idxmin()} " in text
    assert f"mean absolute difference {mad.min():.2f} points" in text
    default = table[table["default"]]
    negative = int((default["cross_task_r2"] < 0).sum())
    assert f"{negative} of {len(default)} algorithms score below zero across tasks" in text
    top = table.loc[table["cross_task_r2"].idxmax()]
    assert f"any variant is {top['cross_task_r2']:.2f}%" in text
    # the restriction of the all-samples variants is stated
    assert "4 of 8 variants (selection all) were restricted" in text


def test_without_sensitivity_results_there_is_no_section(tmp_path):
    study = write_study(tmp_path / "study", results_table(("knn", "svr")), trials=False)
    assert TITLE not in (build_report(study).parent / "report.md").read_text(encoding="utf-8")


def test_history_and_horizon_axes_are_shown(tmp_path):
    out = tmp_path / "out"
    config = steps_config(out)
    run_sensitivity(config, dataset=DriftSource(), registry=GuardedRegistry())
    report = build_report(out).parent
    variants = pd.read_csv(report / "tables" / "sensitivity_variants.csv")
    assert variants[["history", "horizon"]].to_numpy().tolist() == [[0, 1], [0, 3], [1, 1], [1, 3]]
    text = markdown(report).replace("\\", "")
    assert "history: 0, 1; horizon: 1, 3)" in text
    assert "horizon 1 -> 3: the within-task R² changes by a median of" in text
    # an axis value is shown as it is, not as a change in points
    effects = (report / "tables" / "sensitivity_axis_effects.md").read_text(encoding="utf-8")
    assert "| history | 1 | 0 |" in effects.replace("\\", "")


def test_the_findings_state_the_grid_verdict_and_link_to_it(report):
    page = (report / "index.html").read_text(encoding="utf-8")
    findings = page[page.index('<section id="findings">') : page.index('<p class="part-name">')]
    variants = pd.read_csv(StudyDir(report.parent).sensitivity.variants_csv)
    mostly = int((variants["below_zero"] > variants["algorithms"] / 2).sum())
    sentence = (
        f"Over the {len(variants)} variants of the evaluation choices the paper leaves open, "
        f"most algorithms score below zero across tasks in {mostly};"
    )
    assert sentence in findings.replace("&#x27;", "'")
    assert '<a class="to" href="#sensitivity">' in findings
