"""Generalizability graphs (the paper's Fig. 4): tasks as nodes, home -> test edges.

An edge ``home -> dest`` carries ``weight``, the R^2 (percent) of the models trained on
``home`` when tested on ``dest``; a node carries ``held_out``, its own cross-validated
R^2 (the matrix diagonal), which is not an edge. A cell the study has not produced is no
edge at all, so scores over edges never count it as zero. The graphs are of the
one-task training sets only: a pooled set is not a node.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pandas as pd

from exogen.analysis.matrices import participants, transfer_matrices, transfer_matrix
from exogen.results import one_task_rows

if TYPE_CHECKING:  # networkx is imported by what draws or scores graphs, not by a study
    import networkx as nx

WEIGHT = "weight"
HELD_OUT = "held_out"


def graph_from_matrix(matrix: pd.DataFrame, algorithm: str | None = None) -> nx.DiGraph:
    """A DiGraph from a home x test matrix (rows home tasks, columns test tasks)."""
    import networkx as nx

    graph = nx.DiGraph(algorithm=algorithm)
    for home in matrix.index:
        diagonal = matrix.loc[home, home] if home in matrix.columns else math.nan
        graph.add_node(home, **{HELD_OUT: float(diagonal)})
    for home in matrix.index:
        for dest in matrix.columns:
            value = matrix.loc[home, dest]
            if home != dest and pd.notna(value):
                graph.add_edge(home, dest, **{WEIGHT: float(value)})
    return graph


def matrix_from_graph(graph: nx.DiGraph) -> pd.DataFrame:
    """The home x test matrix of a graph, diagonal from ``held_out`` (inverse of the above)."""
    nodes = list(graph.nodes)
    matrix = pd.DataFrame(math.nan, index=nodes, columns=nodes, dtype="float64")
    for node, held_out in graph.nodes(data=HELD_OUT):
        matrix.loc[node, node] = held_out
    for home, dest, weight in graph.edges(data=WEIGHT):
        matrix.loc[home, dest] = weight
    return matrix.rename_axis(index="home_task", columns="test_task")


def generalizability_graph(
    results: pd.DataFrame, algorithm: str, participant: int | None = None
) -> nx.DiGraph:
    """One algorithm's graph: participant-averaged R^2, or one participant's."""
    matrix = transfer_matrix(results, algorithm, "r2", participant)
    return _participant_graph(matrix, algorithm, participant)


def _participant_graph(matrix: pd.DataFrame, algorithm: str, participant: int | None):
    graph = graph_from_matrix(matrix, algorithm)
    graph.graph["participant"] = participant
    return graph


def generalizability_graphs(
    results: pd.DataFrame, participant: int | None = None
) -> dict[str, nx.DiGraph]:
    """Every algorithm's graph, in the paper's order of algorithms: of the one-task
    training sets, the nodes being tasks (``exogen.analysis.matrices``)."""
    matrices = transfer_matrices(one_task_rows(results), "r2", participant)
    return {a: _participant_graph(m, a, participant) for a, m in matrices.items()}


def participant_graphs(results: pd.DataFrame, algorithm: str) -> dict[int, nx.DiGraph]:
    """One algorithm's graph for each participant separately."""
    return {p: generalizability_graph(results, algorithm, p) for p in participants(results)}
