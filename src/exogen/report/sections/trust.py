"""The section "Can you trust a prediction on a new task?", shown when the results table
holds interval rows (a study with ``intervals``): coverage and width of the conformal
intervals on the seen and the unseen cells, and how the out-of-distribution flag fires
and ranks the large errors (``exogen.analysis.trust``), with the finding computed from
them."""

from __future__ import annotations

from typing import Any

import pandas as pd

from exogen.analysis.trust import (
    coverage_table,
    difficulty_table,
    ood_table,
    task_coverage_table,
    trust_finding,
    worst_cells,
    worst_finding,
)
from exogen.evaluation.ood import FLAG_LEVEL, LARGE_ERROR_QUANTILE
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section, Table
from exogen.report.labels import label
from exogen.report.tables import number
from exogen.report.writer import ReportWriter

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


TASK_FORMATS = {"horizon": number("d"), "cells": number("d"), "coverage": SHARE, "lowest": SHARE}
WORST_FORMATS = {"participant": number("d"), "horizon": number("d"), "coverage": SHARE}
DIFFICULTY_FORMATS = {
    "horizon": number("d"),
    "cells": number("d"),
    "unseen_auroc": number(".2f"),
    "unseen_auroc_min": number(".2f"),
}


def _table(
    writer: ReportWriter,
    name: str,
    caption: str,
    frame: pd.DataFrame,
    formats: dict[str, Any],
    **options: Any,
) -> Table:
    """A table of the section, its algorithms by their display names, from the results."""
    labelled = frame.assign(algorithm=frame["algorithm"].map(label))
    return writer.table(
        name, caption, labelled, formats, index=False, source="results.parquet", **options
    )


def build(context: ReportContext) -> Section | None:
    """The section, or None when the results hold no coverage row."""
    coverage = coverage_table(context.results)
    if coverage.empty:
        return None
    ood = ood_table(context.results)
    writer = context.writer
    section = Section(TITLE, ANCHOR, part="extended").add(
        Paragraph(
            "Split-conformal intervals per output, calibrated on the first half of each "
            "held-out fold of the training tasks and scored on the second half (seen cells) "
            "and on every task the model never trained on (unseen cells; docs/uncertainty.md). "
            "Within a task they promise their level if its samples are exchangeable; on an "
            "unseen task nothing does, and the table says what they did. Width: the mean "
            "interval width averaged over the outputs, in their units."
        ),
        _table(
            writer,
            "trust_coverage",
            "Coverage and width of the intervals, seen and unseen cells",
            coverage,
            COVERAGE_FORMATS,
            default=number(".4g"),
        ),
        Paragraph(
            "The OOD score: mean distance to the 5 nearest training inputs (standardised); "
            f"flagged above the {FLAG_LEVEL:g} conformal quantile of the calibration "
            f"samples' scores. AUROC: how well the score ranks first the samples whose "
            f"error is above the {LARGE_ERROR_QUANTILE:g} quantile of the calibration "
            "errors (0.5: no better than chance), median over the unseen cells."
        ),
        _table(
            writer,
            "trust_ood",
            "Out-of-distribution flag and its AUROC for large errors",
            ood,
            OOD_FORMATS,
        ),
    )
    return _add_tasks(section, context)


def _add_tasks(section: Section, context: ReportContext) -> Section:
    """The coverage per task never seen, the lowest cells named, and with a learned
    scale how well the difficulty ranks the large errors."""
    results, writer = context.results, context.writer
    tasks, worst = task_coverage_table(results), worst_cells(results)
    if not tasks.empty:
        section.add(
            Paragraph(worst_finding(tasks) or ""),
            _table(
                writer,
                "trust_tasks",
                "Coverage per task never seen, at the highest level (median and lowest cell)",
                tasks,
                TASK_FORMATS,
            ),
            _table(
                writer,
                "trust_worst",
                "The unseen cells the intervals cover least",
                worst,
                WORST_FORMATS,
            ),
        )
    difficulty = difficulty_table(results)
    if difficulty.empty:
        return section
    return section.add(
        Paragraph(
            "The learned difficulty sigma(x): its AUROC for the large errors of each output "
            "(absolute residual above the test set's 90th percentile), the mean over the "
            "outputs, median and lowest over the unseen cells."
        ),
        _table(
            writer,
            "trust_difficulty",
            "How well the learned difficulty ranks the large errors, unseen cells",
            difficulty,
            DIFFICULTY_FORMATS,
        ),
    )


def findings(context: ReportContext) -> list[str | None]:
    """The trust finding (None without intervals)."""
    results = context.results
    return [
        trust_finding(coverage_table(results), ood_table(results)),
        worst_finding(task_coverage_table(results)),
    ]
