"""How much the evaluation choices decide the published result: one row per variant of
the study and algorithm, the agreement of each variant with the paper, the variant
closest to it, and what each choice changes.

A *variant* is a normal study that differs from the default one in the evaluation
choices of ``AXES`` (folds, target, selection, inputs, history, horizon). A variant is
scored on its direct predictions at its own horizon (``horizon_rows``: those rows,
labelled horizon 1, so that every one-step analysis reads them). Per variant and
algorithm the table holds the within-task R^2 (mean of the diagonal of the
participant-averaged transfer matrix), the cross-task score (mean of its off-diagonal
cells: the paper's graph score, ``exogen.analysis.scores``), the rank, and the paper's
score; per variant,
Kendall's tau against the published ranking and the mean absolute difference from the
published scores in points (``exogen.analysis.comparison``). The closest variant is the
one with the smallest mean absolute difference (ties: the larger tau).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

from exogen.analysis.comparison import compare_algorithm_scores
from exogen.analysis.published import ALGORITHM_SCORES, paper_name
from exogen.analysis.scores import algorithm_scores, headline_scores
from exogen.config.sensitivity import Choice
from exogen.models.registry import display_name
from exogen.results import ADDED_COLUMNS

#: the evaluation choices a sensitivity grid varies that are named values
NAMED_AXES: tuple[str, ...] = ("folds", "target", "selection", "inputs")
#: the forecasting choices a grid varies, whole numbers of steps (``StudyConfig.history``,
#: and the one horizon of ``StudyConfig.horizons`` a variant is scored at)
STEP_AXES: tuple[str, ...] = ("history", "horizon")
#: every choice a sensitivity grid varies, in the order of the table's columns
AXES: tuple[str, ...] = (*NAMED_AXES, *STEP_AXES)


#: what a choice means for the numbers it produces, by (axis, value)
IMPLICATIONS: dict[tuple[str, str], str] = {
    ("folds", "contiguous"): "contiguous folds hold out blocks in time, as new data would come",
    ("folds", "shuffled"): (
        "shuffled folds put the 20 Hz neighbours of every held-out sample into the training "
        "set, so the within-task score measures interpolation between neighbouring samples "
        "(a leak), not prediction of unseen motion"
    ),
    ("target", "forward_delta"): "the paper's equation: the change x[t+1] - x[t] of the 4 states",
    ("target", "backward_delta"): (
        "the files' backward differences x[t] - x[t-1] describe the step that produced the "
        "current inputs (the filter's last update, which also moved the logged velocity), a "
        "reconstruction of the past rather than a prediction of the next step"
    ),
    ("target", "next_state"): (
        "predicting x[t+1] instead of its change credits a model for copying x[t]: the next "
        "state is close to the current one, so R^2 is high without the dynamics being learned"
    ),
    ("target", "next_all"): (
        "the next value of all 12 features: thresholds are held for about 10 s and efforts "
        "change slowly, so 8 of the 12 outputs are mostly their current values, which raises "
        "R^2 without the dynamics being learned"
    ),
    ("target", "delta_all"): (
        "the change of all 12 features: thresholds never change within a segment, so 4 of "
        "the 12 outputs are constant zero, and a constant output scores 100 when predicted "
        "exactly and 0 otherwise (scikit-learn's convention), whatever the dynamics"
    ),
    ("selection", "averaged_trials"): (
        "our interpretation of the paper's averaged trials: consecutive trials averaged point "
        "by point, about 200 training samples per fold, much of the noise averaged away"
    ),
    ("selection", "all"): "every valid sample of each task, noise included",
    ("selection", "subsample"): "a seeded random subsample of each task's valid samples",
    ("inputs", "paper"): "the paper's 12 inputs, the drifting integrated angles among them",
    ("inputs", "no_integrated_angles"): (
        "without the two gyro-integrated angles, whose drift puts other tasks outside the home "
        "task's range"
    ),
}
#: what a number of steps means, by axis (``{steps}`` and ``{ms}``: the value, in steps
#: and in milliseconds at the recordings' 20 Hz)
STEP_IMPLICATIONS: dict[str, str] = {
    "history": (
        "{steps} step(s) of history ({ms} ms): the inputs also hold the last {steps} "
        "step(s) of every input (in the base's history form), so a model sees the motion "
        "that led to the current state, and a sample needs {steps} earlier row(s) in its "
        "threshold block"
    ),
    "horizon": (
        "the direct prediction {steps} step(s) ({ms} ms) ahead, by a model trained for that "
        "horizon: R^2 of the change (or value) {steps} step(s) on, not the paper's next step"
    ),
}
#: milliseconds per row of the recordings (20 Hz)
STEP_MS = 50


@dataclass(frozen=True)
class VariantResults:
    """One variant's results table and what defines it."""

    name: str
    choices: Mapping[str, Choice]  # axis -> value (``AXES``)
    restricted: str  # how its fits or test sets were cut; "none" if not at all
    default: bool
    results: pd.DataFrame

    @property
    def scored(self) -> pd.DataFrame:
        """The rows its scores and diagnoses read: its own horizon's (``horizon_rows``)."""
        return horizon_rows(self.results, int(self.choices["horizon"]))


def horizon_rows(results: pd.DataFrame, horizon: int) -> pd.DataFrame:
    """The direct-prediction rows at ``horizon``, labelled horizon 1.

    The paper's analyses read the direct rows at the shortest horizon
    (``exogen.results.headline_rows``); a variant of horizon h is scored like a one-step
    study whose step is h rows, so its
    h-step direct rows take the place of those (a table without ``horizon`` or
    ``prediction`` columns holds horizon 1, direct). Rollout rows are never scored here."""
    missing = {c: ADDED_COLUMNS[c] for c in ("horizon", "prediction") if c not in results.columns}
    typed = results.assign(**missing)
    rows = typed[(typed["horizon"] == horizon) & (typed["prediction"] == "direct")]
    return rows.assign(horizon=1)


def implication(axis: str, value: Choice) -> str:
    if axis in STEP_IMPLICATIONS:
        steps = int(value)
        return STEP_IMPLICATIONS[axis].format(steps=steps, ms=steps * STEP_MS)
    return IMPLICATIONS.get((axis, str(value)), f"{axis} = {value}")


def variant_scores(results: pd.DataFrame) -> pd.DataFrame:
    """Per algorithm (paper order): the headline scores (``headline_scores``) and the
    paper's score and the difference, in points."""
    scores = headline_scores(results)
    published = [
        ALGORITHM_SCORES.values.get(paper_name(a) or "", math.nan) for a in scores["algorithm"]
    ]
    scores["rank"] = scores["rank"].astype(int)
    scores["paper_score"] = published
    scores["difference"] = scores["cross_task_r2"] - scores["paper_score"]
    return scores.drop(columns=["cross_task_cells"])


def score_variant(variant: VariantResults) -> pd.DataFrame:
    """The sensitivity-table rows of one variant (see ``sensitivity_table``), from its
    direct predictions at its own horizon."""
    results = variant.scored
    scores = variant_scores(results)
    comparison = compare_algorithm_scores(algorithm_scores(results))
    compared = comparison.table.dropna(subset=["ours"])
    agreement = comparison.agreement
    head = {"variant": variant.name, "default": variant.default}
    head |= {axis: variant.choices[axis] for axis in AXES}
    head["restricted"] = variant.restricted
    tail = {
        "kendall_tau": agreement.tau if agreement is not None else math.nan,
        "kendall_p": agreement.p_value if agreement is not None else math.nan,
        "mean_abs_difference": float(compared["difference"].abs().mean())
        if len(compared)
        else math.nan,
        "algorithms_compared": len(compared),
    }
    return pd.DataFrame([head | row | tail for row in scores.to_dict(orient="records")])


def sensitivity_table(variants: Sequence[VariantResults]) -> pd.DataFrame:
    """One row per (variant, algorithm): ``variant, default, folds, target, selection,
    inputs, history, horizon, restricted, algorithm, within_task_r2, cross_task_r2,
    cross_task_median_r2, rank, paper_score, difference, kendall_tau, kendall_p,
    mean_abs_difference, algorithms_compared`` (the last four are per variant, repeated
    on its rows)."""
    return pd.concat([score_variant(v) for v in variants], ignore_index=True)


def variant_summary(table: pd.DataFrame) -> pd.DataFrame:
    """One row per variant, in table order: its choices, how many algorithms score below
    zero across tasks (by the mean of the off-diagonal cells, and by their median), the
    best algorithm, tau and mean absolute difference."""
    records = []
    for name, rows in table.groupby("variant", sort=False):
        first = rows.iloc[0]
        best = (
            rows.loc[rows["cross_task_r2"].idxmax()]
            if rows["cross_task_r2"].notna().any()
            else None
        )
        records.append(
            {
                "variant": name,
                "default": bool(first["default"]),
                **{axis: first[axis] for axis in AXES},
                "restricted": first["restricted"],
                "algorithms": len(rows),
                "below_zero": int((rows["cross_task_r2"] < 0).sum()),
                "median_below_zero": int((rows["cross_task_median_r2"] < 0).sum()),
                "best_algorithm": None if best is None else best["algorithm"],
                "best_cross_task_r2": math.nan if best is None else float(best["cross_task_r2"]),
                "mean_within_task_r2": float(rows["within_task_r2"].mean()),
                "kendall_tau": float(first["kendall_tau"]),
                "kendall_p": float(first["kendall_p"]),
                "mean_abs_difference": float(first["mean_abs_difference"]),
                "algorithms_compared": int(first["algorithms_compared"]),
            }
        )
    return pd.DataFrame.from_records(records)


def closest_variant(summary: pd.DataFrame) -> pd.Series:
    """The variant with the smallest mean absolute difference from the paper's scores
    (ties: the larger Kendall tau, then the earlier variant)."""
    candidates = summary.dropna(subset=["mean_abs_difference"])
    if candidates.empty:
        raise ValueError("no variant has an algorithm the paper scores")
    order = candidates.assign(_tau=candidates["kendall_tau"].fillna(-math.inf))
    order = order.sort_values(
        ["mean_abs_difference", "_tau"], ascending=[True, False], kind="stable"
    )
    return summary.loc[order.index[0]]


def describe_choices(row: Mapping[str, object]) -> str:
    return ", ".join(f"{axis} {row[axis]}" for axis in AXES)


def closest_text(summary: pd.DataFrame) -> list[str]:
    """Sentences naming the closest variant, its distance to the paper and what its
    choices imply (each choice that differs from the default variant's)."""
    closest = closest_variant(summary)
    tau = closest["kendall_tau"]
    tau_text = "not computable" if pd.isna(tau) else f"{tau:.2f}"
    sentences = [
        f"The variant closest to the published scores is {closest['variant']} "
        f"({describe_choices(closest)}): mean absolute difference "
        f"{closest['mean_abs_difference']:.2f} points over the "
        f"{closest['algorithms_compared']} algorithm(s) the paper scores, Kendall tau "
        f"{tau_text}; its best algorithm across tasks is "
        f"{display_name(str(closest['best_algorithm']))} ({closest['best_cross_task_r2']:.2f}%)."
    ]
    defaults = summary[summary["default"]]
    if closest["default"]:
        sentences.append("It is the default variant (the base study).")
    elif not defaults.empty:
        default = defaults.iloc[0]
        differing = [axis for axis in AXES if closest[axis] != default[axis]]
        for axis in differing:
            sentences.append(
                f"It differs from the default in {axis} ({default[axis]} -> {closest[axis]}): "
                f"{implication(axis, closest[axis])}."
            )
    if closest["restricted"] != "none":
        sentences.append(f"Its fits were restricted: {closest['restricted']}.")
    return sentences


def axis_effects(table: pd.DataFrame) -> pd.DataFrame:
    """What changing one choice does, all else equal: for each axis and each value other
    than the default variant's, the pairs of variants that differ only in that axis, and
    the median change (value minus default's value) of the within-task and cross-task R^2
    over those pairs and the algorithms they share."""
    defaults = table[table["default"]]
    if defaults.empty:
        return pd.DataFrame(columns=EFFECT_COLUMNS)
    reference = defaults.iloc[0]
    records = []
    for axis in AXES:
        others = [a for a in AXES if a != axis]
        base = table[table[axis] == reference[axis]]
        for value in pd.unique(table[axis]):
            if value == reference[axis]:
                continue
            changed = table[table[axis] == value]
            joined = changed.merge(base, on=[*others, "algorithm"], suffixes=("", "_ref"))
            if joined.empty:
                continue
            records.append(
                {
                    "axis": axis,
                    "value": value,
                    "reference": reference[axis],
                    "pairs": int(joined["variant"].nunique()),
                    "algorithm_pairs": len(joined),
                    "median_within_change": float(
                        (joined["within_task_r2"] - joined["within_task_r2_ref"]).median()
                    ),
                    "median_cross_change": float(
                        (joined["cross_task_r2"] - joined["cross_task_r2_ref"]).median()
                    ),
                    "median_tau_change": float(
                        (joined["kendall_tau"] - joined["kendall_tau_ref"]).median()
                    ),
                }
            )
    return pd.DataFrame.from_records(records, columns=EFFECT_COLUMNS)


EFFECT_COLUMNS = [
    "axis",
    "value",
    "reference",
    "pairs",
    "algorithm_pairs",
    "median_within_change",
    "median_cross_change",
    "median_tau_change",
]
