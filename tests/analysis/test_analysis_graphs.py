"""Transfer matrices and graphs from the tidy results table: known matrices come back."""

from __future__ import annotations

import pandas as pd
import pytest

from exogen.analysis.graphs import (
    HELD_OUT,
    WEIGHT,
    generalizability_graph,
    generalizability_graphs,
    graph_from_matrix,
    matrix_from_graph,
    participant_graphs,
)
from exogen.analysis.matrices import algorithms, tasks, transfer_matrix
from exogen.errors import DataError
from tests.analysis.synthetic_study import (
    ALGORITHMS,
    PARTICIPANT_OFFSET,
    TASKS,
    known_matrix,
    results_table,
)


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return results_table()


def test_matrix_is_mean_over_folds_then_participants(results: pd.DataFrame) -> None:
    for algorithm in ALGORITHMS:
        matrix = transfer_matrix(results, algorithm)
        pd.testing.assert_frame_equal(
            matrix, known_matrix(algorithm), check_names=False, check_dtype=False
        )


def test_participant_matrix_keeps_the_participant_offset(results: pd.DataFrame) -> None:
    matrix = transfer_matrix(results, "knn", participant=3)
    expected = known_matrix("knn") + PARTICIPANT_OFFSET[3]
    pd.testing.assert_frame_equal(matrix, expected, check_names=False, check_dtype=False)


def test_participants_are_weighted_equally_even_with_unequal_folds(
    results: pd.DataFrame,
) -> None:
    # drop four of participant 1's five folds for one cell: fold 4 has offset +2, so the
    # participant-1 cell becomes 82 - 3 + 2 = 81, and the average over participants
    # (81 + 82 + 85) / 3 = 82.667, not a pooled mean over 11 fold rows
    cell = (
        (results["participant"] == 1)
        & (results["algorithm"] == "knn")
        & (results["home_task"] == "H")
        & (results["test_task"] == "V")
        & (results["fold"] < 4)
    )
    matrix = transfer_matrix(results[~cell], "knn")
    assert matrix.loc["H", "V"] == pytest.approx((81 + 82 + 85) / 3)


def test_orders_follow_the_paper_and_the_study(results: pd.DataFrame) -> None:
    shuffled = results.sample(frac=1.0, random_state=0)
    assert algorithms(shuffled) == list(ALGORITHMS)
    assert tasks(shuffled) == list(TASKS)


def test_unknown_algorithm_names_the_ones_present(results: pd.DataFrame) -> None:
    with pytest.raises(DataError, match="algorithms present: \\['lwpr'"):
        transfer_matrix(results, "ridge")


def test_graph_has_tasks_as_nodes_and_off_diagonal_edges(results: pd.DataFrame) -> None:
    graph = generalizability_graph(results, "gpr")
    assert sorted(graph.nodes) == sorted(TASKS)
    assert graph.number_of_edges() == 30
    assert not any(u == v for u, v in graph.edges)
    assert graph.edges["V", "LR"][WEIGHT] == -150.0
    assert graph.edges["H", "V"][WEIGHT] == pytest.approx(90 - 8 * 5)
    assert graph.nodes["E"][HELD_OUT] == 95.0


def test_graphs_per_algorithm_and_per_participant(results: pd.DataFrame) -> None:
    graphs = generalizability_graphs(results.query("algorithm != 'lwpr'"))
    assert list(graphs) == list(ALGORITHMS[1:])
    by_participant = participant_graphs(results, "svr")
    assert list(by_participant) == [1, 2, 3]
    assert by_participant[1].edges["H", "V"][WEIGHT] == pytest.approx(90 - 16 - 3)


def test_missing_cell_is_no_edge_and_round_trip() -> None:
    matrix = pd.DataFrame(
        [[90.0, 70.0, None], [60.0, 91.0, 50.0], [40.0, 30.0, 92.0]],
        index=["H", "V", "E"],
        columns=["H", "V", "E"],
    )
    graph = graph_from_matrix(matrix)
    assert graph.number_of_edges() == 5
    assert not graph.has_edge("H", "E")
    pd.testing.assert_frame_equal(matrix_from_graph(graph), matrix, check_names=False)
