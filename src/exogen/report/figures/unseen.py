"""The unseen-task answer as a figure: skill against constant velocity on each task a
model never saw, per model, one panel per horizon (and prediction kind).

Each bar is the median over the participants of one model's skill on one held-out task;
its whisker spans the lowest to the highest participant. A dashed line per model marks
its median over every cell (the headline number), and the line at 0 is constant velocity
itself. Bars below -LOWEST are clipped (their labels keep the value), so that one task
where constant velocity's error is tiny does not flatten the others.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from exogen.analysis.findings import MILLISECONDS_PER_STEP
from exogen.analysis.matrices import task_order
from exogen.report.figures.style import MARKERS

#: skill below this is clipped in the drawing
LOWEST = 1.0
_COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00")
_HATCHES = ("", "///", "...", "xxx", "\\\\\\", "+++")


def unseen_skill_figure(table: pd.DataFrame, cells: pd.DataFrame, labels: dict[str, str]) -> Figure:
    """``table``: ``analysis.unseen_tasks.per_task``; ``cells``: the cells it came from
    (for each model's overall median); ``labels``: how each model is named."""
    panels = list(table.groupby(["horizon", "prediction"], sort=True).groups)
    figure = Figure(figsize=(6.4, 2.5 * len(panels) + 0.6), layout="constrained")
    axes = np.atleast_1d(figure.subplots(len(panels), 1, squeeze=False)[:, 0])
    for axis, where in zip(axes, panels, strict=True):
        _panel(axis, table, cells, labels, where)
    axes[0].legend(fontsize=7, ncol=3, loc="lower left", bbox_to_anchor=(0.0, 1.12), frameon=False)
    axes[-1].set_xlabel("task never seen in training (median over participants; whiskers: range)")
    return figure


def _panel(
    axis: Axes,
    table: pd.DataFrame,
    cells: pd.DataFrame,
    labels: dict[str, str],
    where: tuple[int, str],
) -> None:
    """One horizon and prediction kind: a group of bars per task, one bar per model."""
    horizon, prediction = where
    models = list(dict.fromkeys(table["model"]))
    tasks = task_order(set(table["task"]))
    panel = table[(table["horizon"] == horizon) & (table["prediction"] == prediction)]
    here = cells[(cells["horizon"] == horizon) & (cells["prediction"] == prediction)]
    width = 0.8 / len(models)
    for k, model in enumerate(models):
        rows = panel[panel["model"] == model].set_index("task").reindex(tasks)
        x = np.arange(len(tasks)) + (k - (len(models) - 1) / 2) * width
        shown = np.maximum(rows["median"].to_numpy(float), -LOWEST)
        colour = _COLOURS[k % len(_COLOURS)]
        axis.bar(
            x,
            shown,
            width,
            color=colour,
            hatch=_HATCHES[k % len(_HATCHES)],
            edgecolor="black",
            linewidth=0.5,
            label=labels.get(model, model),
        )
        low = np.maximum(rows["low"].to_numpy(float), -LOWEST)
        high = np.maximum(rows["high"].to_numpy(float), -LOWEST)
        axis.errorbar(
            x,
            shown,
            yerr=[shown - low, high - shown],
            fmt="none",
            ecolor="black",
            elinewidth=0.7,
            capsize=2,
        )
        overall = here.loc[here["model"] == model, "skill"].median()
        axis.axhline(
            overall,
            color=colour,
            linestyle="--",
            linewidth=1,
            marker=MARKERS[k % len(MARKERS)],
            markevery=[0],
        )
    _frame(axis, panel, tasks, where)


def _frame(axis: Axes, panel: pd.DataFrame, tasks: list[str], where: tuple[int, str]) -> None:
    """The panel's axes: the line of constant velocity, the tasks, the limits, the title."""
    axis.axhline(0, color="black", linewidth=0.8)
    axis.set_xticks(np.arange(len(tasks)), tasks)
    top = min(1.0, max(0.3, float(np.nanmax(panel["high"])))) * 1.15
    bottom = max(-LOWEST, min(-0.1, float(np.nanmin(panel["low"])))) * 1.1
    axis.set_ylim(bottom, top)
    axis.set_ylabel("skill vs constant velocity")
    horizon, prediction = where
    axis.set_title(
        f"{int(horizon) * MILLISECONDS_PER_STEP} ms ahead ({prediction}): 0 = constant "
        "velocity, 1 = perfect",
        fontsize=9,
        loc="left",
    )
    axis.grid(axis="y", alpha=0.3)
