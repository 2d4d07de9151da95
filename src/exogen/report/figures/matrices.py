"""Heat-maps of the transfer matrices: each algorithm's home x test matrix, every cell
labelled with its true value and negative cells hatched."""

from __future__ import annotations

import pandas as pd
from matplotlib.figure import Figure

from exogen.report.figures.style import annotated_cells, panel_grid, r2_colourbar
from exogen.report.labels import label


def heatmaps_figure(matrices: dict[str, pd.DataFrame], metric_label: str = "R² (%)") -> Figure:
    """One panel per algorithm (rows: training task, columns: test task)."""
    figure, axes = panel_grid(len(matrices), 3, (4.4, 4.0))
    for axis, (algorithm, matrix) in zip(axes, matrices.items(), strict=True):
        annotated_cells(axis, matrix.to_numpy(float), fontsize=7, aspect=None)
        axis.set_xticks(range(len(matrix.columns)), matrix.columns)
        axis.set_yticks(range(len(matrix.index)), matrix.index)
        axis.set_xlabel("test task")
        axis.set_ylabel("training (home) task")
        axis.set_title(label(algorithm), fontsize=10)
    r2_colourbar(figure, axes)
    figure.suptitle(f"Transfer matrices, {metric_label}, mean over folds and participants")
    return figure
