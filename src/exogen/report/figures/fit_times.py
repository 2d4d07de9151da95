"""How long models take: the seconds per fit and per prediction of every algorithm
(median, mean and range over every fit, ``scores.timings``), and our mean fit times
beside the paper's, as paired bars on a log axis (our scores beside the paper's are the
headline figure, ``headline``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from exogen.report.figures.headline import OURS_COLOUR, PAPER_COLOUR
from exogen.report.labels import label


def paper_fit_times_figure(fit_times: pd.DataFrame) -> Figure:
    """Mean fit time per model (s, log axis), ours hatched beside the paper's;
    ``fit_times`` is the fit-time comparison's table (algorithm, ours_s, paper_s)."""
    figure = Figure(figsize=(6.4, 3.4), layout="constrained")
    axis = figure.subplots()
    x = np.arange(len(fit_times))
    ours = fit_times["ours_s"].to_numpy(float)
    style: dict[str, Any] = {"edgecolor": "black", "linewidth": 0.6}
    axis.bar(x - 0.2, ours, 0.4, label="ours", color=OURS_COLOUR, hatch="///", **style)
    axis.bar(
        x + 0.2,
        fit_times["paper_s"].to_numpy(float),
        0.4,
        label="paper",
        color=PAPER_COLOUR,
        **style,
    )
    for k, value in enumerate(ours):
        if not math.isnan(value):
            axis.annotate(
                format(value, ".3g"),
                (k - 0.2, value),
                ha="center",
                va="bottom",
                fontsize=7,
                xytext=(0, 2),
                textcoords="offset points",
            )
    axis.set_xticks(x, fit_times["algorithm"])
    axis.set_ylabel("mean fit time per model (s)")
    axis.set_yscale("log")
    axis.set_ylim(top=axis.get_ylim()[1] * 6)  # headroom for the legend and the labels
    axis.grid(axis="y", alpha=0.3)
    axis.legend(fontsize=8, ncol=2, loc="upper right")
    axis.set_title("Fit time per model: ours vs paper (no bar: not run)", fontsize=10)
    return figure


#: the panels of the timing figure: the ``scores.timings`` table of each, and its title
MEASURES = {"fit": "seconds per fit", "predict": "seconds per prediction (model x test task)"}


def timing_figure(tables: dict[str, pd.DataFrame]) -> Figure:
    """One panel per measure in ``tables`` (``fit``, and ``predict`` when recorded), each a
    ``scores.timings`` table: per algorithm, its range over every fit (a line from min to
    max), its median (a dot, labelled) and its mean (a diamond), on a log axis."""
    figure = Figure(figsize=(4.8 * len(tables), 0.4 * _rows(tables) + 1.5), layout="constrained")
    axes = figure.subplots(1, len(tables), squeeze=False)[0]
    for axis, (measure, table) in zip(axes, tables.items(), strict=True):
        y = np.arange(len(table))
        axis.hlines(y, table["min"], table["max"], color="0.45", linewidth=2, label="min to max")
        axis.plot(table["median"], y, "o", color=OURS_COLOUR, label="median")
        axis.plot(
            table["mean"], y, "D", color="black", markersize=4, fillstyle="none", label="mean"
        )
        for k, value in enumerate(table["median"].to_numpy(float)):
            axis.annotate(
                format(value, ".3g"),
                (value, k),
                xytext=(0, 5),
                textcoords="offset points",
                ha="center",
                fontsize=7,
            )
        axis.set_yticks(y, [label(a) for a in table["algorithm"]])
        axis.set_ylim(len(table) - 0.5, -0.9)  # first on top, room for its label
        _whole_decades(axis, table)
        axis.set_xlabel(f"{MEASURES[measure]} (log scale)")
        axis.grid(axis="x", alpha=0.3)
        axis.set_title(MEASURES[measure].capitalize(), fontsize=10)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8)
    return figure


def _whole_decades(axis: Axes, table: pd.DataFrame) -> None:
    """A log axis from the decade below the fastest time to the one above the slowest,
    labelled at the decades only (minor labels crowd a range of one decade)."""
    low = float(table["min"].where(table["min"] > 0).min())
    high = float(table["max"].max())
    axis.set_xscale("log")
    if math.isfinite(low) and math.isfinite(high) and high > 0:
        first = math.floor(math.log10(low))
        axis.set_xlim(10.0**first, 10.0 ** max(math.ceil(math.log10(high)), first + 1))
    axis.xaxis.set_minor_formatter(NullFormatter())


def _rows(tables: dict[str, pd.DataFrame]) -> int:
    return max(len(table) for table in tables.values())
