"""The section "Can you trust a prediction on a new task?", shown when the results table
holds interval rows (a study with ``intervals``): coverage and width of the conformal
intervals on the seen and the unseen cells, and how the out-of-distribution flag fires
and ranks the large errors (``exogen.analysis.trust``), with the finding computed from
them."""

from __future__ import annotations

from exogen.analysis.trust import coverage_table, ood_table, trust_finding
from exogen.evaluation.ood import FLAG_LEVEL, LARGE_ERROR_QUANTILE
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label
from exogen.report.tables import number

TITLE = "Can you trust a prediction on a new task?"
ANCHOR = "trust"
SHARE = number(".1%")
COVERAGE_FORMATS = {
    "horizon": number("d"),
    "seen_cells": number("d"),
    "unseen_cells": number("d"),
    "seen_coverage": SHARE,
    "unseen_coverage": SHARE,
    "unseen_coverage_min": SHARE,
    "unseen_below": number(".0%"),
}
OOD_FORMATS = {
    "horizon": number("d"),
    "auroc_cells": number("d"),
    "seen_flagged": SHARE,
    "unseen_flagged": SHARE,
    "unseen_auroc": number(".2f"),
}


def build(context: ReportContext) -> Section | None:
    """The section, or None when the results hold no coverage row."""
    coverage = coverage_table(context.results)
    if coverage.empty:
        return None
    ood = ood_table(context.results)
    writer = context.writer
    return Section(TITLE, ANCHOR, part="extended").add(
        Paragraph(
            "Split-conformal intervals per output, calibrated on the first half of each "
            "held-out fold of the training tasks and scored on the second half (seen cells) "
            "and on every task the model never trained on (unseen cells; docs/uncertainty.md). "
            "Within a task they promise their level if its samples are exchangeable; on an "
            "unseen task nothing does, and the table says what they did. Width: the mean "
            "interval width averaged over the outputs, in their units."
        ),
        writer.table(
            "trust_coverage",
            "Coverage and width of the intervals, seen and unseen cells",
            coverage.assign(algorithm=coverage["algorithm"].map(label)),
            COVERAGE_FORMATS,
            default=number(".4g"),
            index=False,
            source="results.parquet",
        ),
        Paragraph(
            "The OOD score: mean distance to the 5 nearest training inputs (standardised); "
            f"flagged above the {FLAG_LEVEL:g} conformal quantile of the calibration "
            f"samples' scores. AUROC: how well the score ranks first the samples whose "
            f"error is above the {LARGE_ERROR_QUANTILE:g} quantile of the calibration "
            "errors (0.5: no better than chance), median over the unseen cells."
        ),
        writer.table(
            "trust_ood",
            "Out-of-distribution flag and its AUROC for large errors",
            ood.assign(algorithm=ood["algorithm"].map(label)),
            OOD_FORMATS,
            index=False,
            source="results.parquet",
        ),
    )


def findings(context: ReportContext) -> list[str | None]:
    """The trust finding (None without intervals)."""
    return [trust_finding(coverage_table(context.results), ood_table(context.results))]
