"""Are the algorithms' differences more than chance? Friedman and Nemenyi over ranks.

Following Demsar (2006, *Statistical comparisons of classifiers over multiple data sets*,
JMLR 7), every *block* (one participant's cell of a task pair: home task, test task)
ranks the algorithms by their fold-mean score, 1 for the best, ties sharing the mean of
their ranks. The Friedman test asks whether the mean ranks differ more than they would
if every algorithm were as good as every other (scipy's ``friedmanchisquare``, with its
correction for ties); beside its chi-square stands the Iman-Davenport F, which Demsar
recommends as less conservative. The Nemenyi post-hoc test calls two algorithms different
when their mean ranks differ by at least the critical difference
``CD = q_alpha * sqrt(k (k + 1) / (6 N))`` (k algorithms, N blocks), with ``q_alpha`` the
studentized range quantile for k groups and infinite degrees of freedom divided by
sqrt(2) (2.569 for k = 4 at alpha 0.05, Demsar's Table 5a).

The blocks of one participant are not independent (the same recordings and fold models
appear in several cells), so the test is read as a description of how consistent the
ranking is over the cells of this study, not as a population claim; the bootstrap of
``exogen.analysis.uncertainty`` gives the participant-level uncertainty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pandas as pd

from exogen.analysis.matrices import algorithms, cell_means
from exogen.errors import DataError
from exogen.results import unseen_rows

#: which cells of the transfer matrices are blocks
Cells = Literal["cross", "within", "all"]
BLOCK_KEYS = ["participant", "home_task", "test_task"]


@dataclass(frozen=True)
class RankTest:
    """The ranks, the Friedman test and the Nemenyi critical difference of one table."""

    ranks: pd.DataFrame  # blocks (rows) x algorithms: 1 = best
    mean_ranks: pd.Series  # algorithm -> mean rank, best (lowest) first
    dropped_blocks: int  # blocks left out because an algorithm had no score there
    friedman_statistic: float
    friedman_p: float
    iman_davenport_statistic: float
    iman_davenport_p: float
    alpha: float
    q_alpha: float
    critical_difference: float

    @property
    def blocks(self) -> int:
        return len(self.ranks)

    def differ(self, first: str, second: str) -> bool:
        """Whether the Nemenyi test calls the two algorithms different."""
        gap = abs(self.mean_ranks[first] - self.mean_ranks[second])
        return bool(gap >= self.critical_difference)

    def cliques(self) -> list[tuple[str, ...]]:
        """The maximal runs of algorithms (in mean-rank order) no two of which differ:
        the bars of a critical-difference diagram. An algorithm that differs from every
        other is in no clique."""
        names = list(self.mean_ranks.index)
        values = self.mean_ranks.to_numpy(float)
        runs: list[tuple[str, ...]] = []
        for start in range(len(names)):
            end = start
            while end + 1 < len(names) and values[end + 1] - values[start] < (
                self.critical_difference
            ):
                end += 1
            run = tuple(names[start : end + 1])
            if len(run) > 1 and not (runs and set(run) <= set(runs[-1])):
                runs.append(run)
        return runs


def nemenyi_q(k: int, alpha: float = 0.05) -> float:
    """q_alpha of the Nemenyi test for ``k`` algorithms (studentized range / sqrt 2)."""
    from scipy import stats  # scipy.stats takes a second to import; a rerun needs none

    return float(stats.studentized_range.ppf(1 - alpha, k, np.inf) / math.sqrt(2))


def critical_difference(k: int, blocks: int, alpha: float = 0.05) -> float:
    """The smallest difference of mean ranks the Nemenyi test calls significant."""
    return nemenyi_q(k, alpha) * math.sqrt(k * (k + 1) / (6 * blocks))


def friedman_nemenyi(
    scores: pd.DataFrame, alpha: float = 0.05, higher_is_better: bool = True
) -> RankTest:
    """The rank test of a blocks (rows) x algorithms (columns) score table; a block
    with a missing score is left out (and counted)."""
    complete = scores.dropna()
    k, n = complete.shape[1], len(complete)
    if k < 3 or n < 2:
        raise DataError(
            f"the Friedman test needs at least 3 algorithms and 2 complete blocks; got {k} "
            f"algorithm(s) and {n} block(s) with a score for every algorithm",
            file="results table",
            column="algorithm" if k < 3 else "value",
        )
    from scipy import stats  # scipy.stats takes a second to import; a rerun needs none

    signed = -complete.to_numpy(float) if higher_is_better else complete.to_numpy(float)
    ranks = pd.DataFrame(
        stats.rankdata(signed, axis=1), index=complete.index, columns=complete.columns
    )
    chi2, p = stats.friedmanchisquare(*signed.T)
    denominator = n * (k - 1) - chi2
    f = (n - 1) * chi2 / denominator if denominator > 0 else math.inf
    f_p = float(stats.f.sf(f, k - 1, (k - 1) * (n - 1))) if math.isfinite(f) else 0.0
    return RankTest(
        ranks=ranks,
        mean_ranks=ranks.mean().sort_values(kind="stable"),
        dropped_blocks=len(scores) - n,
        friedman_statistic=float(chi2),
        friedman_p=float(p),
        iman_davenport_statistic=float(f),
        iman_davenport_p=f_p,
        alpha=alpha,
        q_alpha=nemenyi_q(k, alpha),
        critical_difference=critical_difference(k, n, alpha),
    )


def block_scores(results: pd.DataFrame, metric: str = "r2", cells: Cells = "cross") -> pd.DataFrame:
    """(participant, home task, test task) blocks x algorithms (paper order): the fold
    mean of ``metric`` in the one-task training sets' cells (``matrices.cell_means``);
    ``cells`` keeps the cross-task (unseen), the within-task (seen) or every cell."""
    table = cell_means(results, metric)
    diagonal = ~unseen_rows(table)
    keep = {"cross": ~diagonal, "within": diagonal, "all": diagonal | ~diagonal}[cells]
    wide = table[keep].pivot_table(index=BLOCK_KEYS, columns="algorithm", values="value")
    return wide.reindex(columns=[a for a in algorithms(results) if a in wide.columns])


def algorithm_rank_test(
    results: pd.DataFrame,
    metric: str = "r2",
    cells: Cells = "cross",
    alpha: float = 0.05,
) -> RankTest:
    """Friedman and Nemenyi over the algorithms' ranks in the study's cells (R^2 and
    skills: higher is better; RMSE and MAE: lower)."""
    lower_is_better = metric in ("rmse", "mae", "fit_seconds", "predict_seconds")
    return friedman_nemenyi(
        block_scores(results, metric, cells), alpha, higher_is_better=not lower_is_better
    )


def rank_test_record(
    results: pd.DataFrame, metric: str = "r2", cells: Cells = "cross", alpha: float = 0.05
) -> dict[str, Any] | None:
    """The rank test as plain values (for ``summary.json``); None when the table has
    fewer than 3 algorithms or 2 blocks with a score for every algorithm (or no row: a
    study whose training sets all pool tasks or participants has no transfer matrix)."""
    if results.empty:
        return None
    scores = block_scores(results, metric, cells)
    if scores.shape[1] < 3 or len(scores.dropna()) < 2:
        return None
    test = algorithm_rank_test(results, metric, cells, alpha)
    return {
        "metric": metric,
        "cells": cells,
        "blocks": test.blocks,
        "dropped_blocks": test.dropped_blocks,
        "mean_ranks": {name: float(rank) for name, rank in test.mean_ranks.items()},
        "friedman_chi2": test.friedman_statistic,
        "friedman_p": test.friedman_p,
        "iman_davenport_f": test.iman_davenport_statistic,
        "iman_davenport_p": test.iman_davenport_p,
        "alpha": test.alpha,
        "critical_difference": test.critical_difference,
        "cliques": [list(clique) for clique in test.cliques()],
    }
