"""Task ranking (the paper's Fig. 6): the algorithm-agnostic task generalizability, the
mean of G over the algorithms present."""

from __future__ import annotations

from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.figures.bars import task_ranking_figure
from exogen.report.tables import PERCENT, number


def build(context: ReportContext) -> Section:
    ranking, threshold = context.ranking, context.threshold
    return Section("Which task to train on: task ranking (Fig. 6)", "ranking").add(
        Paragraph(
            "The algorithm-agnostic task generalizability: the mean of G over the "
            "algorithms present."
        ),
        context.writer.figure(
            "fig6_task_ranking",
            "Algorithm-agnostic task generalizability",
            "Mean G over the algorithms, most generalizable task first.",
            task_ranking_figure(ranking, threshold),
            "Bar chart of the mean G (%) over the algorithms per task, best first: "
            + ", ".join(f"{r.task} {r.mean_G:.2f}%" for r in ranking.itertuples())
            + ".",
        ),
        context.writer.table(
            "task_ranking",
            "Task ranking",
            ranking,
            {"mean_G": PERCENT},
            number("d"),
            index=False,
            source="results.parquet",
        ),
    )
