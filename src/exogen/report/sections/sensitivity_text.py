"""The sentences of the sensitivity section, each computed from the tables of
``exogen sensitivity``: no verdict is written by hand, so none can contradict the
numbers."""

from __future__ import annotations

import math

import pandas as pd

from exogen.analysis.published import ALGORITHM_SCORES
from exogen.analysis.sensitivity import AXES, closest_text
from exogen.report.labels import label
from exogen.report.sensitivity_data import SensitivityOutputs

#: p-value below which a correlation is called significant in the text
ALPHA = 0.05


def _points(value: float) -> str:
    return f"{value:+.2f}"


def _range(values: pd.Series, spec: str = ".2f") -> str:
    values = values.dropna()
    if values.empty:
        return "not computable"
    low, high = format(values.min(), spec), format(values.max(), spec)
    return low if low == high else f"from {low} to {high}"


def conclusion(data: SensitivityOutputs) -> list[str]:
    """Every sentence of the section's conclusion, computed from the tables."""
    variants, table = data.variants, data.table
    n = len(variants)
    mostly_negative = variants["below_zero"] > variants["algorithms"] / 2
    median = variants["median_below_zero"] > variants["algorithms"] / 2
    default = data.default
    top = table.loc[table["cross_task_r2"].idxmax()]
    published = ALGORITHM_SCORES.values
    paper_best, paper_best_score = max(published.items(), key=lambda item: item[1])
    reach = table["cross_task_r2"] >= min(published.values())
    tau = variants["kendall_tau"]
    sentences = [
        f"In {int(mostly_negative.sum())} of {n} variants most algorithms score below zero "
        "across tasks (cross-task score < 0 for more than half of the algorithms run); "
        f"judged by the median off-diagonal cell instead of the mean, in {int(median.sum())} "
        f"of {n}.",
        f"In the default variant ({default['variant']}) {int(default['below_zero'])} of "
        f"{int(default['algorithms'])} algorithms score below zero across tasks; its best is "
        f"{label(str(default['best_algorithm']))} at {default['best_cross_task_r2']:.2f}% "
        f"(the paper's best: {paper_best} {paper_best_score:.2f}%).",
        f"The highest cross-task score of any algorithm in any variant is "
        f"{top['cross_task_r2']:.2f}% ({label(str(top['algorithm']))}, {top['variant']}); "
        f"{int(reach.sum())} of {len(table)} (variant, algorithm) scores reach the lowest "
        f"published score ({min(published.values()):.2f}%).",
        *closest_text(variants),
        f"Kendall tau with the published ranking is {_range(tau)} across variants (median "
        f"{tau.median():.2f}); positive in {int((tau > 0).sum())} of {n}.",
    ]
    for effect in data.effects.itertuples(index=False):
        sentences.append(
            f"{effect.axis} {effect.reference} -> {effect.value}: the within-task R² changes "
            f"by a median of {_points(effect.median_within_change)} points and the "
            f"cross-task score by {_points(effect.median_cross_change)} points, over "
            f"{effect.pairs} variant(s) that differ from another only in {effect.axis}."
        )
    return sentences + _output_sentences(data) + _shift_sentences(data)


def _output_sentences(data: SensitivityOutputs) -> list[str]:
    rows = data.output_r2[data.output_r2["variant"] == data.default["variant"]]
    if rows.empty:
        return []
    grouped = rows.groupby("output", sort=False)
    algorithms = grouped.size()
    positive = grouped["cross_task_r2"].apply(lambda s: int((s > 0).sum()))
    within = grouped["within_task_r2"].median()
    predictable = [o for o in positive.index if positive[o] > algorithms[o] / 2]
    unpredictable = [o for o in positive.index if o not in predictable]
    return [
        "Per output in the default variant, outputs with a cross-task R² above 0 for most "
        f"algorithms: {', '.join(predictable) or 'none'}; the others: "
        f"{', '.join(unpredictable) or 'none'}. Median within-task R² per output: "
        + ", ".join(f"{o} {v:.1f}%" for o, v in within.items())
        + "."
    ]


def _shift_sentences(data: SensitivityOutputs) -> list[str]:
    selection = data.default["selection"]
    shift = data.shift[data.shift["selection"] == selection]
    if shift.empty:
        return []
    per_input = (
        shift.groupby("input", sort=False)["out_of_range"].mean().sort_values(ascending=False)
    )
    smd = shift.assign(a=shift["smd"].abs()).groupby("input", sort=False)["a"].mean()
    pairs = shift.groupby(["participant", "home_task", "test_task"]).ngroups
    first, second = per_input.index[0], per_input.index[min(1, len(per_input) - 1)]
    sentences = [
        f"Input shift ({selection} samples, {pairs} participant x task pairs): destination "
        f"samples fall outside the home task's range most often for {first} "
        f"({per_input[first]:.0%} on average) and {second} ({per_input[second]:.0%}), least "
        f"often for {per_input.index[-1]} ({per_input.iloc[-1]:.0%}); the largest mean "
        f"|standardized mean difference| is {smd.idxmax()}'s ({smd.max():.2f})."
    ]
    rho = data.correlation[
        (data.correlation["variant"] == data.default["variant"])
        & (data.correlation["measure"] == "out_of_range")
    ].dropna(subset=["rho"])
    if not rho.empty:
        significant = rho[(rho["p_value"] < ALPHA)]
        sentences.append(
            f"Across those pairs, Spearman's rho between the out-of-range fraction and the "
            f"default variant's transfer R² is negative for {int((rho['rho'] < 0).sum())} of "
            f"{len(rho)} algorithms (rho {_range(rho['rho'])}; p < {ALPHA:g} for "
            f"{len(significant)} of the {len(rho)})."
        )
    return sentences


def grid_text(data: SensitivityOutputs) -> str:
    """What the grid was: its variants, the values of each axis, the shared unit store."""
    values = {axis: ", ".join(map(str, pd.unique(data.variants[axis]))) for axis in AXES}
    units = data.record.get("units", {})
    return (
        f"The study was run as {len(data.variants)} variants, each a normal study of the "
        "same data and algorithms with other evaluation choices ("
        + "; ".join(f"{axis}: {v}" for axis, v in values.items())
        + "); the grid is the union of the blocks of the sensitivity config, so not every "
        "combination need be present (the table lists those run). All variants share one "
        f"unit store ({units.get('computed', 'n/a')} units computed and "
        f"{units.get('reused', 'n/a')} reused in the last run, which took "
        f"{data.record.get('wall_seconds', math.nan):.0f} s)."
    )


def restriction_text(data: SensitivityOutputs) -> str:
    """Which variants were restricted (to fit the time budget), and how."""
    restricted = data.variants[data.variants["restricted"] != "none"]
    if restricted.empty:
        return (
            "No variant was restricted: every fit used its whole training fold and every "
            "test set was scored whole."
        )
    kinds = ", ".join(pd.unique(restricted["selection"]))
    how = "; ".join(pd.unique(restricted["restricted"]))
    return (
        f"{len(restricted)} of {len(data.variants)} variants (selection {kinds}) were "
        f"restricted to keep the grid within its time budget: {how}. Their scores are those "
        "of the restricted fits, as each variant's summary.json states."
    )
