"""The report's figures (matplotlib, Agg): analogues of the paper's Figs. 3-6, heat-maps of
the transfer matrices, and our numbers beside the paper's.

Every figure must survive greyscale print: tasks differ by hatch, line style and marker as
well as by grey level, and a negative R^2 is drawn dashed (edges) or hatched (cells), since
a diverging colour map alone maps both of its ends to dark grey. Colour is clipped to
[-100, 100] so one very negative cell does not wash out the rest; labels show true values.

Figures are built on ``matplotlib.figure.Figure`` directly, never through pyplot, so no
global state or interactive backend is involved (PNG is rendered by Agg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import networkx as nx
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle
from scipy.stats import t as student_t

from exogen.analysis.graphs import HELD_OUT, WEIGHT
from exogen.analysis.matrices import task_order
from exogen.analysis.published import paper_name

R2_LIMIT = 100.0
R2_CMAP = "RdBu"
R2_NORM = Normalize(vmin=-R2_LIMIT, vmax=R2_LIMIT)
CONFIDENCE = 0.99

_HATCHES = ("///", "\\\\\\", "xxx", "...", "ooo", "+++", "---", "|||")
_LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))
_MARKERS = ("o", "s", "^", "v", "D", "X", "P", "*")
TRIAL_COLUMNS = {"elbow_angle": "elbow angle", "elbow_velocity": "elbow angular velocity"}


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
            _MARKERS[i % len(_MARKERS)],
        )
        for i, task in enumerate(tasks)
    }


def label(algorithm: str) -> str:
    """The paper's spelling of an algorithm where it has one."""
    return paper_name(algorithm) or algorithm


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
    """An R^2 label short enough for a graph edge or a cell, keeping the true value."""
    if abs(value) < 1000:
        return f"{value:.1f}"
    return f"{value:.0f}" if abs(value) < 1e5 else f"{value:.2e}"


def _r2_colour(value: float) -> tuple[float, float, float, float]:
    return matplotlib.colormaps[R2_CMAP](R2_NORM(float(np.clip(value, -R2_LIMIT, R2_LIMIT))))


def _r2_colourbar(figure: Figure, axes: list[Axes]) -> None:
    mappable = ScalarMappable(norm=R2_NORM, cmap=R2_CMAP)
    bar = figure.colorbar(mappable, ax=axes, shrink=0.8, pad=0.02)
    bar.set_label("R² (%), colour clipped to [-100, 100]; negative: dashed / hatched")


def trials_figure(trials: pd.DataFrame) -> Figure:
    """Fig. 3 analogue: mean and 99% band over trials of elbow angle and velocity per task,
    one column of panels per participant (band: Student t interval of the trial mean)."""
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
                series = rows[rows["task"] == task].pivot_table(
                    index="point", columns="trial", values="value"
                )
                if series.empty:
                    continue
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
                    axis.fill_between(
                        x, mean - half, mean + half, color=style.color, alpha=0.18, linewidth=0
                    )
            axis.set_title(f"participant {person}: {TRIAL_COLUMNS[column]}", fontsize=9)
            axis.grid(alpha=0.3)
            if row == len(columns) - 1:
                axis.set_xlabel("normalised time")
            if col == 0:
                axis.set_ylabel("deg" if column == "elbow_angle" else "deg/s")
    grid[0][0].legend(title="task", fontsize=7, ncol=2)
    figure.suptitle("Elbow angle and angular velocity per task: mean and 99% band over trials")
    return figure


def _bezier_point(start: np.ndarray, end: np.ndarray, rad: float, t: float) -> np.ndarray:
    """A point on matplotlib's ``arc3`` curve (its quadratic Bezier control point)."""
    middle = (start + end) / 2
    dx, dy = end - start
    control = middle + rad * np.array([dy, -dx])
    return (1 - t) ** 2 * start + 2 * (1 - t) * t * control + t**2 * end


def draw_graph(axis: Axes, graph: nx.DiGraph, title: str) -> None:
    """One generalizability graph: nodes on a circle, curved edges home -> dest with shade
    and width by R^2 (dashed when negative), the value labelled near the home node."""
    nodes = task_order(list(graph.nodes))
    angles = np.pi / 2 - 2 * np.pi * np.arange(len(nodes)) / max(len(nodes), 1)
    position = {n: np.array([np.cos(a), np.sin(a)]) for n, a in zip(nodes, angles, strict=True)}
    rad, node_radius = 0.12, 0.13
    for home, dest, weight in graph.edges(data=WEIGHT):
        # a negative edge keeps a fixed, visible width: thickness means "good" only
        width = 0.5 + 2.5 * min(weight, R2_LIMIT) / R2_LIMIT if weight >= 0 else 1.5
        axis.add_patch(
            FancyArrowPatch(
                position[home],
                position[dest],
                connectionstyle=f"arc3,rad={rad}",
                arrowstyle="-|>",
                mutation_scale=9,
                linewidth=width,
                linestyle="--" if weight < 0 else "-",
                color=_r2_colour(weight),
                shrinkA=14,
                shrinkB=14,
                zorder=1,
            )
        )
        where = _bezier_point(position[home], position[dest], rad, 0.28)
        axis.text(
            *where,
            r2_text(weight),
            fontsize=7,
            ha="center",
            va="center",
            zorder=3,
            bbox={
                "boxstyle": "round,pad=0.1",
                "facecolor": "white",
                "edgecolor": "none",
                "alpha": 0.85,
            },
        )
    for node in nodes:
        axis.add_patch(
            Circle(
                position[node],
                node_radius,
                facecolor="white",
                edgecolor="black",
                linewidth=1.2,
                zorder=2,
            )
        )
        axis.text(
            *position[node], node, ha="center", va="center", fontsize=9, fontweight="bold", zorder=4
        )
        held_out = graph.nodes[node].get(HELD_OUT, math.nan)
        if not math.isnan(held_out):
            axis.text(
                position[node][0] * 1.32,
                position[node][1] * 1.32,
                f"self {held_out:.1f}",
                ha="center",
                va="center",
                fontsize=6,
                zorder=4,
            )
    axis.set_xlim(-1.5, 1.5)
    axis.set_ylim(-1.5, 1.5)
    axis.set_aspect("equal")
    axis.axis("off")
    axis.set_title(title, fontsize=10)


def graphs_figure(graphs: dict[str, nx.DiGraph], scores: dict[str, float]) -> Figure:
    """Fig. 4 analogue: one panel per algorithm, with its score in the title."""
    figure, axes = panel_grid(len(graphs), 3, (6.0, 6.0))
    for axis, (algorithm, graph) in zip(axes, graphs.items(), strict=True):
        draw_graph(axis, graph, f"{label(algorithm)} (score {scores[algorithm]:.2f}%)")
    _r2_colourbar(figure, axes)
    figure.suptitle("Generalizability graphs: R² (%) of the home-task models on each other task")
    return figure


def heatmaps_figure(matrices: dict[str, pd.DataFrame], metric_label: str = "R² (%)") -> Figure:
    """Each algorithm's home x test matrix, values annotated, negative cells hatched."""
    figure, axes = panel_grid(len(matrices), 3, (4.4, 4.0))
    for axis, (algorithm, matrix) in zip(axes, matrices.items(), strict=True):
        values = matrix.to_numpy(float)
        axis.imshow(np.clip(values, -R2_LIMIT, R2_LIMIT), cmap=R2_CMAP, norm=R2_NORM)
        for (i, j), value in np.ndenumerate(values):
            if math.isnan(value):
                text, colour = "n/a", "black"
            else:
                text = r2_text(value)
                colour = "white" if abs(np.clip(value, -R2_LIMIT, R2_LIMIT)) > 60 else "black"
            if value < 0:
                axis.add_patch(
                    Rectangle(
                        (j - 0.5, i - 0.5),
                        1,
                        1,
                        fill=False,
                        hatch="///",
                        edgecolor="0.35",
                        linewidth=0,
                    )
                )
            axis.text(j, i, text, ha="center", va="center", fontsize=7, color=colour)
        axis.set_xticks(range(len(matrix.columns)), matrix.columns)
        axis.set_yticks(range(len(matrix.index)), matrix.index)
        axis.set_xlabel("test task")
        axis.set_ylabel("training (home) task")
        axis.set_title(label(algorithm), fontsize=10)
    _r2_colourbar(figure, axes)
    figure.suptitle(f"Transfer matrices, {metric_label}, mean over folds and participants")
    return figure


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
    """Fig. 5 analogue: G(task) within each algorithm, one panel per algorithm."""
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
    """Fig. 6 analogue: mean G over the algorithms per task, best first."""
    figure = Figure(figsize=(6.4, 3.6), layout="constrained")
    axis = figure.subplots()
    names = ranking["task"].to_list()
    _bars(axis, names, ranking["mean_G"].to_list(), task_styles(task_order(names)))
    axis.set_ylabel("mean G over algorithms (%)")
    axis.set_title(f"Algorithm-agnostic task generalizability (threshold {threshold:g}%)")
    return figure


def comparison_figure(scores: pd.DataFrame, fit_times: pd.DataFrame) -> Figure:
    """Our algorithm scores and fit times beside the paper's (paired bars, log time axis).

    Scores are drawn clipped at -R2_LIMIT so that one far-negative score does not flatten
    the others; every one of our bars is labelled with its true value.
    """
    figure = Figure(figsize=(11.0, 3.8), layout="constrained")
    left, right = figure.subplots(1, 2)
    for axis, table, ours, paper, unit, spec in (
        (left, scores, "ours", "paper", "score (%)", ".1f"),
        (right, fit_times, "ours_s", "paper_s", "mean fit time (s)", ".3g"),
    ):
        x = np.arange(len(table))
        values = table[ours].to_numpy(float)
        shown = np.maximum(values, -R2_LIMIT) if axis is left else values
        style = {"edgecolor": "black", "linewidth": 0.6}
        axis.bar(x - 0.2, shown, 0.4, label="ours", color="0.35", hatch="///", **style)
        axis.bar(x + 0.2, table[paper].to_numpy(float), 0.4, label="paper", color="0.85", **style)
        for k, (value, height) in enumerate(zip(values, shown, strict=True)):
            if not math.isnan(value):
                axis.annotate(
                    format(value, spec),
                    (k - 0.2, max(height, 0)),
                    ha="center",
                    va="bottom",
                    fontsize=7,
                    xytext=(0, 2),
                    textcoords="offset points",
                )
        axis.set_xticks(x, table["algorithm"])
        axis.set_ylabel(unit)
        axis.grid(axis="y", alpha=0.3)
        axis.legend(fontsize=8, ncol=2, loc="upper right")
    right.set_yscale("log")
    # headroom above the tallest bar for the legend and the value labels
    left.set_ylim(top=max(left.get_ylim()[1], 1.0) * 1.3)
    right.set_ylim(top=right.get_ylim()[1] * 6)
    left.axhline(0, color="black", linewidth=0.6)
    left.set_title(
        f"Scores: ours vs paper (bars clipped at -{R2_LIMIT:g}; no bar: not run)", fontsize=10
    )
    right.set_title("Fit time per model: ours vs paper", fontsize=10)
    return figure


@dataclass(frozen=True)
class FigureFiles:
    """Where one figure was written, relative to the report directory."""

    png: Path
    svg: Path


def save_figure(figure: Figure, report_dir: Path, name: str) -> FigureFiles:
    """Write ``figures/<name>.png`` and ``.svg`` (reproducible: no dates in the files)."""
    folder = report_dir / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    files = FigureFiles(Path("figures") / f"{name}.png", Path("figures") / f"{name}.svg")
    with matplotlib.rc_context({"svg.hashsalt": "exogen"}):
        figure.savefig(report_dir / files.png, dpi=110, metadata={"Software": None})
        figure.set_layout_engine("none")  # keep the layout just computed: draw it as is
        figure.savefig(report_dir / files.svg, metadata={"Date": None})
    return files
