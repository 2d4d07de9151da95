"""The figure of the planning section: the score on the unrecorded tasks against the
number of recorded tasks, one line per algorithm, its bootstrap interval shaded; a panel
for the mean and one for the worst unrecorded task, the in-sample choice solid and the
held-out (leave-one-participant-out) one dashed. Algorithms differ by marker and grey
level as well as colour, so the figure reads in greyscale."""

from __future__ import annotations

from typing import Literal

import matplotlib
import pandas as pd
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from exogen.analysis.plan_summary import CURVE_SCOPES, UNITS, plan_curves
from exogen.report.figures.style import MARKERS
from exogen.report.labels import label

OBJECTIVE_TITLES = {"mean": "mean over the unrecorded tasks", "worst": "worst unrecorded task"}
LINESTYLES: dict[str, Literal["-", "--"]] = {"pooled": "-", "held_out_pooled": "--"}


def plan_figure(table: pd.DataFrame, metric: str) -> Figure:
    """Score against budget (``plan_curves`` of a plan table), per objective."""
    objectives = [o for o in OBJECTIVE_TITLES if (table["objective"] == o).any()]
    figure = Figure(figsize=(4.2 * len(objectives) + 0.6, 3.8), layout="constrained")
    axes = figure.subplots(1, len(objectives), squeeze=False, sharey=True)[0]
    algorithms = list(dict.fromkeys(table["algorithm"]))
    cmap = matplotlib.colormaps["viridis"]
    colours = {a: cmap(0.85 * k / max(len(algorithms) - 1, 1)) for k, a in enumerate(algorithms)}
    handles: dict[str, Artist] = {}
    for axis, objective in zip(axes, objectives, strict=True):
        curves = plan_curves(table, objective)
        for (algorithm, scope), rows in curves.groupby(["algorithm", "scope"], sort=False):
            rows = rows.sort_values("budget")
            budgets = rows["budget"].to_numpy(float)
            colour = colours[str(algorithm)]
            (line,) = axis.plot(
                budgets,
                rows["score"].to_numpy(float),
                color=colour,
                linestyle=LINESTYLES[str(scope)],
                marker=MARKERS[algorithms.index(algorithm) % len(MARKERS)],
                markersize=5,
                linewidth=1.2,
            )
            low, high = rows["low"].to_numpy(float), rows["high"].to_numpy(float)
            axis.fill_between(budgets, low, high, color=colour, alpha=0.15, linewidth=0)
            handles.setdefault(label(str(algorithm)), line)
        axis.set_title(OBJECTIVE_TITLES[objective], fontsize=9)
        axis.set_xlabel("number of recorded tasks", fontsize=8)
        axis.set_xticks(sorted(int(b) for b in table["budget"].unique()))
        axis.grid(alpha=0.3)
    axes[0].set_ylabel(f"{UNITS[metric][0]} on the unrecorded tasks", fontsize=8)
    scopes = [Line2D([], [], color="grey", linestyle=LINESTYLES[s]) for s in CURVE_SCOPES]
    figure.legend(
        [*handles.values(), *scopes],
        [*handles, *CURVE_SCOPES.values()],
        loc="outside lower center",
        ncol=min(len(handles) + len(scopes), 8),
        fontsize=8,
    )
    return figure
