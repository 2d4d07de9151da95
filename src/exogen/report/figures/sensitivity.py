"""The figures of the sensitivity section: the scores of every variant and algorithm
beside the paper's, and the input shift between tasks against the transfer R^2."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from exogen.analysis.diagnosis import pair_shift
from exogen.analysis.matrices import cell_means
from exogen.analysis.published import ALGORITHM_SCORES
from exogen.report.figures.style import MARKERS, R2_CMAP, R2_LIMIT, R2_NORM, annotated_cells
from exogen.report.labels import label
from exogen.report.sensitivity_data import score_matrix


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


def _heat_panel(axis: Axes, matrix: pd.DataFrame, title: str) -> None:
    annotated_cells(axis, matrix.to_numpy(float), fontsize=6, aspect="auto")
    axis.set_xticks(range(len(matrix.columns)), matrix.columns, fontsize=8)
    axis.set_yticks(range(len(matrix.index)), matrix.index, fontsize=7)
    axis.set_title(title, fontsize=9)


def shift_figure(
    shift: pd.DataFrame, results: pd.DataFrame, inputs: list[str], rho: pd.DataFrame
) -> Figure:
    """Left: per input, the mean fraction of destination samples outside the home task's
    range (bars) and the mean |SMD| (dots, right axis), over the participant x task pairs.
    Right: per pair, the out-of-range fraction (over ``inputs``) against the transfer R^2
    of each algorithm, y clipped at -100, Spearman rho in the legend."""
    figure = Figure(figsize=(12.0, 4.2), layout="constrained")
    left, right = figure.subplots(1, 2)
    _shift_per_input(left, shift)
    _shift_against_transfer(right, pair_shift(shift, inputs)["out_of_range"], results, rho)
    return figure


def _shift_per_input(axis: Axes, shift: pd.DataFrame) -> None:
    per_input = shift.assign(abs_smd=shift["smd"].abs()).groupby("input", sort=False)
    names = list(per_input.groups)
    fraction = per_input["out_of_range"].mean().reindex(names)
    smd = per_input["abs_smd"].mean().reindex(names)
    x = np.arange(len(names))
    axis.bar(x, fraction.to_numpy(float), color="0.6", edgecolor="black", hatch="//", linewidth=0.6)
    axis.set_xticks(x, names, rotation=60, ha="right", fontsize=7)
    axis.set_ylabel("fraction of destination samples\noutside the home range (bars)")
    axis.set_ylim(0, 1)
    twin = axis.twinx()
    twin.plot(x, smd.to_numpy(float), "ko", markersize=4)
    twin.set_ylabel("mean |standardized mean difference| (dots)")
    axis.set_title("Input shift between home and destination task", fontsize=9)


def _shift_against_transfer(
    axis: Axes, pairs: pd.Series, results: pd.DataFrame, rho: pd.DataFrame
) -> None:
    """One point per (participant, home, destination) pair and algorithm."""
    cells = cell_means(results, "r2")
    cells = cells[cells["home_task"] != cells["test_task"]]
    cmap = matplotlib.colormaps["viridis"]
    algorithms = list(pd.unique(cells["algorithm"]))
    for k, algorithm in enumerate(algorithms):
        own = cells[cells["algorithm"] == algorithm].set_index(
            ["participant", "home_task", "test_task"]
        )["value"]
        joined = pd.concat([pairs, own.rename("r2")], axis=1, join="inner")
        found = rho[(rho["algorithm"] == algorithm) & (rho["measure"] == "out_of_range")]
        value = float(found["rho"].iloc[0]) if len(found) else math.nan
        axis.scatter(
            joined["out_of_range"],
            np.maximum(joined["r2"], -R2_LIMIT),
            marker=MARKERS[k % len(MARKERS)],
            color=cmap(0.9 * k / max(len(algorithms) - 1, 1)),
            s=16,
            alpha=0.8,
            label=f"{label(algorithm)} (rho {value:.2f})",
        )
    axis.axhline(0, color="black", linewidth=0.6)
    axis.set_xlabel("pair's mean out-of-range fraction over the model's inputs")
    axis.set_ylabel(f"transfer R² (%), clipped at -{R2_LIMIT:g}")
    axis.set_title("Shift against transfer, one point per participant x task pair", fontsize=9)
    axis.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
