"""Threshold analysis (the paper's Fig. 5): task generalizability G within each
algorithm, where only the edges at or above the threshold count."""

from __future__ import annotations

import numpy as np

from exogen.analysis.findings import reaching
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.figures.bars import threshold_figure
from exogen.report.labels import label
from exogen.report.tables import PERCENT


def build(context: ReportContext) -> Section:
    g, threshold = context.generalizability, context.threshold
    formula = (
        f"G(home) = (1/(T-1)) * sum over dest != home of R²(home->dest) * "
        f"[R²(home->dest) >= {threshold:g}], with T = {len(g.columns)} tasks."
    )
    counts = "; ".join(
        f"{label(r.algorithm)} {r.reached} of {r.transfers}"
        for r in reaching(context.matrices, threshold).itertuples()
    )
    section = Section(
        f"Which transfers reach {threshold:g}% R²: threshold analysis (Fig. 5)", "threshold"
    ).add(
        Paragraph(formula),
        Paragraph(f"Edges at or above {threshold:g}% (they alone count in G): {counts}."),
    )
    if not np.nanmax(g.to_numpy(float), initial=0.0) > 0:
        section.add(
            Paragraph(
                f"No transfer reaches {threshold:g}%, so G is 0 for every algorithm and task "
                "and Fig. 5 would be empty bars: it is not drawn."
            )
        )
    else:
        section.add(
            context.writer.figure(
                "fig5_threshold",
                "Task generalizability within each algorithm",
                f"G per home task for each algorithm at the {threshold:g}% threshold.",
                threshold_figure(g, threshold),
                f"Bar charts of G (%) per home task, one panel per algorithm ({len(g)}), at "
                f"the {threshold:g}% threshold; G from {np.nanmin(g.to_numpy(float)):.2f}% "
                f"to {np.nanmax(g.to_numpy(float)):.2f}%.",
            )
        )
    return section.add(
        context.writer.table(
            "threshold_G",
            f"G per algorithm and task (%), threshold {threshold:g}%",
            g.rename(index=label),
            default=PERCENT,
            source="results.parquet",
        ),
    )
