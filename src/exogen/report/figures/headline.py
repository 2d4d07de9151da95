"""The report's headline figure, beside the findings: each algorithm's cross-task score,
ours beside the paper's, as horizontal bars.

Ours are dark blue and hatched, the paper's light orange (Okabe-Ito colours, told apart
by lightness and hatch in greyscale too). A bar is clipped at -R2_LIMIT so that one far
negative score does not flatten the others; its label keeps the true value.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.style import R2_LIMIT, r2_text

OURS_COLOUR, PAPER_COLOUR = "#0072B2", "#E69F00"


def headline_figure(table: pd.DataFrame) -> Figure:
    """``table``: ``analysis.findings.headline_table`` (algorithm, cross_task_r2, paper)."""
    figure = Figure(figsize=(5.4, 0.42 * len(table) + 1.3), layout="constrained")
    axis = figure.subplots()
    y = np.arange(len(table))
    ours = table["cross_task_r2"].to_numpy(float)
    shown = np.maximum(ours, -R2_LIMIT)
    style: dict[str, Any] = {"height": 0.38, "edgecolor": "black", "linewidth": 0.6}
    axis.barh(y - 0.2, shown, color=OURS_COLOUR, hatch="///", label="ours", **style)
    axis.barh(y + 0.2, table["paper"].to_numpy(float), color=PAPER_COLOUR, label="paper", **style)
    for k, value in enumerate(ours):
        if not math.isnan(value):
            axis.annotate(
                r2_text(value),
                (max(shown[k], 0.0), k - 0.2),
                xytext=(3, 0),
                textcoords="offset points",
                va="center",
                fontsize=7,
            )
    axis.set_yticks(y, table["algorithm"])
    axis.invert_yaxis()
    axis.axvline(0, color="black", linewidth=0.7)
    axis.set_xlim(min(float(np.nanmin(shown, initial=0.0)) * 1.1, -5.0), 100.0)
    axis.set_xlabel(f"cross-task score (mean transfer R², %); bars clipped at -{R2_LIMIT:g}")
    axis.grid(axis="x", alpha=0.3)
    axis.legend(fontsize=8, ncol=2, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False)
    axis.set_title("Cross-task scores: ours and the paper's", fontsize=10, loc="left")
    return figure
