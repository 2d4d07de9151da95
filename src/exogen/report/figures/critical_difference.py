"""The critical-difference diagram of Demsar (2006): the algorithms' mean ranks on one
axis, the Nemenyi critical difference as a bar of that length, and a thick line joining
each group of algorithms no two of which differ significantly.

Hand-written in Matplotlib rather than taken from a package: scikit-posthocs has
``critical_difference_diagram``, but it would add statsmodels and seaborn to an install
that is already large (README, "Install size"), and it joins algorithms by a matrix of
pairwise p-values without drawing the CD bar the reader measures distances with;
aeon's and sktime's diagrams come with whole time-series toolkits. The numbers (ranks,
CD, groups) come from ``exogen.analysis.ranking_tests``, tested there; this module only
draws them.
"""

from __future__ import annotations

import math

import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from exogen.analysis.ranking_tests import Cells, RankTest, algorithm_rank_test
from exogen.report.labels import label

#: inches of the rank axis, and per unit of the vertical data coordinates
AXIS_WIDTH = 5.0
INCHES_PER_UNIT = 1.3
#: data units: the top (above the CD bar) and between two rows of names
TOP = 0.75
NAME_STEP = 0.22
#: inches of text per character of a name (9 pt)
CHAR_WIDTH = 0.08
#: rank-axis units between the axis, each clique bar and the first name row
CLIQUE_STEP = 0.12


def critical_difference_diagram(
    results: pd.DataFrame, metric: str = "r2", cells: Cells = "cross", alpha: float = 0.05
) -> tuple[Figure, str]:
    """The diagram of the algorithms of a results table and its alt text (ranks over the
    (participant, home task, test task) cells; ``exogen.analysis.ranking_tests``)."""
    test = algorithm_rank_test(results, metric, cells, alpha)
    return critical_difference_figure(test), critical_difference_alt(test)


def critical_difference_figure(test: RankTest) -> Figure:
    """Draw a rank test: mean rank 1 (best) on the left."""
    names = [label(name) for name in test.mean_ranks.index]
    ranks = test.mean_ranks.to_numpy(float)
    k = len(names)
    text = 0.3 + CHAR_WIDTH * (max(len(name) for name in names) + len(" (0.00)"))
    cliques = test.cliques()
    first_row = 0.35 + CLIQUE_STEP * len(cliques)
    bottom = first_row + NAME_STEP * (math.ceil(k / 2) - 1) + 0.15
    width = AXIS_WIDTH + 2 * text
    figure = Figure(figsize=(width, INCHES_PER_UNIT * (TOP + bottom) + 0.4))
    axis = figure.add_axes((text / width, 0.02, AXIS_WIDTH / width, 0.85))
    axis.set_xlim(1, k)
    axis.set_ylim(-bottom, TOP)
    axis.set_axis_off()
    _rank_axis(axis, k)
    _cd_bar(axis, test.critical_difference)
    for j, clique in enumerate(cliques):
        members = test.mean_ranks[list(clique)]
        y = -0.25 - CLIQUE_STEP * j
        axis.plot([members.min() - 0.03, members.max() + 0.03], [y, y], color="black", lw=3)
    for i, (name, rank) in enumerate(zip(names, ranks, strict=True)):
        _name(axis, name, rank, i, k, first_row)
    axis.set_title(
        f"Mean ranks over {test.blocks} cells (1 = best); Nemenyi CD at alpha {test.alpha:g}",
        fontsize=9,
    )
    return figure


def _rank_axis(axis: Axes, k: int) -> None:
    axis.plot([1, k], [0, 0], color="black", lw=1)
    for rank in range(1, k + 1):
        axis.plot([rank, rank], [0, 0.08], color="black", lw=1)
        axis.text(rank, 0.12, str(rank), ha="center", va="bottom", fontsize=8)


def _cd_bar(axis: Axes, cd: float) -> None:
    """A bar of length CD above the axis, from rank 1."""
    y = 0.5
    axis.plot([1, 1 + cd], [y, y], color="black", lw=1.5)
    for x in (1, 1 + cd):
        axis.plot([x, x], [y - 0.04, y + 0.04], color="black", lw=1.5)
    axis.text(1 + cd / 2, y + 0.06, f"CD = {cd:.2f}", ha="center", va="bottom", fontsize=8)


def _name(axis: Axes, name: str, rank: float, i: int, k: int, first_row: float) -> None:
    """The better half is named on the left, the rest on the right, each joined to its
    mean rank by an elbow line."""
    left = i < math.ceil(k / 2)
    row = i if left else k - 1 - i
    y = -first_row - NAME_STEP * row
    edge = 1 - 0.05 if left else k + 0.05
    axis.plot([rank, rank, edge], [0, y, y], color="black", lw=0.8, clip_on=False)
    axis.text(
        edge - 0.03 if left else edge + 0.03,
        y,
        f"{name} ({rank:.2f})",
        ha="right" if left else "left",
        va="center",
        fontsize=9,
    )


def critical_difference_alt(test: RankTest) -> str:
    """The diagram in words, for a reader who cannot see it."""
    ranks = ", ".join(f"{label(name)} {rank:.2f}" for name, rank in test.mean_ranks.items())
    groups = "; ".join(", ".join(label(n) for n in clique) for clique in test.cliques())
    return (
        f"Critical-difference diagram: mean rank of each algorithm over {test.blocks} "
        f"cells (1 = best): {ranks}. Friedman chi-square {test.friedman_statistic:.2f} "
        f"(p = {test.friedman_p:.2g}); Nemenyi critical difference {test.critical_difference:.2f}"
        f" at alpha {test.alpha:g}. Groups not significantly different: {groups or 'none'}."
    )
