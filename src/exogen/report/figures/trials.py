"""Fig. 3 analogue: elbow angle and angular velocity per task, the mean over a task's
trials with its 99% band (the Student t interval of the mean over trials)."""

from __future__ import annotations

import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from scipy.stats import t as student_t

from exogen.analysis.matrices import task_order
from exogen.report.figures.style import TaskStyle, task_styles

CONFIDENCE = 0.99
TRIAL_COLUMNS = {"elbow_angle": "elbow angle", "elbow_velocity": "elbow angular velocity"}


def trials_figure(trials: pd.DataFrame) -> Figure:
    """Mean and 99% band over trials of elbow angle and velocity per task, one column of
    panels per participant."""
    people = sorted(trials["participant"].unique())
    columns = [c for c in TRIAL_COLUMNS if c in set(trials["column"])]
    styles = task_styles(task_order(set(trials["task"])))
    figure = Figure(figsize=(4.6 * len(people), 3.4 * len(columns)), layout="constrained")
    grid = figure.subplots(len(columns), len(people), squeeze=False, sharex=True)
    for col, person in enumerate(people):
        for row, column in enumerate(columns):
            axis = grid[row][col]
            rows = trials[(trials["participant"] == person) & (trials["column"] == column)]
            for task, style in styles.items():
                _task_curve(axis, rows[rows["task"] == task], task, style)
            axis.set_title(f"participant {person}: {TRIAL_COLUMNS[column]}", fontsize=9)
            axis.grid(alpha=0.3)
            if row == len(columns) - 1:
                axis.set_xlabel("normalised time")
            if col == 0:
                axis.set_ylabel("deg" if column == "elbow_angle" else "deg/s")
    grid[0][0].legend(title="task", fontsize=7, ncol=2)
    figure.suptitle("Elbow angle and angular velocity per task: mean and 99% band over trials")
    return figure


def _task_curve(axis: Axes, rows: pd.DataFrame, task: str, style: TaskStyle) -> None:
    """One task's mean curve over normalised time and, with two trials or more, its band."""
    series = rows.pivot_table(index="point", columns="trial", values="value")
    if series.empty:
        return
    x = series.index.to_numpy(float)
    x = x / x.max() if x.max() > 0 else x
    mean = series.mean(axis=1).to_numpy()
    n = series.shape[1]
    axis.plot(
        x,
        mean,
        color=style.color,
        linestyle=style.linestyle,
        marker=style.marker,
        markevery=max(len(x) // 8, 1),
        markersize=4,
        linewidth=1.3,
        label=task,
    )
    if n > 1:
        half = student_t.ppf(0.5 + CONFIDENCE / 2, n - 1) * series.std(axis=1) / n**0.5
        axis.fill_between(x, mean - half, mean + half, color=style.color, alpha=0.18, linewidth=0)
