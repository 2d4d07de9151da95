"""How sure the headline numbers are: their bootstrap intervals (from ``summary.json``,
computed by the study with its ``statistics`` settings) and the Friedman / Nemenyi test of
the algorithms' ranks over the cross-task cells, drawn as a critical-difference diagram."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from exogen.analysis.summary import INTERVAL_NAMES, rank_test_lines
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.figures.critical_difference import critical_difference_diagram
from exogen.report.labels import label
from exogen.report.tables import PERCENT


def build(context: ReportContext) -> Section | None:
    """None when the study has neither intervals nor a rank test (fewer than 3
    algorithms, or a summary written before either existed)."""
    summary = context.study.summary or {}
    intervals = interval_table(summary)
    rank_test = summary.get("rank_test")
    if intervals is None and rank_test is None:
        return None
    section = Section("How sure are these numbers? Intervals and rank tests", "significance")
    if intervals is not None:
        section.add(
            Paragraph(f"{summary['statistics']['method']}."),
            context.writer.table(
                "headline_intervals",
                "Headline R² (%) with their intervals",
                intervals,
                {column: PERCENT for column in intervals.columns if column != "algorithm"},
                index=False,
                source="summary.json",
            ),
        )
    if rank_test is not None:
        figure, alt = critical_difference_diagram(context.paper_results)
        section.add(
            Paragraph(" ".join(rank_test_lines(rank_test)) + "."),
            context.writer.figure(
                "critical_difference",
                "Critical-difference diagram (Demsar 2006)",
                "Mean rank of each algorithm over the cross-task cells (1 = best); a bar "
                "joins algorithms that Nemenyi's test cannot tell apart.",
                figure,
                alt,
            ),
        )
    return section


def interval_table(summary: Mapping[str, Any]) -> pd.DataFrame | None:
    """Per algorithm, each headline score, its low and its high end; None without
    intervals."""
    if "statistics" not in summary:
        return None
    rows = []
    for record in summary["algorithms"]:
        row: dict[str, Any] = {"algorithm": label(record["algorithm"])}
        for key, name in INTERVAL_NAMES.items():
            row[name] = record[key]
            row[f"{name}: low"] = record.get(f"{key}_low")
            row[f"{name}: high"] = record.get(f"{key}_high")
        rows.append(row)
    return pd.DataFrame(rows)
