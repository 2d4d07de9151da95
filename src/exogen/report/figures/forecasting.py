"""The figure of the forecasting section: median skill against the horizon, within the
home task and across tasks, one line per algorithm (the references dashed, with hollow
markers), one row of panels per reference; readable in greyscale, since algorithms
differ by marker and grey level and references by line style as well."""

from __future__ import annotations

from typing import Any

import matplotlib
import pandas as pd
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from exogen.analysis.forecast import (
    REFERENCE_NAMES,
    STEP_MS,
    is_learned,
    prediction_order,
    reference_order,
)
from exogen.report.figures.style import MARKERS
from exogen.report.labels import label

#: skills below this are drawn at it (a skill of -1 is twice the reference's MSE)
SKILL_FLOOR = -1.0
SCOPES = {"within": "seen: held-out folds", "cross": "unseen tasks"}


def skill_figure(table: pd.DataFrame) -> Figure:
    """Median skill (``skill_table``'s ``within_median`` and ``cross_median``) against the
    horizon: columns (prediction kind, within / across), rows the references."""
    references = reference_order(table)
    columns = [(p, scope) for p in prediction_order(table) for scope in SCOPES]
    figure = Figure(
        figsize=(3.6 * len(columns) + 0.6, 2.8 * len(references) + 1.2), layout="constrained"
    )
    axes = figure.subplots(len(references), len(columns), squeeze=False, sharex=True, sharey=True)
    styles = _styles(list(pd.unique(table["algorithm"])))
    handles: dict[str, Artist] = {}
    for i, reference in enumerate(references):
        for j, (prediction, scope) in enumerate(columns):
            axis = axes[i, j]
            rows = table[(table["reference"] == reference) & (table["prediction"] == prediction)]
            handles |= _panel(axis, rows, f"{scope}_median", styles)
            axis.set_title(f"{prediction}, {SCOPES[scope]}", fontsize=9)
            if j == 0:
                axis.set_ylabel(f"median skill against\n{REFERENCE_NAMES[reference]}", fontsize=8)
            if i == len(references) - 1:
                axis.set_xlabel(f"horizon (steps of {STEP_MS} ms)", fontsize=8)
    _horizon_axis(axes[0, 0], sorted(int(h) for h in table["horizon"].unique()))
    names = [label(a) for a in styles if label(a) in handles]  # the table's order
    figure.legend(
        [handles[n] for n in names], names, loc="outside lower center", ncol=min(len(names), 6)
    )
    figure.suptitle(
        f"Skill = 1 - MSE / MSE of the reference (0: no better; below {SKILL_FLOOR:g} drawn "
        f"at {SKILL_FLOOR:g})",
        fontsize=10,
    )
    return figure


def _styles(algorithms: list[str]) -> dict[str, dict[str, Any]]:
    """Per algorithm: a grey level, a marker; a reference dashed with a hollow marker."""
    cmap = matplotlib.colormaps["viridis"]
    count = max(len(algorithms) - 1, 1)
    styles = {}
    for k, algorithm in enumerate(algorithms):
        learned = is_learned(algorithm)
        styles[algorithm] = {
            "color": cmap(0.8 * k / count),
            "marker": MARKERS[k % len(MARKERS)],
            "linestyle": "-" if learned else "--",
            "fillstyle": "full" if learned else "none",
        }
    return styles


def _panel(
    axis: Axes, rows: pd.DataFrame, column: str, styles: dict[str, dict[str, Any]]
) -> dict[str, Artist]:
    """One line per algorithm; returns its legend handles by label."""
    handles: dict[str, Artist] = {}
    for algorithm, own in rows.groupby("algorithm", sort=False):
        own = own.dropna(subset=[column]).sort_values("horizon")
        if own.empty:
            continue
        (line,) = axis.plot(
            own["horizon"].to_numpy(float),
            own[column].clip(lower=SKILL_FLOOR).to_numpy(float),
            linewidth=1.2,
            markersize=5,
            label=label(str(algorithm)),
            **styles[str(algorithm)],
        )
        handles[str(line.get_label())] = line
    axis.axhline(0.0, color="black", linewidth=0.7)
    axis.set_ylim(SKILL_FLOOR - 0.05, 1.05)
    axis.grid(alpha=0.3)
    return handles


def _horizon_axis(axis: Axes, horizons: list[int]) -> None:
    """A logarithmic horizon axis labelled with the horizons of the table (shared)."""
    axis.set_xscale("log")
    axis.set_xticks(horizons, [str(h) for h in horizons])
    axis.xaxis.set_minor_locator(NullLocator())
    if len(horizons) == 1:
        axis.set_xlim(horizons[0] / 2, horizons[0] * 2)
