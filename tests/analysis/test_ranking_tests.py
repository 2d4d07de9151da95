"""Friedman and Nemenyi against hand computations and Demsar's (2006) published values."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.ranking_tests import (
    RankTest,
    algorithm_rank_test,
    block_scores,
    critical_difference,
    friedman_nemenyi,
    nemenyi_q,
    rank_test_record,
)
from exogen.errors import DataError
from tests.analysis.synthetic_study import ALGORITHMS, PARTICIPANTS, TASKS, results_table

#: six blocks x four algorithms, the rank each algorithm gets in each block (no ties);
#: scores are made from them so that rank 1 has the highest score
RANKS = np.array(
    [
        [1, 2, 3, 4],
        [1, 3, 2, 4],
        [2, 1, 3, 4],
        [1, 2, 4, 3],
        [1, 3, 2, 4],
        [2, 1, 4, 3],
    ]
)


def scores_of(ranks: np.ndarray) -> pd.DataFrame:
    return pd.DataFrame(10.0 - ranks, columns=["a", "b", "c", "d"])


def test_friedman_and_nemenyi_equal_the_hand_computation():
    """Mean ranks: a (1+1+2+1+1+2)/6 = 8/6, b 12/6, c 18/6, d 22/6. With N = 6, k = 4:
    chi2 = 12 N / (k (k + 1)) * (sum R_j^2 - k (k + 1)^2 / 4)
         = 72 / 20 * ((64 + 144 + 324 + 484) / 36 - 25) = 3.6 * (1016 / 36 - 25) = 11.6;
    F = (N - 1) chi2 / (N (k - 1) - chi2) = 5 * 11.6 / (18 - 11.6) = 9.0625;
    CD = q_0.05 sqrt(k (k + 1) / (6 N)) = 2.569 * sqrt(20 / 36) = 1.9148 (Demsar's
    q_0.05 = 2.569 for k = 4)."""
    test = friedman_nemenyi(scores_of(RANKS))
    assert test.mean_ranks.to_dict() == pytest.approx({"a": 8 / 6, "b": 2.0, "c": 3.0, "d": 22 / 6})
    assert list(test.mean_ranks.index) == ["a", "b", "c", "d"]
    assert test.friedman_statistic == pytest.approx(11.6)
    assert test.iman_davenport_statistic == pytest.approx(9.0625)
    assert test.q_alpha == pytest.approx(2.569, abs=5e-4)
    assert test.critical_difference == pytest.approx(2.569 * math.sqrt(20 / 36), rel=2e-4)
    assert test.blocks == 6 and test.dropped_blocks == 0
    # a and d differ (22/6 - 8/6 = 2.33 >= 1.91), a and c do not (1.67)
    assert test.differ("a", "d") and not test.differ("a", "c")
    assert test.cliques() == [("a", "b", "c"), ("b", "c", "d")]


def test_p_values_follow_the_chi_square_and_f_distributions():
    from scipy import stats

    test = friedman_nemenyi(scores_of(RANKS))
    assert test.friedman_p == pytest.approx(stats.chi2.sf(11.6, 3))
    assert test.iman_davenport_p == pytest.approx(stats.f.sf(9.0625, 3, 15))


def test_demsars_worked_example_critical_difference():
    """Demsar (2006), section 3.2.2: four classifiers on 14 data sets, CD = 1.25 at 0.05;
    and his Table 5a's q_0.05 for k = 2..6: 1.960, 2.343, 2.569, 2.728, 2.850 (three
    decimals, not always rounded: 2.3437 is printed 2.343)."""
    assert critical_difference(4, 14) == pytest.approx(1.25, abs=5e-3)
    for k, q in zip(range(2, 7), (1.960, 2.343, 2.569, 2.728, 2.850), strict=True):
        assert nemenyi_q(k) == pytest.approx(q, abs=1e-3)
    assert nemenyi_q(4, 0.10) == pytest.approx(2.291, abs=1e-3)


def test_ties_share_the_mean_rank_and_lower_is_better_reverses():
    scores = pd.DataFrame({"a": [5.0, 1.0, 3.0], "b": [5.0, 2.0, 2.0], "c": [1.0, 3.0, 1.0]})
    higher = friedman_nemenyi(scores)
    assert higher.ranks.iloc[0].tolist() == [1.5, 1.5, 3.0]
    lower = friedman_nemenyi(scores, higher_is_better=False)
    assert lower.ranks.iloc[0].tolist() == [2.5, 2.5, 1.0]
    assert lower.ranks.iloc[1].tolist() == [1.0, 2.0, 3.0]


def test_a_block_with_a_missing_score_is_dropped_and_counted():
    scores = scores_of(RANKS)
    scores.loc[6] = [np.nan, 1.0, 2.0, 3.0]
    test = friedman_nemenyi(scores)
    assert test.blocks == 6 and test.dropped_blocks == 1
    assert test.friedman_statistic == pytest.approx(11.6)


def test_fewer_than_three_algorithms_is_a_data_error():
    with pytest.raises(DataError, match="at least 3 algorithms"):
        friedman_nemenyi(scores_of(RANKS)[["a", "b"]])


def test_cliques_are_maximal_runs_within_the_critical_difference():
    ranks = pd.Series({"A": 1.0, "B": 1.5, "C": 2.8, "D": 3.5})

    def cliques(cd: float) -> list[tuple[str, ...]]:
        test = RankTest(pd.DataFrame(), ranks, 0, 0.0, 1.0, 0.0, 1.0, 0.05, 2.569, cd)
        return test.cliques()

    assert cliques(1.0) == [("A", "B"), ("C", "D")]
    assert cliques(1.4) == [("A", "B"), ("B", "C"), ("C", "D")]
    assert cliques(0.4) == []
    assert cliques(3.0) == [("A", "B", "C", "D")]


def test_the_study_cells_are_the_blocks():
    """The synthetic study's matrices put the algorithms in a fixed order in every
    off-diagonal cell (90 - 8 a - 2 i + offsets); GPR's one outlier keeps it last. 3
    participants x 30 task pairs = 90 blocks; RMSE (lower is better) gives the same ranks."""
    results = results_table()
    blocks = block_scores(results)
    assert blocks.shape == (len(PARTICIPANTS) * len(TASKS) * (len(TASKS) - 1), len(ALGORITHMS))
    assert list(blocks.columns) == list(ALGORITHMS)
    test = algorithm_rank_test(results)
    assert test.mean_ranks.to_dict() == {a: float(i + 1) for i, a in enumerate(ALGORITHMS)}
    # no ties: chi2 = 12 N / (k (k + 1)) (sum j^2 - k (k + 1)^2 / 4) = N (k - 1) = 450
    assert test.friedman_statistic == pytest.approx(90 * 5)
    rmse = algorithm_rank_test(results, metric="rmse")
    pd.testing.assert_series_equal(rmse.mean_ranks, test.mean_ranks)
    within = block_scores(results, cells="within")
    assert len(within) == len(PARTICIPANTS) * len(TASKS)


def test_the_summary_record_holds_the_test_or_nothing():
    results = results_table()
    record = rank_test_record(results)
    assert record is not None
    assert record["blocks"] == 90 and record["friedman_chi2"] == pytest.approx(450.0)
    assert list(record["mean_ranks"]) == list(ALGORITHMS) and record["cliques"] == []
    assert record["critical_difference"] == pytest.approx(2.850 * math.sqrt(42 / 540), abs=1e-3)
    assert rank_test_record(results[results["algorithm"].isin(["knn", "svr"])]) is None
    one_task = results[(results["home_task"] == "H") & (results["test_task"] == "H")]
    assert rank_test_record(one_task) is None
