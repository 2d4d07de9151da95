"""The yardsticks run beside the paper's algorithms (persistence, constant velocity, ridge)
are in the scores table but not in the paper's comparisons of algorithms: the graphs'
ranks, G, the task ranking, the matrices and the rank test read the same numbers as a
study that never ran them."""

from __future__ import annotations

import pandas as pd
import pytest

from exogen.analysis.ranking_tests import rank_test_record
from exogen.report.context import ReportContext
from exogen.report.study import StudyOutputs
from exogen.report.writer import ReportWriter
from exogen.results import BASELINES, paper_algorithm_rows
from tests.analysis.synthetic_study import results_table


def with_baselines() -> tuple[pd.DataFrame, pd.DataFrame]:
    paper = results_table()
    # each yardstick a copy of the best model's rows, 5 points better everywhere: it
    # would rank first and move the task ranking if it were counted
    best = paper[paper["algorithm"] == "lwpr"]
    extra = [best.assign(algorithm=name, value=best["value"] + 5.0) for name in BASELINES]
    return paper, pd.concat([paper, *extra], ignore_index=True)


def context(tmp_path, results, name):
    return ReportContext(StudyOutputs(tmp_path, results), ReportWriter(tmp_path / name), 80.0)


def test_the_paper_rows_are_the_rows_without_the_yardsticks():
    paper, both = with_baselines()
    pd.testing.assert_frame_equal(paper_algorithm_rows(both), paper)
    only = both[both["algorithm"] == "ridge"]
    assert paper_algorithm_rows(only) is only  # nothing else: its matrices stay


def test_comparisons_of_algorithms_read_the_same_numbers_as_without_the_yardsticks(tmp_path):
    paper, both = with_baselines()
    assert rank_test_record(paper_algorithm_rows(both)) == rank_test_record(paper)
    alone, beside = context(tmp_path, paper, "a"), context(tmp_path, both, "b")
    pd.testing.assert_frame_equal(beside.ranking, alone.ranking)
    pd.testing.assert_frame_equal(beside.scores, alone.scores)
    assert list(beside.matrices) == list(alone.matrices)
    headline = beside.headline.set_index("algorithm")
    assert set(BASELINES) <= set(headline.index)  # the scores table shows every algorithm
    assert headline.loc["same_step", "within_task_r2"] == pytest.approx(
        headline.loc["lwpr", "within_task_r2"] + 5.0
    )
