"""The threshold analysis over every threshold (``analysis.threshold_sweep``): per
algorithm, the share of its task transfers, and of its held-out scores, with R^2 at or
above each threshold, as step lines; the report's threshold a dashed line.

Drawn whenever the study has transfers, so that a study where none reaches the threshold
(the paper's Fig. 5 then has only empty bars) still shows where they stop counting.
"""

from __future__ import annotations

import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.style import task_styles
from exogen.report.labels import label

#: the two panels: the share column of the sweep and what its cells are
PANELS = (
    ("share", "task transfers (home task → another task)"),
    ("held_out_share", "held-out folds of the home task"),
)


def threshold_sweep_figure(sweep: pd.DataFrame, threshold: float) -> Figure:
    """``sweep``: ``threshold_sweep.reach_sweep``; one line per algorithm in each panel,
    told apart by line style and marker as well as colour."""
    algorithms = list(dict.fromkeys(sweep["algorithm"]))
    styles = task_styles(algorithms)
    figure = Figure(figsize=(9.6, 3.6), layout="constrained")
    axes = figure.subplots(1, len(PANELS), sharey=True)
    for axis, (column, title) in zip(axes, PANELS, strict=True):
        for algorithm in algorithms:
            curve = sweep[sweep["algorithm"] == algorithm]
            style = styles[algorithm]
            axis.step(
                curve["threshold"],
                100.0 * curve[column],
                where="post",
                color=style.color,
                linestyle=style.linestyle,
                marker=style.marker,
                markevery=25,
                markersize=4,
                linewidth=1.2,
                label=label(algorithm),
            )
        axis.axvline(threshold, color="black", linestyle="--", linewidth=0.8)
        axis.annotate(
            f"threshold {threshold:g}%",
            (threshold, 103.0),
            ha="right",
            va="bottom",
            fontsize=7,
            xytext=(-2, 0),
            textcoords="offset points",
        )
        axis.set_xlim(float(sweep["threshold"].min()), float(sweep["threshold"].max()))
        axis.set_ylim(0.0, 110.0)
        axis.set_xlabel("R² threshold (%)")
        axis.set_title(title, fontsize=10)
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("share at or above the threshold (%)")
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside right upper", fontsize=8)
    figure.suptitle("Which transfers reach each R² threshold")
    return figure
