"""The few-shot curve: the score on a new task against how many of its samples were added
to training, one line per algorithm and way of using them (refitted or adapted online)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.style import task_styles
from exogen.report.labels import label


def mean_curve(curve: pd.DataFrame) -> pd.DataFrame:
    """The curve averaged over participants and task pairs: per algorithm, prediction
    and shot count, the mean score (``value``)."""
    keys = ["algorithm", "prediction", "shots"]
    return curve.groupby(keys, sort=False)["value"].mean().reset_index()


def few_shot_figure(curve: pd.DataFrame, metric_label: str, target: float) -> Figure:
    """Mean score against the shot count (symmetric-log axis, so 0 shots shows), with
    the target as a dotted line; a line's style and marker tell it without colour."""
    mean = mean_curve(curve)
    lines = list(mean.groupby(["algorithm", "prediction"], sort=False))
    styles = task_styles([f"{a} {p}" for (a, p), _ in lines])
    figure, axis = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    for (algorithm, prediction), rows in lines:
        style = styles[f"{algorithm} {prediction}"]
        axis.plot(
            rows["shots"],
            rows["value"],
            color=style.color,
            linestyle=style.linestyle,
            marker=style.marker,
            label=f"{label(str(algorithm))} ({prediction})",
        )
    axis.axhline(target, color="black", linestyle=":", linewidth=0.8, label=f"target {target:g}")
    axis.set_xscale("symlog", linthresh=10)
    axis.set_xlabel("samples of the new task added to training")
    axis.set_ylabel(metric_label)
    axis.legend(fontsize=7, loc="best")
    return figure


def few_shot_alt(curve: pd.DataFrame, metric_label: str) -> str:
    """What the figure shows, in words: each line's mean score at each shot count."""
    parts = [
        f"{label(str(algorithm))} ({prediction}): "
        + ", ".join(f"{int(r.shots)} shots {r.value:.2f}" for r in rows.itertuples())
        for (algorithm, prediction), rows in mean_curve(curve).groupby(
            ["algorithm", "prediction"], sort=False
        )
    ]
    return f"Line chart of the mean {metric_label} on a new task against its samples added: " + (
        "; ".join(parts) + "."
    )
