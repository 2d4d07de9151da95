"""The sentences of a report's "What this study found", each computed from an analysis
table, so that none can contradict the numbers it summarizes.

Each function takes the table its part of the study produces (the headline scores, the
comparison with the paper, the transfer matrices, the variants of a sensitivity grid, the
skill table of a forecasting study) and returns its sentence; the report asks only for the
parts the study holds, so a sentence about a part that was not run is never written.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from exogen.analysis.comparison import Comparison
from exogen.analysis.forecast import REFERENCE_NAMES, REFERENCES, is_learned, reference_order
from exogen.analysis.published import TASK_ORDER, paper_name
from exogen.analysis.sensitivity import closest_variant
from exogen.models.registry import display_name
from exogen.samples import STEPS_PER_SECOND

#: the recordings' step (20 Hz)
MILLISECONDS_PER_STEP = 1000 // STEPS_PER_SECOND
#: a percentage below this is written whole, with thousands separated ("-91,057"): its
#: decimals say nothing, and a range "from -91,057 to -76.99" still reads as numbers
FLOOR = -1000.0


def percent(value: float, sign: bool = False) -> str:
    """A percentage (or points of one) for a sentence: two decimals, or below ``FLOOR``
    a whole number with separated thousands."""
    if value < FLOOR:
        return f"{value:,.0f}"
    return f"{value:+.2f}" if sign else f"{value:.2f}"


def names(values: Sequence[str]) -> str:
    """``A``, ``A and B``, ``A, B and C`` (display names)."""
    shown = [display_name(str(v)) for v in values]
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def _best(table: pd.DataFrame, column: str) -> tuple[str, float]:
    """The algorithms with the largest value of ``column`` (ties all named) and the value."""
    top = float(table[column].max())
    return names(list(table.loc[table[column] == top, "algorithm"])), top


def cross_task_finding(headline: pd.DataFrame) -> str | None:
    """The best algorithm across tasks (``scores.headline_scores``: the paper's graph
    score), and whether even the best is below zero; None without a cross-task score."""
    scored = headline.dropna(subset=["cross_task_r2"])
    if scored.empty:
        return None
    best, score = _best(scored, "cross_task_r2")
    below = int((scored["cross_task_r2"] < 0).sum())
    sentence = (
        f"Across tasks (a model tested on the tasks it never saw), the best algorithm is "
        f"{best} with a score of {percent(score)}% (mean R² of its "
        f"{int(scored['cross_task_cells'].max())} task transfers); "
        f"{below} of {len(scored)} algorithms score below zero"
    )
    if score < 0:
        sentence += ", every one worse than predicting each test task's mean"
    return sentence + "."


def reference_standing_finding(headline: pd.DataFrame, comparison: Comparison) -> str | None:
    """Where the naive reference that learns nothing stands (constant velocity, else
    persistence; ``scores.headline_scores`` of a study that ran it as an algorithm):
    its within- and cross-task R^2, how many learned algorithms score below it across
    tasks, and the range of the published scores; None when no reference was run."""
    present = [r for r in REFERENCES if (headline["algorithm"] == r).any()]
    if not present:
        return None
    reference = headline[headline["algorithm"] == present[0]].iloc[0]
    learned = headline[headline["algorithm"].map(is_learned).astype(bool)]
    learned = learned.dropna(subset=["cross_task_r2"])
    below = learned[learned["cross_task_r2"] < reference["cross_task_r2"]]
    sentence = (
        f"{REFERENCE_NAMES[present[0]].capitalize()}, which learns nothing, scores "
        f"{percent(reference['within_task_r2'])}% R² within the task and "
        f"{percent(reference['cross_task_r2'])}% across tasks; "
        f"{len(below)} of {len(learned)} learned algorithms score below it across tasks"
    )
    if len(below):
        sentence += f" ({names(list(below['algorithm']))})"
    published = comparison.table["paper"].dropna()
    if len(published):
        sentence += (
            f"; the paper's published scores range from {percent(float(published.min()))}% "
            f"to {percent(float(published.max()))}%"
        )
    return sentence + "."


def within_task_finding(headline: pd.DataFrame) -> str | None:
    """The best algorithm on held-out folds of its own task, and the range of all of them."""
    scored = headline.dropna(subset=["within_task_r2"])
    if scored.empty:
        return None
    best, score = _best(scored, "within_task_r2")
    low = float(scored["within_task_r2"].min())
    gap = score - float(scored.loc[scored["within_task_r2"] == score, "cross_task_r2"].max())
    return (
        f"Within the task a model was trained on (held-out folds), the best algorithm is "
        f"{best} at {percent(score)}% R² (all algorithms from {percent(low)}% to "
        f"{percent(score)}%), {percent(gap)} points above its own cross-task score."
    )


def below_zero_finding(headline: pd.DataFrame) -> str | None:
    """The learned algorithms that score below zero even on held-out folds of the task
    they were trained on (worse than each fold's own mean), or None: such a model failed
    to fit, not to transfer, and a reader should know before comparing it."""
    learned = headline[headline["algorithm"].map(is_learned).astype(bool)]
    failed = learned[learned["within_task_r2"] < 0].sort_values("within_task_r2")
    if failed.empty:
        return None
    listed = [
        f"{display_name(str(row.algorithm))} ({percent(row.within_task_r2)}%)"
        for row in failed.itertuples()
    ]
    verb, own = ("scores", "its") if len(listed) == 1 else ("score", "their")
    return (
        f"{names(listed)} {verb} below zero R² even on held-out folds of {own} own task: "
        "worse than the mean of each held-out stretch, a failure to fit, not to transfer "
        "(docs/protocol.md section 10 says why the MLP's settings do this and which weight "
        "decay avoids it)."
    )


def paper_finding(comparison: Comparison) -> str:
    """Our scores against the published ones (``comparison.compare_algorithm_scores``)."""
    table = comparison.table.dropna(subset=["ours", "paper"])
    if table.empty:
        return "None of the paper's algorithms is in the results: no comparison is possible."
    lower = int((table["difference"] < 0).sum())
    paper_best = table.loc[table["paper"].idxmax()]
    differences = table["difference"]
    spread = (
        f"{percent(differences.iloc[0], True)} points"
        if len(table) == 1
        else f"from {percent(differences.min(), True)} to {percent(differences.max(), True)} points"
    )
    agreement = comparison.agreement.describe() if comparison.agreement else "not computable"
    return (
        f"Against the published scores, ours are lower for {lower} of the {len(table)} "
        f"algorithms both contain ({spread}); the paper's best, {paper_best['algorithm']} at "
        f"{paper_best['paper']:.2f}%, scores {percent(paper_best['ours'])}% here (rank "
        f"{paper_best['our_rank']} of {len(table)}); ranking agreement: {agreement}."
    )


def reaching(matrices: Mapping[str, pd.DataFrame], threshold: float) -> pd.DataFrame:
    """Per algorithm: how many of its task transfers (off-diagonal cells of its
    participant-averaged matrix) and of its held-out scores (the diagonal) reach the
    threshold, and how many there are (a missing cell is not counted)."""
    records = []
    for algorithm, matrix in matrices.items():
        values = matrix.to_numpy(float)
        diagonal = np.eye(len(values), dtype=bool)
        off, own = values[~diagonal], values[diagonal]
        off, own = off[~np.isnan(off)], own[~np.isnan(own)]
        records.append(
            {
                "algorithm": algorithm,
                "reached": int((off >= threshold).sum()),
                "transfers": len(off),
                "held_out_reached": int((own >= threshold).sum()),
                "held_out": len(own),
            }
        )
    return pd.DataFrame.from_records(records, columns=REACHING_COLUMNS)


REACHING_COLUMNS = ["algorithm", "reached", "transfers", "held_out_reached", "held_out"]


def threshold_finding(
    matrices: Mapping[str, pd.DataFrame], ranking: pd.DataFrame, threshold: float
) -> str:
    """How many transfers (participant-averaged cells) reach the threshold, against the
    held-out scores, and the most generalizable task (``scores.task_ranking``)."""
    counts = reaching(matrices, threshold)
    total = int(counts["reached"].sum())
    sentence = (
        f"At the {threshold:g}% threshold, {total} of {int(counts['transfers'].sum())} task "
        "transfers (every algorithm and task pair, averaged over participants) reach it, "
        f"against {int(counts['held_out_reached'].sum())} of {int(counts['held_out'].sum())} "
        "held-out scores on the training task"
    )
    if total:
        most = int(counts["reached"].max())
        top = counts.loc[counts["reached"] == most, "algorithm"]
        sentence += f"; most often for {names(list(top))} ({most})"
    return sentence + "; " + _task_clause(ranking) + "."


def _task_clause(ranking: pd.DataFrame) -> str:
    """The most generalizable task by mean G, beside the paper's."""
    paper = f"the paper's is {TASK_ORDER[0]}"
    if ranking.empty or not (ranking["mean_G"] > 0).any():
        return (
            "no task's transfers reach it, so every task's generalizability G (over the "
            f"transfers that reach the threshold) is 0 and none is the most generalizable ({paper})"
        )
    best = ranking[ranking["rank"] == 1]
    tasks = " and ".join(best["task"])
    return (
        f"the most generalizable task to train on is {tasks} (mean G "
        f"{float(best['mean_G'].iloc[0]):.2f}%; {paper})"
    )


def sensitivity_finding(variants: pd.DataFrame) -> str | None:
    """The verdict of a sensitivity grid (``sensitivity.variant_summary``): in how many
    variants most algorithms score below zero, the best score of any, the closest to the
    paper; None for an empty grid."""
    if variants.empty:
        return None
    mostly = int((variants["below_zero"] > variants["algorithms"] / 2).sum())
    top = variants.loc[variants["best_cross_task_r2"].idxmax()]
    sentence = (
        f"Over the {len(variants)} variants of the evaluation choices the paper leaves open, "
        f"most algorithms score below zero across tasks in {mostly}; the best cross-task "
        f"score of any variant is {percent(top['best_cross_task_r2'])}% "
        f"({display_name(str(top['best_algorithm']))}, {top['variant']})"
    )
    if variants["mean_abs_difference"].notna().any():
        closest = closest_variant(variants)
        sentence += (
            f"; the closest to the published scores is {closest['variant']}, "
            f"{closest['mean_abs_difference']:.2f} points from them on average"
        )
    return sentence + "."


def skill_finding(skill: pd.DataFrame) -> str | None:
    """The verdict of the skill against naive references (``forecast.skill_table``): per
    reference, at which tested horizons a learned model beats it on most cross-task
    cells, and the best median cross-task skill against the hardest; None without learned
    rows."""
    if skill.empty:
        return None
    learned = skill[skill["algorithm"].map(is_learned).astype(bool)]
    learned = learned.dropna(subset=["cross_median"])
    if learned.empty:
        return None
    horizons = sorted(int(h) for h in learned["horizon"].unique())
    parts = []
    for reference in reference_order(learned):
        rows = learned[learned["reference"] == reference]
        won = sorted(
            int(h) for h in rows.loc[rows["cross_positive_share"] > 0.5, "horizon"].unique()
        )
        parts.append(f"{REFERENCE_NAMES[reference]} {_at_horizons(won, horizons)}")
    hardest = learned[learned["reference"] == reference_order(learned)[0]]
    best = hardest.loc[hardest["cross_median"].idxmax()]
    return (
        "Across tasks, a learned model beats on most cells "
        + " and ".join(parts)
        + f"; its best median cross-task skill against "
        f"{REFERENCE_NAMES[str(best['reference'])]} is {best['cross_median']:+.2f} "
        f"({display_name(str(best['algorithm']))}, {_horizon_words(int(best['horizon']))}, "
        f"{best['prediction']})."
    )


def _at_horizons(won: list[int], tested: list[int]) -> str:
    """``at every tested horizon``, ``at no tested horizon``, ``at 250 ms (of 50 and 250
    ms)``: where a model beat a reference, in words."""
    if len(won) == len(tested):
        return "at the tested horizon" if len(tested) == 1 else "at every tested horizon"
    if not won:
        return "at no tested horizon"
    return f"at {_milliseconds(won)} (of {_milliseconds(tested)})"


def _milliseconds(horizons: list[int]) -> str:
    """``50 and 250 ms``, ``50, 250 and 1000 ms``: steps of 50 ms."""
    texts = [str(h * MILLISECONDS_PER_STEP) for h in horizons]
    joined = texts[0] if len(texts) == 1 else ", ".join(texts[:-1]) + " and " + texts[-1]
    return f"{joined} ms"


def _horizon_words(horizon: int) -> str:
    return f"{horizon * MILLISECONDS_PER_STEP} ms ahead"


def headline_table(headline: pd.DataFrame, comparison: Comparison) -> pd.DataFrame:
    """The findings' small table: per algorithm (our order), within-task R^2, cross-task
    score, the paper's score and the difference (NaN where the paper has none)."""
    paper = comparison.table.set_index("algorithm")["paper"]
    table = headline[["algorithm", "within_task_r2", "cross_task_r2"]].copy()
    published = table["algorithm"].map(lambda name: paper.get(paper_name(name), np.nan))
    table["paper"] = published.astype(float)
    table["difference"] = table["cross_task_r2"] - table["paper"]
    return table.assign(algorithm=table["algorithm"].map(display_name))


def significance_finding(rank_test: Mapping[str, Any] | None) -> str | None:
    """The verdict of the Friedman test and Nemenyi's post-hoc groups
    (``ranking_tests.rank_test_record``): whether the algorithms' ranks differ at all, and
    which algorithms the best-ranked one cannot be told apart from; None without a test."""
    if rank_test is None:
        return None
    ranks = rank_test["mean_ranks"]
    best = min(ranks, key=ranks.get)
    blocks = int(rank_test["blocks"])
    cells = f"{blocks} {rank_test['cells']}-task cell" + ("" if blocks == 1 else "s")
    if rank_test["friedman_p"] >= rank_test["alpha"]:
        return (
            f"Over {cells}, the Friedman test does not reject equal ranks of the algorithms "
            f"(p = {rank_test['friedman_p']:.2g}): no ordering of them is significant."
        )
    peers = sorted(
        {name for clique in rank_test["cliques"] if best in clique for name in clique} - {best},
        key=ranks.get,
    )
    beside = (
        f"not told apart from {names(peers)}"
        if peers
        else "significantly ahead of every other algorithm"
    )
    return (
        f"Over {cells}, the algorithms' ranks differ (Friedman p = "
        f"{rank_test['friedman_p']:.2g}); the best-ranked, {display_name(best)} (mean rank "
        f"{ranks[best]:.2f}), is {beside} by Nemenyi's test (critical difference "
        f"{rank_test['critical_difference']:.2f})."
    )
