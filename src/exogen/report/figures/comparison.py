"""Our algorithm scores and fit times beside the paper's, as paired bars.

Scores are drawn clipped at -R2_LIMIT so that one far-negative score does not flatten
the others; every one of our bars is labelled with its true value.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.style import R2_LIMIT


def comparison_figure(scores: pd.DataFrame, fit_times: pd.DataFrame) -> Figure:
    """Left: scores (%), ours hatched beside the paper's; right: mean fit time per model
    (s, log axis). ``scores`` and ``fit_times`` are the comparisons' tables."""
    figure = Figure(figsize=(11.0, 3.8), layout="constrained")
    left, right = figure.subplots(1, 2)
    for axis, table, ours, paper, unit, spec in (
        (left, scores, "ours", "paper", "score (%)", ".1f"),
        (right, fit_times, "ours_s", "paper_s", "mean fit time (s)", ".3g"),
    ):
        x = np.arange(len(table))
        values = table[ours].to_numpy(float)
        shown = np.maximum(values, -R2_LIMIT) if axis is left else values
        style = {"edgecolor": "black", "linewidth": 0.6}
        axis.bar(x - 0.2, shown, 0.4, label="ours", color="0.35", hatch="///", **style)
        axis.bar(x + 0.2, table[paper].to_numpy(float), 0.4, label="paper", color="0.85", **style)
        for k, (value, height) in enumerate(zip(values, shown, strict=True)):
            if not math.isnan(value):
                axis.annotate(
                    format(value, spec),
                    (k - 0.2, max(height, 0)),
                    ha="center",
                    va="bottom",
                    fontsize=7,
                    xytext=(0, 2),
                    textcoords="offset points",
                )
        axis.set_xticks(x, table["algorithm"])
        axis.set_ylabel(unit)
        axis.grid(axis="y", alpha=0.3)
        axis.legend(fontsize=8, ncol=2, loc="upper right")
    right.set_yscale("log")
    # headroom above the tallest bar for the legend and the value labels
    left.set_ylim(top=max(left.get_ylim()[1], 1.0) * 1.3)
    right.set_ylim(top=right.get_ylim()[1] * 6)
    left.axhline(0, color="black", linewidth=0.6)
    left.set_title(
        f"Scores: ours vs paper (bars clipped at -{R2_LIMIT:g}; no bar: not run)", fontsize=10
    )
    right.set_title("Fit time per model: ours vs paper", fontsize=10)
    return figure
