"""Our numbers beside the paper's, with rank agreement and a sentence per difference.

Nothing here hides a disagreement: every published value that has a counterpart gets a
statement generated from the two numbers, and a published algorithm that our table lacks
is named as missing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd
from scipy.stats import kendalltau

from exogen.analysis.published import (
    ALGORITHM_ORDER,
    ALGORITHM_SCORES,
    FIT_SECONDS,
    STATED_G,
    TASK_ORDER,
    TASK_ORDER_SOURCE,
    paper_name,
)


@dataclass(frozen=True)
class RankAgreement:
    """Kendall's tau-b between two orderings of the items both contain."""

    tau: float
    p_value: float
    items: int

    def describe(self) -> str:
        if self.items < 2:
            return f"Kendall tau not computable ({self.items} item(s) in common)"
        if math.isnan(self.tau):
            return f"Kendall tau not computable (one ranking has all {self.items} items tied)"
        return f"Kendall tau = {self.tau:.2f} (p = {self.p_value:.3f}, {self.items} items)"


def rank_agreement(ours: pd.Series, paper: pd.Series) -> RankAgreement:
    """Tau between two value series (higher = better in both) over their common index."""
    common = [i for i in ours.index if i in paper.index and pd.notna(ours[i])]
    if len(common) < 2:
        return RankAgreement(math.nan, math.nan, len(common))
    result = kendalltau(ours[common].to_numpy(float), paper[common].to_numpy(float))
    return RankAgreement(float(result.statistic), float(result.pvalue), len(common))


@dataclass(frozen=True)
class Comparison:
    """One side-by-side table (ours, paper) and what it says."""

    title: str
    table: pd.DataFrame
    agreement: RankAgreement | None
    statements: list[str]
    source: str


def ordering(names: list[str], ranks: list[int]) -> str:
    """Names best first, ``>`` between ranks and ``=`` within a tie: ``H > V = E``."""
    text = ""
    for i, (name, rank) in enumerate(zip(names, ranks, strict=True)):
        if i:
            text += " = " if rank == ranks[i - 1] else " > "
        text += name
    return text


def _by_paper_name(frame: pd.DataFrame, column: str) -> pd.Series:
    """Our values indexed by the paper's algorithm spelling (unknown algorithms dropped)."""
    names = frame["algorithm"].map(paper_name)
    known = names.notna()
    return pd.Series(frame.loc[known, column].to_numpy(float), index=names[known].to_list())


def _missing(ours: pd.Series) -> list[str]:
    absent = [a for a in ALGORITHM_ORDER if a not in ours.index]
    if not absent:
        return []
    return [f"Not in our results (no comparison possible): {', '.join(absent)}."]


def compare_algorithm_scores(scores: pd.DataFrame) -> Comparison:
    """Our algorithm scores (``scores_of_graphs`` output) against the paper's."""
    ours = _by_paper_name(scores, "score")
    paper = pd.Series(ALGORITHM_SCORES.values)
    table = pd.DataFrame({"ours": ours, "paper": paper}).reindex(
        paper.sort_values(ascending=False).index
    )
    table["difference"] = table["ours"] - table["paper"]
    table["our_rank"] = table["ours"].rank(ascending=False, method="min").astype("Int64")
    table["paper_rank"] = table["paper"].rank(ascending=False, method="min").astype("Int64")
    agreement = rank_agreement(ours, paper)
    statements = [
        f"{name}: ours {row.ours:.2f}%, paper {row.paper:.2f}%, difference "
        f"{row.difference:+.2f} points (rank {row.our_rank} vs {row.paper_rank})."
        for name, row in table.dropna(subset=["ours"]).iterrows()
    ]
    if not ours.empty:
        ranked = table.dropna(subset=["ours"]).sort_values("our_rank", kind="stable")
        our_order = ordering(ranked.index.to_list(), ranked["our_rank"].to_list())
        paper_order = " > ".join(paper.sort_values(ascending=False).index)
        statements.append(f"Algorithm order: ours {our_order}; paper {paper_order}.")
        best_ours = ours.idxmax()
        best_paper = paper.idxmax()
        verdict = "agrees with" if best_ours == best_paper else "differs from"
        statements.append(
            f"Best algorithm: ours {best_ours}, paper {best_paper} ({verdict} the paper)."
        )
    statements.append(f"Algorithm ranking agreement: {agreement.describe()}.")
    statements += _missing(ours)
    return Comparison(
        "Algorithm scores (mean off-diagonal R², %)",
        table.rename_axis("algorithm").reset_index(),
        agreement,
        statements,
        ALGORITHM_SCORES.source,
    )


def compare_task_order(ranking: pd.DataFrame) -> Comparison:
    """Our task ranking (``task_ranking`` output) against the paper's order."""
    ours = pd.Series(ranking["mean_G"].to_numpy(float), index=ranking["task"].to_list())
    # the paper gives an order only: score it so that its first task is the largest
    paper = pd.Series(
        [len(TASK_ORDER) - i for i in range(len(TASK_ORDER))], index=list(TASK_ORDER), dtype=float
    )
    table = pd.DataFrame(
        {
            "task": list(TASK_ORDER),
            "paper_rank": range(1, len(TASK_ORDER) + 1),
        }
    )
    our_rank = ranking.set_index("task")["rank"]
    table["our_rank"] = table["task"].map(our_rank).astype("Int64")
    table["our_mean_G"] = table["task"].map(ours)
    agreement = rank_agreement(ours, paper)
    our_order = ordering(ranking["task"].to_list(), ranking["rank"].to_list())
    best = ranking.loc[ranking["rank"] == 1, "task"].to_list()
    statements = [
        f"Task order: ours {our_order}; paper {' > '.join(TASK_ORDER)}.",
        f"Most generalizable task: ours {' = '.join(best) or 'none'}"
        f"{' (tied)' if len(best) > 1 else ''}, paper {TASK_ORDER[0]}.",
        f"Task ranking agreement: {agreement.describe()}.",
    ]
    return Comparison(
        "Algorithm-agnostic task order", table, agreement, statements, TASK_ORDER_SOURCE
    )


def compare_fit_times(fit_times: pd.DataFrame) -> Comparison:
    """Our mean seconds per fit (``timings`` output) against the paper's."""
    ours = _by_paper_name(fit_times, "mean")
    paper = pd.Series(FIT_SECONDS.values)
    table = pd.DataFrame({"ours_s": ours, "paper_s": paper}).reindex(list(ALGORITHM_ORDER))
    table["ratio"] = table["ours_s"] / table["paper_s"]
    # faster is better: rank agreement on negated times
    agreement = rank_agreement(-ours, -paper)
    statements = [
        f"{name}: ours {row.ours_s:.4g} s, paper {row.paper_s:.4g} s, ratio {row.ratio:.2f}x."
        for name, row in table.dropna(subset=["ours_s"]).iterrows()
    ]
    statements.append(f"Fit-time order agreement (fastest first): {agreement.describe()}.")
    statements.append(
        "The paper's times come from its own hardware and its much smaller averaged data "
        "set; absolute times are comparable only in order of magnitude."
    )
    statements += _missing(ours)
    return Comparison(
        "Mean fit time per model (s)",
        table.rename_axis("algorithm").reset_index(),
        agreement,
        statements,
        FIT_SECONDS.source,
    )


def compare_stated_g(generalizability: pd.DataFrame) -> Comparison:
    """The G values the paper states as numbers against ours (``task_generalizability``)."""
    records = []
    for key, published in STATED_G.values.items():
        algorithm, task = key.split("/")
        ours = math.nan
        for row_name in generalizability.index:
            if paper_name(row_name) == algorithm and task in generalizability.columns:
                ours = float(generalizability.loc[row_name, task])
        records.append({"algorithm": algorithm, "task": task, "ours": ours, "paper": published})
    table = pd.DataFrame.from_records(records)
    table["difference"] = table["ours"] - table["paper"]
    statements = [
        f"G({row.task}) for {row.algorithm}: ours {row.ours:.2f}%, paper {row.paper:.2f}%, "
        f"difference {row.difference:+.2f} points."
        if pd.notna(row.ours)
        else f"G({row.task}) for {row.algorithm}: not in our results (paper {row.paper:.2f}%)."
        for row in table.itertuples()
    ]
    return Comparison(
        "Threshold generalizability G stated in the paper (%)",
        table,
        None,
        statements,
        STATED_G.source,
    )
