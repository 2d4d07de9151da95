"""Transfer matrices: each algorithm's home x test R^2 matrix as a heat-map."""

from __future__ import annotations

from exogen.analysis.matrices import algorithms, transfer_matrix
from exogen.report.context import ReportContext
from exogen.report.document import Section
from exogen.report.figures.matrices import heatmaps_figure


def build(context: ReportContext) -> Section:
    results = context.results
    matrices = {a: transfer_matrix(results, a) for a in algorithms(results)}
    return Section("Transfer matrices", "matrices").add(
        context.writer.figure(
            "transfer_matrices",
            "Transfer matrices",
            "Rows: training (home) task; columns: test task. Diagonal: held-out fold R2; "
            "off-diagonal: the fold models on the whole other task. Hatched cells are "
            "negative.",
            heatmaps_figure(matrices),
        )
    )
