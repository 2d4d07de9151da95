"""The findings sentences, on the synthetic study of known answers (tests.analysis.
synthetic_study: off-diagonal R^2 90 - 8a - 2i, diagonal 95, one GPR cell at -150) and on
hand-made tables: each sentence states the numbers worked out here by hand, follows a
doctored table, and is absent when its part of the study is."""

from __future__ import annotations

import pandas as pd
import pytest

from exogen.analysis.comparison import compare_algorithm_scores
from exogen.analysis.findings import (
    below_zero_finding,
    cross_task_finding,
    headline_table,
    paper_finding,
    percent,
    reaching,
    sensitivity_finding,
    significance_finding,
    skill_finding,
    threshold_finding,
    within_task_finding,
)
from exogen.analysis.matrices import algorithms, transfer_matrix
from exogen.analysis.scores import (
    algorithm_scores,
    headline_scores,
    task_generalizability,
    task_ranking,
)
from tests.analysis.synthetic_study import results_table


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return results_table()


def doctored(results: pd.DataFrame, algorithm: str, points: float, diagonal: bool) -> pd.DataFrame:
    """``results`` with ``points`` added to the R^2 rows of one algorithm's diagonal
    (``diagonal``) or off-diagonal cells."""
    rows = (results["algorithm"] == algorithm) & (results["metric"] == "r2")
    rows &= (results["home_task"] == results["test_task"]) == diagonal
    changed = results.copy()
    changed.loc[rows, "value"] += points
    return changed


def test_best_across_tasks_and_a_doctored_table_flips_it(results):
    # LWPR: 90 - 2i over i = 0..5, each home 5 times: mean 85
    assert cross_task_finding(headline_scores(results)) == (
        "Across tasks (a model tested on the tasks it never saw), the best algorithm is LWPR "
        "with a score of 85.00% (mean R² of its 30 task transfers); 0 of 6 algorithms score "
        "below zero."
    )
    # GPR: (90 - 40 - 5) - (48 + 150) / 30 = 38.4; +50 points: 88.4, above LWPR's 85
    flipped = cross_task_finding(headline_scores(doctored(results, "gpr", 50.0, False)))
    assert "the best algorithm is GPR with a score of 88.40%" in flipped


def test_every_algorithm_below_zero_is_said(results):
    sunk = results.copy()
    off = (sunk["metric"] == "r2") & (sunk["home_task"] != sunk["test_task"])
    sunk.loc[off, "value"] -= 200.0
    text = cross_task_finding(headline_scores(sunk))
    assert "the best algorithm is LWPR with a score of -115.00%" in text
    assert text.endswith(
        "6 of 6 algorithms score below zero, every one worse than predicting each test task's mean."
    )


def test_best_within_task_names_ties_and_follows_the_table(results):
    tied = within_task_finding(headline_scores(results))
    assert "the best algorithm is LWPR, KNN, SVR, XGBoost, MLP and GPR at 95.00% R²" in tied
    # KNN's diagonal +3: 98; its cross-task score stays 90 - 8 - 5 = 77, 21 points below
    text = within_task_finding(headline_scores(doctored(results, "knn", 3.0, True)))
    assert text == (
        "Within the task a model was trained on (held-out folds), the best algorithm is KNN "
        "at 98.00% R² (all algorithms from 95.00% to 98.00%), 21.00 points above its own "
        "cross-task score."
    )


def test_comparison_with_the_published_scores(results):
    comparison = compare_algorithm_scores(algorithm_scores(results))
    # ours 85, 77, 69, 61, 53, 38.4 against 69.31, 76.79, 63.31, 84.93, 55.65, 82.31
    assert paper_finding(comparison) == (
        "Against the published scores, ours are lower for 3 of the 6 algorithms both contain "
        "(from -43.91 to +15.69 points); the paper's best, XGBoost at 84.93%, scores 61.00% "
        "here (rank 4 of 6); ranking agreement: "
        f"{comparison.agreement.describe()}."
    )
    none = compare_algorithm_scores(algorithm_scores(results.replace({"algorithm": {"knn": "x"}})))
    assert "lower for 3 of the 5 algorithms" in paper_finding(none)


def test_threshold_counts_and_the_most_generalizable_task(results):
    matrices = {a: transfer_matrix(results, a) for a in algorithms(results)}
    ranking = task_ranking(task_generalizability(results, 80.0))
    # off-diagonal >= 80: LWPR all 30 (90 - 2i >= 80), KNN homes H, V (82, 80): 10
    # G(H) = (LWPR 90 + KNN 82) / 6 algorithms = 28.67
    assert threshold_finding(matrices, ranking, 80.0) == (
        "At the 80% threshold, 40 of 180 task transfers (every algorithm and task pair, "
        "averaged over participants) reach it, against 36 of 36 held-out scores on the "
        "training task; most often for LWPR (30); the most generalizable task to train on "
        "is H (mean G 28.67%; the paper's is H)."
    )
    text = threshold_finding(matrices, task_ranking(task_generalizability(results, 96.0)), 96.0)
    assert "0 of 180 task transfers" in text and "against 0 of 36 held-out" in text
    assert text.endswith(
        "; no task's transfers reach it, so every task's generalizability G (over the "
        "transfers that reach the threshold) is 0 and none is the most generalizable (the "
        "paper's is H)."
    )


def test_sensitivity_verdict_and_none_without_variants():
    variants = pd.DataFrame(
        {
            "variant": ["default", "shuffled", "all"],
            "default": [True, False, False],
            "algorithms": [6, 6, 6],
            "below_zero": [6, 2, 4],
            "best_algorithm": ["gpr", "knn", "svr"],
            "best_cross_task_r2": [-4.0, 12.5, 3.0],
            "mean_abs_difference": [90.0, 40.0, 60.0],
            "kendall_tau": [0.1, 0.2, 0.3],
        }
    )
    assert sensitivity_finding(variants) == (
        "Over the 3 variants of the evaluation choices the paper leaves open, most algorithms "
        "score below zero across tasks in 2; the best cross-task score of any variant is "
        "12.50% (KNN, shuffled); the closest to the published scores is shuffled, 40.00 "
        "points from them on average."
    )
    assert sensitivity_finding(variants.iloc[0:0]) is None


def skill_rows(records: list[tuple]) -> pd.DataFrame:
    columns = ["algorithm", "prediction", "horizon", "reference", "cross_median"]
    table = pd.DataFrame.from_records(records, columns=[*columns, "cross_positive_share"])
    return table.assign(cross_cells=90)


def test_skill_verdict_per_reference_and_none_without_learned_rows():
    table = skill_rows(
        [
            ("knn", "direct", 1, "same_step", 0.10, 0.6),
            ("knn", "direct", 5, "same_step", -0.30, 0.2),
            ("ridge", "rollout", 5, "same_step", -0.05, 0.4),
            ("knn", "direct", 1, "zero_delta", 0.50, 0.9),
            ("knn", "direct", 5, "zero_delta", 0.20, 0.7),
            ("same_step", "direct", 1, "zero_delta", 0.90, 1.0),  # a reference: not learned
        ]
    )
    assert skill_finding(table) == (
        "Across tasks, a learned model beats on most cells constant velocity (same_step) at "
        "50 ms (of 50 and 250 ms) and persistence (zero_delta) at every tested horizon; its "
        "best median cross-task skill against constant velocity (same_step) is +0.10 (KNN, "
        "50 ms ahead, direct)."
    )
    lost = table.assign(cross_positive_share=0.1)
    assert "constant velocity (same_step) at no tested horizon" in skill_finding(lost)
    assert skill_finding(table[table["algorithm"] == "same_step"]) is None


def test_headline_table_and_bounded_percentages(results):
    table = headline_table(
        headline_scores(results), compare_algorithm_scores(algorithm_scores(results))
    )
    assert list(table["algorithm"]) == ["LWPR", "KNN", "SVR", "XGBoost", "MLP", "GPR"]
    assert table.loc[0, ["within_task_r2", "cross_task_r2", "paper"]].tolist() == pytest.approx(
        [95.0, 85.0, 69.31]
    )
    assert table.loc[5, "difference"] == pytest.approx(38.4 - 82.31)
    assert percent(-1000.0) == "-1000.00" and percent(-1000.01) == "-1,000"
    assert percent(-91057.46, True) == "-91,057" and percent(-1.5e7) == "-15,000,000"
    assert percent(12.345, sign=True) == "+12.35"


def test_reaching_counts_per_algorithm_and_skips_missing_cells():
    matrix = pd.DataFrame(
        [[95.0, 80.0, 79.9], [81.0, 70.0, float("nan")], [10.0, 90.0, 85.0]],
        index=list("ABC"),
        columns=list("ABC"),
    )
    counts = reaching({"knn": matrix}, 80.0).iloc[0]
    # off-diagonal 80.0, 79.9, 81.0, (NaN), 10.0, 90.0: three of five at or above 80
    assert counts.tolist() == ["knn", 3, 5, 2, 3]


def _rank_test(p: float, cliques: list[list[str]]) -> dict:
    return {
        "metric": "r2",
        "cells": "cross",
        "blocks": 90,
        "mean_ranks": {"gpr": 2.21, "xgboost": 2.76, "svr": 3.16},
        "friedman_p": p,
        "alpha": 0.05,
        "critical_difference": 0.79,
        "cliques": cliques,
    }


def test_significance_finding_names_who_the_best_ranked_cannot_be_told_from():
    sentence = significance_finding(_rank_test(1e-9, [["gpr", "xgboost"], ["xgboost", "svr"]]))
    assert "the best-ranked, GPR (mean rank 2.21)" in sentence
    assert "not told apart from XGBoost by Nemenyi" in sentence and "SVR" not in sentence
    alone = significance_finding(_rank_test(1e-9, [["xgboost", "svr"]]))
    assert "significantly ahead of every other algorithm" in alone


def test_significance_finding_says_when_no_ordering_is_significant():
    sentence = significance_finding(_rank_test(0.2, []))
    assert "does not reject equal ranks" in sentence and "p = 0.2" in sentence
    assert significance_finding(None) is None


def test_algorithms_below_zero_on_their_own_task_are_named():
    headline = pd.DataFrame(
        {
            "algorithm": ["mlp", "knn", "same_step", "lwpr"],
            "within_task_r2": [-348.67, 17.4, -5.0, -2.5],
            "cross_task_r2": [-91057.0, -158.6, 91.8, -14.5],
        }
    )
    assert below_zero_finding(headline) == (
        "MLP (-348.67%) and LWPR (-2.50%) score below zero R² even on held-out folds of their "
        "own task: worse than the mean of each held-out stretch, a failure to fit, not to "
        "transfer (docs/protocol.md section 10 says why the MLP's settings do this and which "
        "weight decay avoids it)."
    )  # same_step learns nothing: not named
    assert below_zero_finding(headline[headline["algorithm"] == "knn"]) is None
