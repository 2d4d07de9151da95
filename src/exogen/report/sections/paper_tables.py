"""Tables I-VI: per algorithm, R2 / RMSE / MAE for every participant and task pair, laid
out as the paper's tables."""

from __future__ import annotations

from exogen.analysis.matrices import algorithms
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label
from exogen.report.tables import METRIC_FORMATS, paper_table


def build(context: ReportContext) -> Section:
    section = Section(
        "Tables I-VI: R², RMSE and MAE per algorithm, participant and task pair", "tables"
    )
    section.add(
        Paragraph(
            "Rows: participant and training task; columns: metric and test task. "
            "R² in percent (below -1000 shown as < -1000; the CSV keeps every value), RMSE "
            "and MAE averaged over outputs; each value the mean over the folds."
        )
    )
    for algorithm in algorithms(context.results):
        section.add(
            context.writer.table(
                f"table_{algorithm}",
                f"{label(algorithm)}: R² / RMSE / MAE",
                paper_table(context.results, algorithm),
                METRIC_FORMATS,
                source="results.parquet",
            )
        )
    return section
