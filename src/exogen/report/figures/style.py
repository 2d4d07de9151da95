"""What the figures share: the R^2 colour scale, a greyscale-safe style per task, panel
grids, and the annotated heat-map cell.

The colour of an R^2 is clipped to [-R2_LIMIT, R2_LIMIT] while its label keeps the true
value, and a negative value is also marked by line style or hatch, since both ends of the
diverging map print dark grey.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

R2_LIMIT = 100.0
R2_CMAP = "RdBu"
R2_NORM = Normalize(vmin=-R2_LIMIT, vmax=R2_LIMIT)
#: a cell darker than this (|clipped R^2|) gets a white label
_DARK_CELL = 60

_HATCHES = ("///", "\\\\\\", "xxx", "...", "ooo", "+++", "---", "|||")
_LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))
MARKERS = ("o", "s", "^", "v", "D", "X", "P", "*")


@dataclass(frozen=True)
class TaskStyle:
    """How one task is drawn: distinguishable with or without colour."""

    color: tuple[float, float, float, float]
    hatch: str
    linestyle: str | tuple
    marker: str


def task_styles(tasks: list[str]) -> dict[str, TaskStyle]:
    """A style per task, grey levels from a colour map that is monotone in lightness."""
    cmap = matplotlib.colormaps["viridis"]
    count = max(len(tasks) - 1, 1)
    return {
        task: TaskStyle(
            cmap(0.9 * i / count),
            _HATCHES[i % len(_HATCHES)],
            _LINESTYLES[i % len(_LINESTYLES)],
            MARKERS[i % len(MARKERS)],
        )
        for i, task in enumerate(tasks)
    }


def panel_grid(count: int, columns: int, size: tuple[float, float]) -> tuple[Figure, list[Axes]]:
    """``count`` panels in rows of ``columns``; unused cells of the grid are removed."""
    columns = max(1, min(columns, count))
    rows = max(1, math.ceil(count / columns))
    figure = Figure(figsize=(size[0] * columns, size[1] * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False)
    flat = list(axes.ravel())
    for extra in flat[count:]:
        extra.remove()
    return figure, flat[:count]


def r2_text(value: float) -> str:
    """An R^2 label for a bar, keeping the true value."""
    if abs(value) < 1000:
        return f"{value:.1f}"
    return f"{value:.0f}" if abs(value) < 1e5 else f"{value:.2e}"


#: compact magnitudes of the cell and edge labels
_MAGNITUDES = ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k"))


def compact_r2_text(value: float) -> str:
    """An R^2 label for a matrix cell or a graph edge, at most 6 characters, so that
    neighbouring cells never run into each other: one decimal below 1000, beyond it the
    thousands, millions, ... (``-1.5k``, ``-91k``, ``-390k``, ``-2.5M``); the tables
    keep the exact values."""
    if abs(value) < 999.95:
        return f"{value:.1f}"
    for size, suffix in _MAGNITUDES:
        scaled = abs(value) / size
        if 0.9995 <= scaled < 999.5:
            return f"{value / size:.{1 if scaled < 9.95 else 0}f}{suffix}"
    return f"{value:.0e}"


def r2_colour(value: float) -> tuple[float, float, float, float]:
    return matplotlib.colormaps[R2_CMAP](R2_NORM(float(np.clip(value, -R2_LIMIT, R2_LIMIT))))


def r2_colourbar(figure: Figure, axes: list[Axes]) -> None:
    mappable = ScalarMappable(norm=R2_NORM, cmap=R2_CMAP)
    bar = figure.colorbar(mappable, ax=axes, shrink=0.8, pad=0.02)
    bar.set_label("R² (%), colour clipped to [-100, 100]; negative: dashed / hatched")


def annotated_cells(
    axis: Axes, values: np.ndarray, fontsize: float, aspect: Literal["equal", "auto"] | None
) -> None:
    """An R^2 heat-map: colour clipped, every cell labelled with its true value (``n/a``
    when missing), negative cells hatched."""
    axis.imshow(np.clip(values, -R2_LIMIT, R2_LIMIT), cmap=R2_CMAP, norm=R2_NORM, aspect=aspect)
    for (i, j), value in np.ndenumerate(values):
        if math.isnan(value):
            text, colour = "n/a", "black"
        else:
            text = compact_r2_text(value)
            dark = abs(np.clip(value, -R2_LIMIT, R2_LIMIT)) > _DARK_CELL
            colour = "white" if dark else "black"
        if value < 0:
            axis.add_patch(
                Rectangle(
                    (j - 0.5, i - 0.5), 1, 1, fill=False, hatch="///", edgecolor="0.35", linewidth=0
                )
            )
        axis.text(j, i, text, ha="center", va="center", fontsize=fontsize, color=colour)
