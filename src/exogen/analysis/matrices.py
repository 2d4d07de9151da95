"""Results table -> transfer matrices (home task x test task), the input of every analysis.

A cell is the mean over the folds of one (participant, algorithm, home task, test task);
a participant-averaged matrix then gives each participant equal weight, as the paper
averages its three subjects' matrices. The paper's analyses are about one-step
predictions: every cell here is of the direct rows at the shortest horizon
(``exogen.results.headline_rows``); ``exogen.analysis.forecast`` reads the others.

A transfer matrix is defined for one-task training sets: its rows are the tasks a model
was trained on. Every cell here is of the rows of models trained on one task of the
participant scored (``exogen.results.one_task_rows``), so that a pooled set
(``V+LR+RL+E+P``) or another participant's recordings is never a row, and the diagonal
(``home_task == test_task``) is exactly the seen cells (``exogen.results.unseen_rows``);
``exogen.analysis.unseen`` reads the cells of the other training sets.
"""

from __future__ import annotations

import pandas as pd

from exogen.analysis.published import ALGORITHM_ORDER, paper_name
from exogen.data.schema import TASK_CODES
from exogen.errors import DataError
from exogen.results import ALL_OUTPUTS, TRAIN_SEPARATOR, headline_rows, one_task_rows

CELL_KEYS = ["participant", "algorithm", "home_task", "test_task"]


def _ordered(names: list[str], order: tuple[str, ...]) -> list[str]:
    """Names in a reference order first, then any others alphabetically."""
    position = {name: i for i, name in enumerate(order)}
    return sorted(names, key=lambda n: (position.get(n, len(order)), n))


def task_order(tasks: list[str] | set[str]) -> list[str]:
    """Tasks in the study's order (H, V, LR, RL, E, P), unknown codes last."""
    return _ordered(list(set(tasks)), TASK_CODES)


def algorithms(results: pd.DataFrame) -> list[str]:
    """The algorithms present in the table, in the paper's order of presentation."""
    names = sorted(results["algorithm"].unique())
    position = {name: i for i, name in enumerate(ALGORITHM_ORDER)}
    return sorted(names, key=lambda n: (position.get(paper_name(n) or "", len(position)), n))


def tasks(results: pd.DataFrame) -> list[str]:
    """Every task present as a home or a test task, or as a member of a training set
    (``H+V`` names the tasks H and V, never a task of its own), in the study's order."""
    names = set(results["home_task"].unique()) | set(results["test_task"].unique())
    return task_order({task for name in names for task in str(name).split(TRAIN_SEPARATOR)})


def has_transfer_matrices(results: pd.DataFrame) -> bool:
    """Whether the table holds R^2 cells of one-task training sets: the paper's transfer
    matrices, graphs, threshold analysis and task ranking (a study whose every training
    set pools tasks or participants has none)."""
    rows = headline_rows(one_task_rows(results))
    return bool(((rows["metric"] == "r2") & (rows["output"] == ALL_OUTPUTS)).any())


def participants(results: pd.DataFrame) -> list[int]:
    """The participants present, ascending."""
    return sorted(int(p) for p in results["participant"].unique())


def select(results: pd.DataFrame, metric: str, output: str = ALL_OUTPUTS) -> pd.DataFrame:
    """The horizon-1 direct rows of one metric and output; an error says which
    metrics/outputs exist."""
    results = headline_rows(results)
    rows = results[(results["metric"] == metric) & (results["output"] == output)]
    if rows.empty:
        raise DataError(
            f"no rows with metric {metric!r} and output {output!r}; metrics present: "
            f"{sorted(results['metric'].unique())}, outputs: {sorted(results['output'].unique())}",
            file="results table",
            column="metric",
        )
    return rows


def cell_means(
    results: pd.DataFrame, metric: str = "r2", output: str = ALL_OUTPUTS
) -> pd.DataFrame:
    """One row per (participant, algorithm, home, test) of the one-task training sets
    (the module docstring says why): the fold mean and the fold count."""
    rows = select(one_task_rows(results), metric, output)
    cells = rows.groupby(CELL_KEYS, sort=False)["value"].agg(value="mean", folds="count")
    return cells.reset_index()


def transfer_matrix(
    results: pd.DataFrame,
    algorithm: str,
    metric: str = "r2",
    participant: int | None = None,
    output: str = ALL_OUTPUTS,
) -> pd.DataFrame:
    """Home task (rows) x test task (columns) for one algorithm.

    With ``participant`` None, the mean over participants of the fold means; otherwise that
    participant's fold means. Every task of the table is a row and a column, so a missing
    cell is NaN rather than a silently smaller matrix.
    """
    cells = cell_means(results, metric, output)
    return _matrix(cells, algorithm, participant, results, metric)


def transfer_matrices(
    results: pd.DataFrame,
    metric: str = "r2",
    participant: int | None = None,
    output: str = ALL_OUTPUTS,
) -> dict[str, pd.DataFrame]:
    """``transfer_matrix`` of every algorithm of the one-task training sets, in the
    paper's order, from one pass over the table (the cells are computed once, not once
    per algorithm)."""
    names = algorithms(one_task_rows(results))
    if not names:
        return {}
    cells = cell_means(results, metric, output)
    return {name: _matrix(cells, name, participant, results, metric) for name in names}


def _matrix(
    cells: pd.DataFrame,
    algorithm: str,
    participant: int | None,
    results: pd.DataFrame,
    metric: str,
) -> pd.DataFrame:
    """One algorithm's matrix of ``cells`` (``cell_means`` of ``results``)."""
    cells = cells[cells["algorithm"] == algorithm]
    if participant is not None:
        cells = cells[cells["participant"] == participant]
    if cells.empty:
        who = "" if participant is None else f" for participant {participant}"
        raise DataError(
            f"no {metric} cells for algorithm {algorithm!r}{who}; algorithms present: "
            f"{algorithms(results)}",
            file="results table",
            column="algorithm",
        )
    matrix = cells.groupby(["home_task", "test_task"])["value"].mean().unstack("test_task")
    order = tasks(results)
    return matrix.reindex(index=order, columns=order).rename_axis(
        index="home_task", columns="test_task"
    )


def fold_counts(results: pd.DataFrame, metric: str = "r2") -> pd.DataFrame:
    """Folds per cell, for the report's coverage check (the study expects 5 everywhere)."""
    return cell_means(results, metric)[[*CELL_KEYS, "folds"]]
