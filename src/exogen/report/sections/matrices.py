"""Transfer matrices: each algorithm's home x test R^2 matrix as a heat-map."""

from __future__ import annotations

import numpy as np

from exogen.report.context import ReportContext
from exogen.report.document import Section
from exogen.report.figures.matrices import heatmaps_figure


def build(context: ReportContext) -> Section:
    matrices = context.matrices
    values = np.concatenate([m.to_numpy(float).ravel() for m in matrices.values()])
    values = values[~np.isnan(values)]
    return Section("Every pair of tasks: transfer matrices", "matrices").add(
        context.writer.figure(
            "transfer_matrices",
            "Transfer matrices",
            "Rows: training (home) task; columns: test task. Diagonal: held-out fold R²; "
            "off-diagonal: the fold models on the whole other task. Hatched cells are "
            "negative.",
            heatmaps_figure(matrices),
            f"Heat-maps of the R² (%) of every training task (rows) on every test task "
            f"(columns), one per algorithm ({len(matrices)}), every cell labelled with its "
            f"value; cells from {values.min():.2f}% to {values.max():.2f}%, negative ones "
            "hatched.",
        )
    )
