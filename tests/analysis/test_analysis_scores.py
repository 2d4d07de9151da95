"""Scores, ranks, node means, the threshold analysis and timings, against hand-computed values."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.graphs import graph_from_matrix
from exogen.analysis.scores import (
    algorithm_score,
    algorithm_scores,
    node_means,
    participant_scores,
    scores_of_graphs,
    task_generalizability,
    task_ranking,
    threshold_generalizability,
    timings,
)
from tests.analysis.synthetic_study import (
    ALGORITHMS,
    FIT_SECONDS,
    FOLD_OFFSET,
    TASKS,
    results_table,
)


def matrix(rows: list[list[float]], names: list[str]) -> pd.DataFrame:
    return pd.DataFrame(rows, index=names, columns=names, dtype=float)


SIX = ["H", "V", "LR", "RL", "E", "P"]


def svr_like() -> pd.DataFrame:
    """Only P reaches the threshold, with one edge of 80.55 (the paper's SVR: 16.11)."""
    rows = [[95.0 if i == j else 60.0 for j in range(6)] for i in range(6)]
    rows[5] = [80.55, 79.9, 50.0, -20.0, 10.0, 95.0]
    return matrix(rows, SIX)


def test_one_edge_at_80_55_and_four_below_gives_16_11() -> None:
    g = threshold_generalizability(graph_from_matrix(svr_like()))
    assert g["P"] == pytest.approx(16.11)
    assert (g.drop("P") == 0.0).all()


def test_edge_exactly_at_the_threshold_counts_and_threshold_is_configurable() -> None:
    m = matrix([[99, 80, 70], [80, 99, 79.99], [10, 20, 99]], ["H", "V", "E"])
    graph = graph_from_matrix(m)
    assert threshold_generalizability(graph)["H"] == pytest.approx(80 / 2)
    assert threshold_generalizability(graph)["V"] == pytest.approx(80 / 2)
    assert threshold_generalizability(graph, threshold=60)["H"] == pytest.approx(150 / 2)
    assert threshold_generalizability(graph, threshold=0)["E"] == pytest.approx(15)


def test_all_edges_above_threshold_give_their_mean() -> None:
    rows = [[99.0, 85.0, 86.0, 87.0, 88.0, 88.5]] + [[50.0] * 6 for _ in range(5)]
    g = threshold_generalizability(graph_from_matrix(matrix(rows, SIX)))
    assert g["H"] == pytest.approx((85 + 86 + 87 + 88 + 88.5) / 5)


def test_algorithm_score_is_the_mean_of_off_diagonal_edges() -> None:
    m = matrix([[100, 10, 20], [30, -1000, 40], [50, 60, 100]], ["H", "V", "E"])
    assert algorithm_score(graph_from_matrix(m)) == pytest.approx(35.0)


def test_ranks_and_ties() -> None:
    names = ["H", "V"]
    graphs = {
        "a": graph_from_matrix(matrix([[0, 50], [70, 0]], names)),  # 60
        "b": graph_from_matrix(matrix([[0, 80], [40, 0]], names)),  # 60 (tie with a)
        "c": graph_from_matrix(matrix([[0, 90], [90, 0]], names)),  # 90
        "d": graph_from_matrix(matrix([[0, -10], [10, 0]], names)),  # 0
    }
    table = scores_of_graphs(graphs)
    assert table["algorithm"].tolist() == ["c", "a", "b", "d"]
    assert table["score"].tolist() == pytest.approx([90, 60, 60, 0])
    assert table["rank"].tolist() == [1, 2, 2, 4]


def test_node_means_out_and_in() -> None:
    m = matrix([[0, 10, 20], [30, 0, 40], [50, 60, 0]], ["H", "V", "E"])
    means = node_means(graph_from_matrix(m)).set_index("task")
    assert means.loc["H"].tolist() == pytest.approx([15, 40])
    assert means.loc["V"].tolist() == pytest.approx([35, 35])
    assert means.loc["E"].tolist() == pytest.approx([55, 30])


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return results_table()


def test_scores_of_the_synthetic_study(results: pd.DataFrame) -> None:
    table = algorithm_scores(results).set_index("algorithm")
    for a, name in enumerate(ALGORITHMS[:-1]):
        # rows 90 - 8a - 2i, i = 0..5: mean 90 - 8a - 5
        assert table.loc[name, "score"] == pytest.approx(85 - 8 * a)
    # gpr: its V -> LR cell is -150 instead of 90 - 40 - 2 = 48
    assert table.loc["gpr", "score"] == pytest.approx(45 + (-150 - 48) / 30)
    assert table["rank"].tolist() == [1, 2, 3, 4, 5, 6]
    assert table.index.tolist() == list(ALGORITHMS)
    by_person = participant_scores(results)
    assert by_person.loc["knn"].tolist() == pytest.approx([77 - 3, 77, 77 + 3])


def test_threshold_table_and_task_ranking(results: pd.DataFrame) -> None:
    g = task_generalizability(results)
    assert g.index.tolist() == list(ALGORITHMS)
    assert g.columns.tolist() == list(TASKS)
    # lwpr rows are 90, 88, ..., 80: all five edges at or above 80
    assert g.loc["lwpr"].tolist() == pytest.approx([90, 88, 86, 84, 82, 80])
    # knn rows are 82, 80, 78, ...: only H and V reach the threshold
    assert g.loc["knn"].tolist() == pytest.approx([82, 80, 0, 0, 0, 0])
    assert (g.loc[["svr", "xgboost", "mlp", "gpr"]] == 0).all().all()
    ranking = task_ranking(g)
    assert ranking["task"].tolist() == list(TASKS)
    assert ranking["mean_G"].tolist() == pytest.approx(
        [172 / 6, 168 / 6, 86 / 6, 84 / 6, 82 / 6, 80 / 6]
    )
    assert ranking["rank"].tolist() == [1, 2, 3, 4, 5, 6]


def test_task_ranking_ties_share_a_rank() -> None:
    g = pd.DataFrame({"H": [10.0, 20.0], "V": [20.0, 10.0], "E": [0.0, 0.0]})
    ranking = task_ranking(g)
    assert ranking["rank"].tolist() == [1, 1, 3]
    assert ranking["task"].tolist()[-1] == "E"


def test_fit_times_mean_and_spread(results: pd.DataFrame) -> None:
    table = timings(results).set_index("algorithm")
    offsets = np.tile(FOLD_OFFSET, 3 * 6)
    for name, seconds in FIT_SECONDS.items():
        assert table.loc[name, "fits"] == 3 * 6 * 5
        assert table.loc[name, "mean"] == pytest.approx(seconds)
        assert table.loc[name, "std"] == pytest.approx(seconds * 0.1 * np.std(offsets, ddof=1))
        assert table.loc[name, "min"] == pytest.approx(seconds * 0.8)
        assert table.loc[name, "max"] == pytest.approx(seconds * 1.2)


def test_fit_time_repeated_on_every_test_task_counts_once(results: pd.DataFrame) -> None:
    fits = results[results["metric"] == "fit_seconds"]
    repeated = pd.concat([fits.assign(test_task=t) for t in TASKS], ignore_index=True)
    table = timings(repeated).set_index("algorithm")
    assert table.loc["mlp", "fits"] == 90
    assert table.loc["mlp", "mean"] == pytest.approx(FIT_SECONDS["mlp"])
