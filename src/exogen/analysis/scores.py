"""What the graphs say: algorithm scores and ranks, node reach, the threshold analysis, and
fit times. Each has a graph-level function (testable on a hand-made matrix) and a
table-level one that reads the tidy results table.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from exogen.analysis.graphs import WEIGHT, generalizability_graphs
from exogen.analysis.matrices import (
    algorithms,
    participants,
    select,
    task_order,
    transfer_matrices,
)
from exogen.analysis.published import THRESHOLD
from exogen.analysis.uncertainty import (
    Resampling,
    Statistic,
    cell_bootstrap,
    participant_averaged_mean,
    participant_averaged_median,
)
from exogen.results import one_task_rows

if TYPE_CHECKING:  # graphs are built by analysis.graphs, which imports networkx for them
    import networkx as nx


def rank_descending(values: pd.Series) -> pd.Series:
    """Rank 1 for the largest value; ties share the best rank ("min"), NaN stays NaN."""
    return values.rank(ascending=False, method="min").astype("Int64")


def algorithm_score(graph: nx.DiGraph) -> float:
    """The mean weight of a graph's edges (the off-diagonal cells), NaN without edges."""
    weights = [w for _, _, w in graph.edges(data=WEIGHT)]
    return float(np.mean(weights)) if weights else math.nan


def scores_of_graphs(graphs: dict[str, nx.DiGraph]) -> pd.DataFrame:
    """Score, edge count and rank per algorithm, best first (ties keep the input order)."""
    table = pd.DataFrame(
        {
            "algorithm": list(graphs),
            "score": [algorithm_score(g) for g in graphs.values()],
            "edges": [g.number_of_edges() for g in graphs.values()],
        }
    )
    table["rank"] = rank_descending(table["score"])
    return table.sort_values("rank", kind="stable").reset_index(drop=True)


def algorithm_scores(results: pd.DataFrame, participant: int | None = None) -> pd.DataFrame:
    """Algorithm scores from the results table (participant-averaged, or one participant)."""
    return scores_of_graphs(generalizability_graphs(results, participant))


def headline_scores(results: pd.DataFrame, resampling: Resampling | None = None) -> pd.DataFrame:
    """The headline numbers of each algorithm (paper order), from the participant-averaged
    transfer matrix: ``within_task_r2`` (mean of its diagonal: held-out folds of the home
    task), ``cross_task_r2`` (mean of its off-diagonal cells, the paper's graph score),
    ``cross_task_median_r2`` (a few very negative cells can pull the mean far down),
    ``cross_task_cells`` and ``rank`` (1: best cross-task score). With ``resampling``,
    each of the three scores also has its bootstrap interval (``<score>_low``,
    ``<score>_high``; ``exogen.analysis.uncertainty``). Of the one-task training sets
    (``exogen.results.one_task_rows``): no row when every set pools tasks or
    participants (``exogen.analysis.unseen`` scores those)."""
    results = one_task_rows(results)
    records = []
    for algorithm, frame in transfer_matrices(results).items():
        matrix = frame.to_numpy(float)
        off = matrix[~np.eye(len(matrix), dtype=bool)]
        off = off[~np.isnan(off)]
        diagonal = np.diag(matrix)
        records.append(
            {
                "algorithm": algorithm,
                "within_task_r2": _mean(diagonal[~np.isnan(diagonal)]),
                "cross_task_r2": _mean(off),
                "cross_task_median_r2": float(np.median(off)) if len(off) else math.nan,
                "cross_task_cells": len(off),
            }
        )
    table = pd.DataFrame.from_records(records, columns=HEADLINE_COLUMNS[:-1])
    table["rank"] = rank_descending(table["cross_task_r2"])
    if resampling is None or table.empty:
        return table
    return table.join(headline_intervals(results, resampling), on="algorithm")


HEADLINE_COLUMNS = (
    "algorithm",
    "within_task_r2",
    "cross_task_r2",
    "cross_task_median_r2",
    "cross_task_cells",
    "rank",
)
#: each headline score with an interval, and the statistic of the cells that gives it
#: (diagonal or off-diagonal cells of the participant-averaged matrix)
HEADLINE_STATISTICS: dict[str, tuple[bool, Statistic]] = {
    "within_task_r2": (True, participant_averaged_mean),
    "cross_task_r2": (False, participant_averaged_mean),
    "cross_task_median_r2": (False, participant_averaged_median),
}


def headline_intervals(results: pd.DataFrame, resampling: Resampling) -> pd.DataFrame:
    """Per algorithm (index): ``<score>_low`` and ``<score>_high`` for each headline score,
    every algorithm on the same resamples of participants and folds (of the one-task
    training sets, whose diagonal is their seen cells)."""
    observations = select(one_task_rows(results), "r2")
    boot = cell_bootstrap(
        observations, ["algorithm", "home_task", "test_task"], ["home_task"], resampling
    )
    diagonal = (boot.cells["home_task"] == boot.cells["test_task"]).to_numpy()
    columns: dict[str, dict[str, float]] = {}
    for algorithm in algorithms(results):
        own = (boot.cells["algorithm"] == algorithm).to_numpy()
        for score, (on_diagonal, statistic) in HEADLINE_STATISTICS.items():
            interval = boot.interval(statistic, own & (diagonal == on_diagonal))
            columns.setdefault(f"{score}_low", {})[algorithm] = interval.low
            columns.setdefault(f"{score}_high", {})[algorithm] = interval.high
    return pd.DataFrame(columns).rename_axis("algorithm")


def _mean(values: np.ndarray) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def participant_scores(results: pd.DataFrame) -> pd.DataFrame:
    """Algorithm (rows) x participant (columns) scores: how much the ranking varies by person."""
    columns = {
        p: algorithm_scores(results, p).set_index("algorithm")["score"]
        for p in participants(results)
    }
    table = pd.DataFrame(columns).reindex(algorithms(one_task_rows(results)))
    return table.rename_axis(index="algorithm", columns="participant")


def node_means(graph: nx.DiGraph) -> pd.DataFrame:
    """Per task: ``out_mean`` (how far its model reaches) and ``in_mean`` (how well others
    predict it: low means hard to predict)."""
    records = []
    for node in graph.nodes:
        out_weights = [w for _, _, w in graph.out_edges(node, data=WEIGHT)]
        in_weights = [w for _, _, w in graph.in_edges(node, data=WEIGHT)]
        records.append(
            {
                "task": node,
                "out_mean": float(np.mean(out_weights)) if out_weights else math.nan,
                "in_mean": float(np.mean(in_weights)) if in_weights else math.nan,
            }
        )
    return pd.DataFrame.from_records(records, columns=["task", "out_mean", "in_mean"])


def threshold_generalizability(graph: nx.DiGraph, threshold: float = THRESHOLD) -> pd.Series:
    """G(home) = (1/(T-1)) * sum over dest != home of R2 * [R2 >= threshold], per task.

    T is the number of tasks (nodes). An edge below the threshold contributes nothing, so
    one edge at 80.55 and four below 80 give 80.55 / 5 = 16.11.
    """
    denominator = graph.number_of_nodes() - 1
    values = {}
    for node in graph.nodes:
        accepted = [w for _, _, w in graph.out_edges(node, data=WEIGHT) if w >= threshold]
        values[node] = sum(accepted) / denominator if denominator > 0 else math.nan
    return pd.Series(values, name="G", dtype="float64").rename_axis("task")


def task_generalizability(results: pd.DataFrame, threshold: float = THRESHOLD) -> pd.DataFrame:
    """G per algorithm (rows) and home task (columns), participant-averaged graphs."""
    graphs = generalizability_graphs(results)
    table = pd.DataFrame({a: threshold_generalizability(g, threshold) for a, g in graphs.items()})
    table = table.T.reindex(columns=task_order(list(table.index)))
    return table.rename_axis(index="algorithm", columns="task")


def task_ranking(generalizability: pd.DataFrame) -> pd.DataFrame:
    """The algorithm-agnostic ranking: mean of G over the algorithms, best task first."""
    mean = generalizability.mean(axis=0)
    table = pd.DataFrame({"task": mean.index, "mean_G": mean.to_numpy()})
    table["rank"] = rank_descending(table["mean_G"])
    return table.sort_values("rank", kind="stable").reset_index(drop=True)


FIT_KEYS = ["participant", "algorithm", "home_task", "fold"]


def timings(results: pd.DataFrame, metric: str = "fit_seconds") -> pd.DataFrame:
    """Seconds per fit (or prediction) and algorithm: mean and spread over every fit.

    A fit is one (participant, algorithm, home task, fold); if the table repeats a fit's
    time on several rows (one per test task), the fit counts once.
    """
    rows = select(results, metric)
    per_fit = rows.groupby(FIT_KEYS)["value"].mean().reset_index()
    table = per_fit.groupby("algorithm")["value"].agg(
        fits="count", mean="mean", std="std", median="median", min="min", max="max"
    )
    return table.reindex([a for a in algorithms(results) if a in table.index]).reset_index()
