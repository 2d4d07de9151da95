"""Figs. 5 and 6 analogues: task generalizability G as bars, within each algorithm and
averaged over the algorithms; a task's bar keeps its hatch in every panel."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from exogen.analysis.matrices import task_order
from exogen.report.figures.style import TaskStyle, panel_grid, task_styles
from exogen.report.labels import label


def _bars(
    axis: Axes,
    names: list[str],
    values: list[float],
    styles: dict[str, TaskStyle],
    spec: str = ".1f",
) -> None:
    for k, (name, value) in enumerate(zip(names, values, strict=True)):
        style = styles[name]
        axis.bar(
            k,
            value,
            color=style.color,
            hatch=style.hatch,
            edgecolor="black",
            linewidth=0.6,
            alpha=0.85,
        )
        axis.annotate(
            format(value, spec),
            (k, value),
            ha="center",
            va="bottom",
            fontsize=7,
            xytext=(0, 2),
            textcoords="offset points",
        )
    axis.set_xticks(range(len(names)), names)
    axis.grid(axis="y", alpha=0.3)


def threshold_figure(generalizability: pd.DataFrame, threshold: float) -> Figure:
    """Fig. 5: G(task) within each algorithm, one panel per algorithm."""
    styles = task_styles(list(generalizability.columns))
    figure, axes = panel_grid(len(generalizability.index), 3, (4.2, 3.2))
    top = max(float(np.nanmax(generalizability.to_numpy(float), initial=0.0)), 1.0) * 1.15
    for axis, (algorithm, row) in zip(axes, generalizability.iterrows(), strict=True):
        _bars(axis, list(row.index), row.to_list(), styles)
        axis.set_ylim(0, top)
        axis.set_title(label(algorithm), fontsize=10)
        axis.set_ylabel("G (%)")
    figure.suptitle(f"Task generalizability within each algorithm (R² threshold {threshold:g}%)")
    return figure


def task_ranking_figure(ranking: pd.DataFrame, threshold: float) -> Figure:
    """Fig. 6: mean G over the algorithms per task, best first."""
    figure = Figure(figsize=(6.4, 3.6), layout="constrained")
    axis = figure.subplots()
    names = ranking["task"].to_list()
    _bars(axis, names, ranking["mean_G"].to_list(), task_styles(task_order(names)))
    axis.set_ylabel("mean G over algorithms (%)")
    axis.set_title(f"Algorithm-agnostic task generalizability (threshold {threshold:g}%)")
    return figure
