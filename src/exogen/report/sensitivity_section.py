"""The report section "Does the published result hold?", shown when the study directory
holds the output of ``exogen sensitivity`` (``DIR/sensitivity/``).

It reads only the files that command writes (names in ``exogen.analysis.sensitivity``),
draws the scores of every variant and algorithm and the input shift, and states a
conclusion in which every sentence is computed from those tables: no verdict is written
by hand, so none can contradict the numbers.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from exogen.analysis import sensitivity as files
from exogen.analysis.diagnosis import SHIFT_MEASURES, pair_shift
from exogen.analysis.matrices import cell_means
from exogen.analysis.published import ALGORITHM_SCORES
from exogen.analysis.sensitivity import AXES, closest_text
from exogen.report.document import Bullets, FigureBlock, Paragraph, Section
from exogen.report.figures import R2_CMAP, R2_LIMIT, R2_NORM, label, r2_text
from exogen.report.study import StudyOutputs
from exogen.report.tables import PERCENT, number

if TYPE_CHECKING:
    from exogen.report.build import ReportWriter

TITLE = "Does the published result hold?"
ANCHOR = "sensitivity"
#: p-value below which a correlation is called significant in the text
ALPHA = 0.05


@dataclass(frozen=True)
class SensitivityOutputs:
    """The tables ``exogen sensitivity`` wrote under ``DIR/sensitivity``."""

    table: pd.DataFrame
    variants: pd.DataFrame
    effects: pd.DataFrame
    output_r2: pd.DataFrame
    shift: pd.DataFrame
    correlation: pd.DataFrame
    record: dict[str, Any]

    @property
    def default(self) -> pd.Series:
        return self.variants[self.variants["default"]].iloc[0]


def load_sensitivity(study_dir: Path) -> SensitivityOutputs | None:
    """The sensitivity outputs of a study directory, or None if it has none (or the run
    is not complete: its record file is written last)."""
    folder = Path(study_dir) / files.SENSITIVITY_DIR
    record_path = folder / files.RECORD_FILE
    if not record_path.is_file():
        return None
    return SensitivityOutputs(
        table=pd.read_parquet(folder / files.TABLE_FILE),
        variants=pd.read_csv(folder / files.VARIANTS_CSV),
        effects=pd.read_csv(folder / files.EFFECTS_CSV),
        output_r2=pd.read_csv(folder / files.OUTPUT_SUMMARY_CSV),
        shift=pd.read_parquet(folder / files.SHIFT_FILE),
        correlation=pd.read_csv(folder / files.CORRELATION_CSV),
        record=json.loads(record_path.read_text(encoding="utf-8")),
    )


# ---- figures ------------------------------------------------------------------------------


def score_matrix(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """Variant (rows, table order) x algorithm (columns, paper spelling) of one score."""
    wide = table.pivot(index="variant", columns="algorithm", values=column)
    wide = wide.reindex(index=pd.unique(table["variant"]), columns=pd.unique(table["algorithm"]))
    return wide.rename(columns=label)


def _heat_panel(axis: Axes, matrix: pd.DataFrame, title: str) -> None:
    values = matrix.to_numpy(float)
    axis.imshow(np.clip(values, -R2_LIMIT, R2_LIMIT), cmap=R2_CMAP, norm=R2_NORM, aspect="auto")
    for (i, j), value in np.ndenumerate(values):
        if math.isnan(value):
            axis.text(j, i, "n/a", ha="center", va="center", fontsize=6)
            continue
        if value < 0:
            axis.add_patch(
                Rectangle(
                    (j - 0.5, i - 0.5), 1, 1, fill=False, hatch="///", edgecolor="0.35", linewidth=0
                )
            )
        shade = abs(np.clip(value, -R2_LIMIT, R2_LIMIT)) > 60
        axis.text(
            j,
            i,
            r2_text(value),
            ha="center",
            va="center",
            fontsize=6,
            color="white" if shade else "black",
        )
    axis.set_xticks(range(len(matrix.columns)), matrix.columns, fontsize=8)
    axis.set_yticks(range(len(matrix.index)), matrix.index, fontsize=7)
    axis.set_title(title, fontsize=9)


def scores_figure(table: pd.DataFrame) -> Figure:
    """Within-task R^2 and cross-task score of every variant (rows) and algorithm
    (columns); the cross-task panel starts with the paper's published scores."""
    within = score_matrix(table, "within_task_r2")
    cross = score_matrix(table, "cross_task_r2")
    paper = pd.DataFrame(
        [[ALGORITHM_SCORES.values.get(name, math.nan) for name in cross.columns]],
        index=["paper (published)"],
        columns=cross.columns,
    )
    unpublished = pd.DataFrame(math.nan, index=paper.index, columns=within.columns)
    rows = len(cross) + 1
    figure = Figure(figsize=(13.0, 1.6 + 0.28 * rows), layout="constrained")
    left, right = figure.subplots(1, 2)
    _heat_panel(left, pd.concat([unpublished, within]), "within-task R² (%), not published")
    _heat_panel(right, pd.concat([paper, cross]), "cross-task score (%)")
    right.set_yticks([])
    bar = figure.colorbar(
        matplotlib.cm.ScalarMappable(norm=R2_NORM, cmap=R2_CMAP), ax=[left, right], shrink=0.6
    )
    bar.set_label("R² (%), colour clipped to [-100, 100]; negative hatched")
    figure.suptitle("Scores per variant and algorithm (rows in the table's order)")
    return figure


def shift_figure(
    shift: pd.DataFrame, results: pd.DataFrame, inputs: list[str], rho: pd.DataFrame
) -> Figure:
    """Left: per input, the mean fraction of destination samples outside the home task's
    range (bars) and the mean |SMD| (dots, right axis), over the participant x task pairs.
    Right: per pair, the out-of-range fraction (over ``inputs``) against the transfer R^2
    of each algorithm, y clipped at -100, Spearman rho in the legend."""
    figure = Figure(figsize=(12.0, 4.2), layout="constrained")
    left, right = figure.subplots(1, 2)
    per_input = shift.assign(abs_smd=shift["smd"].abs()).groupby("input", sort=False)
    names = list(per_input.groups)
    fraction = per_input["out_of_range"].mean().reindex(names)
    smd = per_input["abs_smd"].mean().reindex(names)
    x = np.arange(len(names))
    left.bar(x, fraction.to_numpy(float), color="0.6", edgecolor="black", hatch="//", linewidth=0.6)
    left.set_xticks(x, names, rotation=60, ha="right", fontsize=7)
    left.set_ylabel("fraction of destination samples\noutside the home range (bars)")
    left.set_ylim(0, 1)
    twin = left.twinx()
    twin.plot(x, smd.to_numpy(float), "ko", markersize=4)
    twin.set_ylabel("mean |standardized mean difference| (dots)")
    left.set_title("Input shift between home and destination task", fontsize=9)

    pairs = pair_shift(shift, inputs)["out_of_range"]
    cells = cell_means(results, "r2")
    cells = cells[cells["home_task"] != cells["test_task"]]
    markers = ("o", "s", "^", "v", "D", "X", "P", "*")
    cmap = matplotlib.colormaps["viridis"]
    algorithms = list(pd.unique(cells["algorithm"]))
    for k, algorithm in enumerate(algorithms):
        own = cells[cells["algorithm"] == algorithm].set_index(
            ["participant", "home_task", "test_task"]
        )["value"]
        joined = pd.concat([pairs, own.rename("r2")], axis=1, join="inner")
        found = rho[(rho["algorithm"] == algorithm) & (rho["measure"] == "out_of_range")]
        value = float(found["rho"].iloc[0]) if len(found) else math.nan
        right.scatter(
            joined["out_of_range"],
            np.maximum(joined["r2"], -R2_LIMIT),
            marker=markers[k % len(markers)],
            color=cmap(0.9 * k / max(len(algorithms) - 1, 1)),
            s=16,
            alpha=0.8,
            label=f"{label(algorithm)} (rho {value:.2f})",
        )
    right.axhline(0, color="black", linewidth=0.6)
    right.set_xlabel("pair's mean out-of-range fraction over the model's inputs")
    right.set_ylabel(f"transfer R² (%), clipped at -{R2_LIMIT:g}")
    right.set_title("Shift against transfer, one point per participant x task pair", fontsize=9)
    right.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
    return figure


# ---- generated text -----------------------------------------------------------------------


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
    reach = table["cross_task_r2"] >= min(ALGORITHM_SCORES.values.values())
    tau = variants["kendall_tau"]
    sentences = [
        f"In {int(mostly_negative.sum())} of {n} variants most algorithms score below zero "
        "across tasks (cross-task score < 0 for more than half of the algorithms run); "
        f"judged by the median off-diagonal cell instead of the mean, in {int(median.sum())} "
        f"of {n}.",
        f"In the default variant ({default['variant']}) {int(default['below_zero'])} of "
        f"{int(default['algorithms'])} algorithms score below zero across tasks; its best is "
        f"{label(str(default['best_algorithm']))} at {default['best_cross_task_r2']:.2f}% "
        f"(the paper's best: {max(ALGORITHM_SCORES.values, key=ALGORITHM_SCORES.values.get)} "
        f"{max(ALGORITHM_SCORES.values.values()):.2f}%).",
        f"The highest cross-task score of any algorithm in any variant is "
        f"{top['cross_task_r2']:.2f}% ({label(str(top['algorithm']))}, {top['variant']}); "
        f"{int(reach.sum())} of {len(table)} (variant, algorithm) scores reach the lowest "
        f"published score ({min(ALGORITHM_SCORES.values.values()):.2f}%).",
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
    sentences += _output_sentences(data) + _shift_sentences(data)
    return sentences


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


# ---- the section --------------------------------------------------------------------------


def _grid_text(data: SensitivityOutputs) -> str:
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


def _restriction_text(data: SensitivityOutputs) -> str:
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


def sensitivity_section(study: StudyOutputs, writer: ReportWriter) -> Section | None:
    """The section, or None when the study directory holds no sensitivity results."""
    data = load_sensitivity(study.directory)
    if data is None:
        return None
    section = Section(TITLE, ANCHOR)
    default = data.default
    section.add(
        Paragraph(_grid_text(data)),
        Paragraph(_restriction_text(data)),
        Paragraph("Conclusion, every sentence computed from the tables below:"),
        Bullets(tuple(conclusion(data))),
        writer.figure(
            "sensitivity_scores",
            "Scores per variant and algorithm",
            "Left: within-task R² (held-out folds of the home task). Right: the cross-task "
            "score (mean off-diagonal R² of the participant-averaged transfer matrix, the "
            "paper's graph score), the paper's published scores in the first row. Negative "
            "cells are hatched; labels keep the true values.",
            scores_figure(data.table),
        ),
    )
    summary = data.variants.assign(best_algorithm=data.variants["best_algorithm"].map(label))
    section.add(
        writer.table(
            "sensitivity_variants",
            "Variants: algorithms below zero across tasks, best algorithm, agreement with the "
            "paper (Kendall tau of the ranking, mean absolute difference in points)",
            summary,
            {
                "best_cross_task_r2": PERCENT,
                "mean_within_task_r2": PERCENT,
                "kendall_tau": number(".2f"),
                "kendall_p": number(".3f"),
                "mean_abs_difference": PERCENT,
                "algorithms": number("d"),
                "below_zero": number("d"),
                "median_below_zero": number("d"),
                "algorithms_compared": number("d"),
            },
            index=False,
        ),
        writer.table(
            "sensitivity_cross_task",
            "Cross-task score per variant and algorithm (%)",
            score_matrix(data.table, "cross_task_r2"),
            default=PERCENT,
        ),
        writer.table(
            "sensitivity_within_task",
            "Within-task R² per variant and algorithm (%)",
            score_matrix(data.table, "within_task_r2"),
            default=PERCENT,
        ),
        writer.table(
            "sensitivity_axis_effects",
            "What one choice changes, all else equal (median over variant pairs, points)",
            data.effects,
            {"pairs": number("d"), "algorithm_pairs": number("d")},
            default=number("+.2f"),
            index=False,
        ),
    )
    outputs = data.output_r2[data.output_r2["variant"] == default["variant"]]
    if not outputs.empty:
        wide = outputs.assign(algorithm=outputs["algorithm"].map(label)).pivot(
            index="output", columns="algorithm", values=["within_task_r2", "cross_task_r2"]
        )
        wide = wide.reindex(index=pd.unique(outputs["output"]))
        section.add(
            Paragraph(
                "Diagnosis 1, which outputs are predictable at all: R² per output in the "
                f"default variant ({default['variant']}); the other variants are in "
                f"`sensitivity/{files.OUTPUT_SUMMARY_CSV}`, every participant and task pair "
                f"in `sensitivity/{files.OUTPUT_CELLS_FILE}`."
            ),
            writer.table(
                "sensitivity_output_r2",
                "R² per output, default variant (%): within-task and cross-task",
                wide,
                default=PERCENT,
            ),
        )
    section.add(*_shift_blocks(data, study, writer))
    return section


def _shift_blocks(
    data: SensitivityOutputs, study: StudyOutputs, writer: ReportWriter
) -> list[Paragraph | FigureBlock | Any]:
    default = data.default
    shift = data.shift[data.shift["selection"] == default["selection"]]
    if shift.empty:
        return [Paragraph("No input-shift table was recorded for the default selection.")]
    inputs = _default_inputs(study, shift)
    rho = data.correlation[data.correlation["variant"] == default["variant"]]
    per_input = (
        shift.assign(abs_smd=shift["smd"].abs())
        .groupby("input", sort=False)
        .agg(
            out_of_range_mean=("out_of_range", "mean"),
            out_of_range_max=("out_of_range", "max"),
            smd_mean=("smd", "mean"),
            abs_smd_mean=("abs_smd", "mean"),
        )
    )
    return [
        Paragraph(
            "Diagnosis 2, input shift: per input and (participant, home, destination) pair, "
            "the fraction of destination samples outside the range of the home task's "
            "samples, and the standardized mean difference (destination minus home mean, "
            f"over the pooled standard deviation), on the {default['selection']} samples. "
            "Diagnosis 3: Spearman's rho across pairs between a pair's shift ("
            + "; ".join(f"{k}: {v}" for k, v in SHIFT_MEASURES.items())
            + ") and its transfer R²."
        ),
        writer.figure(
            "sensitivity_shift",
            "Input shift and transfer",
            "Left: mean over pairs per input. Right: each participant x task pair of the "
            "default variant, its out-of-range fraction (over the inputs its models use) "
            "against the transfer R² of each algorithm.",
            shift_figure(shift, study.results, inputs, rho),
        ),
        writer.table(
            "sensitivity_shift",
            f"Input shift per input over the pairs ({default['selection']} samples)",
            per_input,
            {"smd_mean": number(".2f"), "abs_smd_mean": number(".2f")},
            default=number(".3f"),
        ),
        writer.table(
            "sensitivity_shift_correlation",
            "Spearman's rho between shift and transfer R², default variant",
            rho.assign(algorithm=rho["algorithm"].map(label)).drop(columns="variant"),
            {"rho": number(".3f"), "p_value": number(".3g"), "pairs": number("d")},
            index=False,
        ),
    ]


def _default_inputs(study: StudyOutputs, shift: pd.DataFrame) -> list[str]:
    """The inputs of the default variant's models (from its choices), else every input."""
    recorded = (study.provenance or {}).get("choices", {}).get("inputs")
    if isinstance(recorded, list) and recorded:
        return [str(name) for name in recorded]
    return list(pd.unique(shift["input"]))
