"""Our mean fit times beside the paper's, as paired bars on a log axis (our scores beside
the paper's are the headline figure, ``headline``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.headline import OURS_COLOUR, PAPER_COLOUR


def comparison_figure(fit_times: pd.DataFrame) -> Figure:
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
