"""What a plan table (``exogen.analysis.planner.plan_table``) says: its JSON record, the
curves of score against the number of recorded tasks, and a conclusion computed from
the numbers.

The conclusion is about the honest (held-out) scores: a subset chosen and scored on the
same participants is the best of many on that data, so its in-sample score is
optimistic; the gap between the two is reported as measured.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from exogen.analysis.planner import HELD_OUT_CHOICES
from exogen.config.planning import PlanQuestion
from exogen.results import TRAIN_SEPARATOR

#: how each metric's values read (R^2 is in percent, skill a fraction)
UNITS = {
    "r2": ("R²", "{:.1f}%", "{:.1f} points"),
    "skill_vs_same_step": ("skill", "{:+.3f}", "{:.3f}"),
}
CURVE_SCOPES = {"pooled": "in sample", "held_out_pooled": "held out"}


def _number(value: float) -> float | None:
    """A JSON number (None for NaN, which JSON lacks)."""
    return None if value is None or math.isnan(value) else float(value)


def _interval(row: Any) -> list[float | None]:
    return [_number(row.low), _number(row.high)]


def plan_record(table: pd.DataFrame, question: PlanQuestion, tasks: list[str]) -> dict[str, Any]:
    """``plan.json``'s content: the question, and per algorithm, objective and budget the
    in-sample choice with its interval, the held-out evaluation (per held-out
    participant: the subset chosen without them, its score there and their best possible)
    and each participant's own choice."""
    entries = []
    keys = ["algorithm", "objective", "budget"]
    for (algorithm, objective, budget), rows in table.groupby(keys, sort=False):
        by_scope = {scope: rows[rows["scope"] == scope] for scope in pd.unique(rows["scope"])}
        pooled = next(by_scope["pooled"].itertuples())
        entry: dict[str, Any] = {
            "algorithm": algorithm,
            "objective": objective,
            "budget": int(budget),
            "search": pooled.search,
            "chosen": pooled.chosen.split(TRAIN_SEPARATOR),
            "expected_score": _number(pooled.score),
            "interval": _interval(pooled),
            "per_participant": [_participant(row) for row in by_scope["participant"].itertuples()],
        }
        if "held_out_pooled" in by_scope:
            summary = next(by_scope["held_out_pooled"].itertuples())
            entry["held_out"] = {
                "score": _number(summary.score),
                "interval": _interval(summary),
                "oracle": _number(summary.oracle),
                "participants": [
                    {**_participant(row), "oracle": _number(row.oracle)}
                    for row in by_scope["held_out"].itertuples()
                ],
            }
        entries.append(entry)
    return {
        "metric": question.metric,
        "horizon": question.horizon,
        "tasks": list(tasks),
        "budgets": list(question.budgets),
        "bootstrap": {"resamples": question.bootstrap, "confidence": question.confidence},
        "plans": entries,
    }


def _participant(row: Any) -> dict[str, Any]:
    return {
        "participant": int(row.participant),
        "chosen": row.chosen.split(TRAIN_SEPARATOR),
        "score": _number(row.score),
        "interval": _interval(row),
    }


def plan_curves(table: pd.DataFrame, objective: str = "mean") -> pd.DataFrame:
    """Score with its interval against the budget, per algorithm, in sample and held out
    (columns algorithm, scope, budget, chosen, score, low, high)."""
    rows = table[(table["objective"] == objective) & table["scope"].isin(list(CURVE_SCOPES))]
    columns = ["algorithm", "scope", "budget", "chosen", "score", "low", "high"]
    return rows.loc[:, columns].reset_index(drop=True)


def plan_conclusion(table: pd.DataFrame, metric: str) -> list[str]:
    """Sentences computed from the plan table (objective ``mean``): the best held-out plan
    at every budget (against constant velocity, for a skill), whether recording more
    helps, how optimistic the in-sample score is, and how stable the choice is across
    held-out participants."""
    gap = UNITS[metric][2]
    curves = plan_curves(table)
    held = curves[curves["scope"] == "held_out_pooled"]
    if held.empty:
        return [
            "With one participant there is no held-out evaluation: every score below is "
            "chosen and measured on the same data, so it is optimistic."
        ]
    sentences = plan_recommendations(table, metric)
    n_algorithms = held["algorithm"].nunique()
    if n_algorithms > 1:
        sentences.append(
            f"Each best plan's algorithm is named on these held-out scores, the best of "
            f"{n_algorithms}: its score is optimistic by that choice (the subsets are chosen "
            "without the held-out participant, the algorithm is not)."
        )
    sentences.append(_trend(held))
    sentences.append(_optimism(curves, gap))
    sentences.append(_stability(table))
    return sentences


def plan_recommendations(table: pd.DataFrame, metric: str) -> list[str]:
    """Per budget, the best held-out plan: its training set, algorithm and score on the
    unrecorded tasks of the held-out participants with its interval (and, for the skill,
    whether it beats constant velocity there); none without a held-out evaluation."""
    name, fmt, _ = UNITS[metric]
    curves = plan_curves(table)
    held = curves[curves["scope"] == "held_out_pooled"]
    budgets = sorted(int(b) for b in pd.unique(held["budget"]))
    return [_best(held, k, name, fmt) + _verdict(held, k, metric) for k in budgets]


def _best_row(held: pd.DataFrame, budget: int) -> Any:
    rows = held[held["budget"] == budget]
    return rows.loc[rows["score"].idxmax()]


def _best(held: pd.DataFrame, budget: int, name: str, fmt: str) -> str:
    best = _best_row(held, budget)
    chosen = str(best["chosen"])
    what = (
        f"trained on {chosen}"
        if HELD_OUT_CHOICES not in chosen
        else f"trained on the subsets chosen without each held-out participant ({chosen})"
    )
    return (
        f"Recording {budget} task(s), the best held-out plan is {best['algorithm']} {what}: "
        f"mean {name} on the unrecorded tasks {fmt.format(best['score'])} "
        f"(interval {fmt.format(best['low'])} to {fmt.format(best['high'])})."
    )


def _verdict(held: pd.DataFrame, budget: int, metric: str) -> str:
    """For the skill: whether the best plan beats constant velocity on the unrecorded tasks
    of the held-out participants (its interval above 0), loses (below) or cannot tell."""
    if metric != "skill_vs_same_step":
        return ""
    best = _best_row(held, budget)
    if best["low"] > 0:
        return " It beats constant velocity there (interval above 0)."
    if best["high"] < 0:
        return " It loses to constant velocity there (interval below 0)."
    return " Whether it beats constant velocity there is not settled (interval includes 0)."


def _trend(held: pd.DataFrame) -> str:
    lowest, highest = held["budget"].min(), held["budget"].max()
    if lowest == highest:
        return f"Only one budget ({lowest}) was planned, so no trend with the budget is measured."
    scores = held.pivot_table(index="algorithm", columns="budget", values="score", sort=False)
    rises = [a for a in scores.index if scores.loc[a, highest] > scores.loc[a, lowest]]
    return (
        f"From {lowest} to {highest} recorded tasks the held-out score rises for "
        f"{len(rises)} of {len(scores)} algorithms" + (f" ({', '.join(rises)})." if rises else ".")
    )


def _optimism(curves: pd.DataFrame, gap_format: str) -> str:
    keys = ["algorithm", "budget"]
    both = curves.pivot_table(index=keys, columns="scope", values="score")
    gap = float((both["pooled"] - both["held_out_pooled"]).mean())
    relation = "exceeds" if gap >= 0 else "falls short of"
    return (
        f"Chosen and scored on the same participants, the in-sample score {relation} the "
        f"held-out one by {gap_format.format(abs(gap))} on average over algorithms and budgets."
    )


def _stability(table: pd.DataFrame) -> str:
    rows = table[(table["objective"] == "mean")]
    pooled = rows[rows["scope"] == "pooled"].set_index(["algorithm", "budget"])["chosen"]
    held = rows[rows["scope"] == "held_out"]
    same = sum(pooled[(row.algorithm, row.budget)] == row.chosen for row in held.itertuples())
    return (
        f"The subset chosen without a participant equals the one chosen on everyone in "
        f"{same} of {len(held)} (algorithm, budget, held-out participant) cases."
    )
