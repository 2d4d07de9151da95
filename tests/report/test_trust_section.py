"""The report's section "Can you trust a prediction on a new task?": present with a study
of ``intervals``, its numbers those of ``exogen.analysis.trust`` on the study's results,
and absent without intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd

from exogen.analysis.trust import coverage_table, task_coverage_table, worst_cells
from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from exogen.report import build_report
from exogen.results import read_results

HEADING = "Can you trust a prediction on a new task?"


def _study(folder, intervals: list[float]) -> str:
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2, "seed": 0}},
        "tasks": ["H", "V"],
        "selection": {"kind": "all"},
        "algorithms": ["ridge"],
        "n_folds": 2,
        "intervals": intervals,
        "n_jobs": 1,
        "out": folder,
    }
    run_study(build_config(raw), build_run_options(raw))
    build_report(folder)
    return (folder / "report" / "report.md").read_text(encoding="utf-8")


def test_a_study_with_intervals_has_the_section_and_its_finding(tmp_path):
    folder = tmp_path / "study"
    markdown = _study(folder, [0.9])
    assert f"## {HEADING}" in markdown
    expected = coverage_table(read_results(folder / "results.parquet"))
    written = pd.read_csv(folder / "report" / "tables" / "trust_coverage.csv")
    np.testing.assert_allclose(written["unseen_coverage"], expected["unseen_coverage"])
    assert "90% intervals at horizon 1 cover a median of ridge" in markdown
    results = read_results(folder / "results.parquet")
    tasks = pd.read_csv(folder / "report" / "tables" / "trust_tasks.csv")
    np.testing.assert_allclose(tasks["coverage"], task_coverage_table(results)["coverage"])
    worst = pd.read_csv(folder / "report" / "tables" / "trust_worst.csv")
    np.testing.assert_allclose(worst["coverage"], worst_cells(results)["coverage"])
    assert not (folder / "report" / "tables" / "trust_difficulty.csv").exists()  # no learned scale


def test_a_study_without_intervals_has_no_trust_section(tmp_path):
    assert HEADING not in _study(tmp_path / "plain", [])
