"""Fig. 4 analogue: one generalizability graph per algorithm, tasks on a circle and a
curved edge home -> dest per transfer, shaded and sized by its R^2."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from exogen.analysis.graphs import HELD_OUT, WEIGHT
from exogen.analysis.matrices import task_order
from exogen.report.figures.style import (
    R2_LIMIT,
    compact_r2_text,
    panel_grid,
    r2_colour,
    r2_colourbar,
)
from exogen.report.labels import label

#: curvature of the edges (matplotlib ``arc3``) and radius of a node, in axis units
_RAD, _NODE_RADIUS = 0.12, 0.13

#: a point in axis units (matplotlib's patches take tuples, not arrays)
Point = tuple[float, float]


def graphs_figure(graphs: dict[str, nx.DiGraph], scores: dict[str, float]) -> Figure:
    """One panel per algorithm, with its score in the title."""
    figure, axes = panel_grid(len(graphs), 3, (6.0, 6.0))
    for axis, (algorithm, graph) in zip(axes, graphs.items(), strict=True):
        draw_graph(axis, graph, f"{label(algorithm)} (score {scores[algorithm]:.2f}%)")
    r2_colourbar(figure, axes)
    figure.suptitle("Generalizability graphs: R² (%) of the home-task models on each other task")
    return figure


def draw_graph(axis: Axes, graph: nx.DiGraph, title: str) -> None:
    """One generalizability graph: nodes on a circle, curved edges home -> dest with shade
    and width by R^2 (dashed when negative), the value labelled near the home node."""
    nodes = task_order(list(graph.nodes))
    angles = np.pi / 2 - 2 * np.pi * np.arange(len(nodes)) / max(len(nodes), 1)
    position: dict[str, Point] = {
        n: (float(np.cos(a)), float(np.sin(a))) for n, a in zip(nodes, angles, strict=True)
    }
    for home, dest, weight in graph.edges(data=WEIGHT):
        _draw_edge(axis, position[home], position[dest], weight)
    for node in nodes:
        _draw_node(axis, position[node], node, graph.nodes[node].get(HELD_OUT, math.nan))
    axis.set_xlim(-1.5, 1.5)
    axis.set_ylim(-1.5, 1.5)
    axis.set_aspect("equal")
    axis.axis("off")
    axis.set_title(title, fontsize=10)


def _bezier_point(start: Point, end: Point, rad: float, t: float) -> Point:
    """A point on matplotlib's ``arc3`` curve (its quadratic Bezier control point)."""
    first, last = np.array(start), np.array(end)
    dx, dy = last - first
    control = (first + last) / 2 + rad * np.array([dy, -dx])
    x, y = (1 - t) ** 2 * first + 2 * (1 - t) * t * control + t**2 * last
    return float(x), float(y)


def _draw_edge(axis: Axes, start: Point, end: Point, weight: float) -> None:
    # a negative edge keeps a fixed, visible width: thickness means "good" only
    width = 0.5 + 2.5 * min(weight, R2_LIMIT) / R2_LIMIT if weight >= 0 else 1.5
    axis.add_patch(
        FancyArrowPatch(
            start,
            end,
            connectionstyle=f"arc3,rad={_RAD}",
            arrowstyle="-|>",
            mutation_scale=9,
            linewidth=width,
            linestyle="--" if weight < 0 else "-",
            color=r2_colour(weight),
            shrinkA=14,
            shrinkB=14,
            zorder=1,
        )
    )
    x, y = _bezier_point(start, end, _RAD, 0.28)
    axis.text(
        x,
        y,
        compact_r2_text(weight),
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


def _draw_node(axis: Axes, where: Point, node: str, held_out: float) -> None:
    """A task's circle and name, and its held-out R^2 ("self") outside the circle."""
    axis.add_patch(
        Circle(where, _NODE_RADIUS, facecolor="white", edgecolor="black", linewidth=1.2, zorder=2)
    )
    x, y = where
    axis.text(x, y, node, ha="center", va="center", fontsize=9, fontweight="bold", zorder=4)
    if not math.isnan(held_out):
        axis.text(
            x * 1.32,
            y * 1.32,
            f"self {held_out:.1f}",
            ha="center",
            va="center",
            fontsize=6,
            zorder=4,
        )
