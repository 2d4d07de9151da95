"""The paper's numbers and the side-by-side comparison with ours."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from exogen.analysis.comparison import (
    compare_algorithm_scores,
    compare_fit_times,
    compare_stated_g,
    compare_task_order,
    ordering,
    rank_agreement,
)
from exogen.analysis.published import (
    ALGORITHM_SCORES,
    FIT_SECONDS,
    TASK_ORDER,
    paper_name,
)
from exogen.analysis.scores import algorithm_scores, task_generalizability, task_ranking, timings
from tests.analysis.synthetic_study import results_table


def test_published_values_are_the_papers() -> None:
    assert ALGORITHM_SCORES.values == {
        "XGBoost": 84.93,
        "GPR": 82.31,
        "KNN": 76.79,
        "LWPR": 69.31,
        "SVR": 63.31,
        "MLP": 55.65,
    }
    assert TASK_ORDER == ("H", "RL", "E", "P", "V", "LR")
    assert FIT_SECONDS.values["LWPR"] == 0.003 and FIT_SECONDS.values["GPR"] == 0.243
    assert "UR 2024" in ALGORITHM_SCORES.source


def test_paper_name_ignores_case() -> None:
    assert paper_name("xgboost") == "XGBoost"
    assert paper_name("GPR") == "GPR"
    assert paper_name("ridge") is None


def test_kendall_identical_reversed_and_too_few() -> None:
    a = pd.Series([3.0, 2.0, 1.0, 0.5], index=list("abcd"))
    assert rank_agreement(a, a).tau == pytest.approx(1.0)
    assert rank_agreement(a, -a).tau == pytest.approx(-1.0)
    swapped = pd.Series([2.0, 3.0, 1.0, 0.5], index=list("abcd"))
    assert rank_agreement(a, swapped).tau == pytest.approx(4 / 6)  # 5 concordant, 1 discordant
    few = rank_agreement(a, pd.Series([1.0], index=["a"]))
    assert few.items == 1 and math.isnan(few.tau)
    assert "not computable" in few.describe()


def scores_frame(values: dict[str, float]) -> pd.DataFrame:
    return pd.DataFrame({"algorithm": list(values), "score": list(values.values())})


def test_identical_scores_agree_and_say_so() -> None:
    ours = {name.lower(): v for name, v in ALGORITHM_SCORES.values.items()}
    comparison = compare_algorithm_scores(scores_frame(ours))
    assert comparison.agreement.tau == pytest.approx(1.0)
    assert (comparison.table["difference"] == 0).all()
    assert "XGBoost: ours 84.93%, paper 84.93%, difference +0.00 points (rank 1 vs 1)." in (
        comparison.statements
    )


def test_a_disagreement_is_stated_with_its_size() -> None:
    ours = {"xgboost": 40.0, "gpr": 82.31, "knn": 76.79, "svr": 63.31, "mlp": 55.65}
    comparison = compare_algorithm_scores(scores_frame(ours))
    text = " ".join(comparison.statements)
    assert "XGBoost: ours 40.00%, paper 84.93%, difference -44.93 points (rank 5 vs 1)." in text
    assert "Best algorithm: ours GPR, paper XGBoost (differs from the paper)." in text
    assert "Algorithm order: ours GPR > KNN > SVR > MLP > XGBoost; paper XGBoost > GPR" in text
    assert "Not in our results (no comparison possible): LWPR." in text
    assert comparison.agreement.items == 5
    assert comparison.agreement.tau < 1.0
    row = comparison.table.set_index("algorithm").loc["LWPR"]
    assert pd.isna(row["ours"]) and row["paper"] == 69.31


def test_comparisons_on_the_synthetic_study() -> None:
    results = results_table()
    g = task_generalizability(results)
    order = compare_task_order(task_ranking(g))
    # ours: H, V, LR, RL, E, P; the paper's H, RL, E, P, V, LR
    assert order.statements[0] == (
        "Task order: ours H > V > LR > RL > E > P; paper H > RL > E > P > V > LR."
    )
    assert order.table.set_index("task").loc["V", "our_rank"] == 2
    assert order.agreement.items == 6
    times = compare_fit_times(timings(results))
    assert times.table.set_index("algorithm").loc["KNN", "ratio"] == pytest.approx(0.02 / 0.034)
    stated = compare_stated_g(g)
    assert stated.table["ours"].tolist() == [0.0, 0.0]
    assert "G(P) for SVR: ours 0.00%, paper 16.11%, difference -16.11 points." in stated.statements
    scores = compare_algorithm_scores(algorithm_scores(results))
    assert scores.agreement.items == 6


def test_ordering_shows_ties() -> None:
    assert ordering(["a", "b", "c", "d"], [1, 1, 3, 4]) == "a = b > c > d"


def test_all_tied_task_ranking_is_said_not_ranked() -> None:
    tied = pd.DataFrame({"task": list(TASK_ORDER), "mean_G": 0.0, "rank": 1})
    order = compare_task_order(tied)
    assert order.statements[0] == (
        "Task order: ours H = RL = E = P = V = LR; paper H > RL > E > P > V > LR."
    )
    assert (
        order.statements[1] == "Most generalizable task: ours H = RL = E = P = V = LR (tied), "
        "paper H."
    )
    assert "not computable (one ranking has all 6 items tied)" in order.statements[2]
