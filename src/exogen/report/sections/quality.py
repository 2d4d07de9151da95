"""Data quality: the findings of quality.json, most severe first."""

from __future__ import annotations

import pandas as pd

from exogen.layout import QUALITY_FIELDS
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section

#: severities of quality.json findings, most severe first
SEVERITY_ORDER = ("error", "warning", "info")


def build(context: ReportContext) -> Section:
    section = Section("Data quality", "quality")
    findings = context.study.quality
    if findings is None:
        return section.add(
            Paragraph("No data-quality findings were recorded for this study (no quality.json).")
        )
    if not findings:
        return section.add(Paragraph("quality.json is present and lists no findings."))
    frame = _findings_table(findings)
    counts = frame["severity"].value_counts(sort=False)
    section.add(
        Paragraph(
            "Findings by severity: " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + "."
        ),
        context.writer.table(
            "data_quality",
            "Data-quality findings (quality.json)",
            frame.reset_index(drop=True),
            index=False,
        ),
    )
    return section


def _findings_table(findings: list[dict]) -> pd.DataFrame:
    """One row per finding, most severe first (stable within a severity); the required
    fields first, then whatever else the findings carry (participant, row...)."""
    columns = list(QUALITY_FIELDS)
    for finding in findings:
        columns += [key for key in finding if key not in columns]
    frame = pd.DataFrame.from_records(findings, columns=columns)
    rank = {name: i for i, name in enumerate(SEVERITY_ORDER)}
    return frame.sort_values(
        "severity", key=lambda s: s.map(lambda v: rank.get(v, len(rank))), kind="stable"
    )
