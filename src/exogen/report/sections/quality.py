"""Data quality: the findings of quality.json, most severe first."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from exogen.layout import QUALITY_FIELDS, StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section

#: severities of quality.json findings, most severe first
SEVERITY_ORDER = ("error", "warning", "info")


SOURCE = StudyDir(Path()).quality.name


def build(context: ReportContext) -> Section:
    section = Section("Data quality findings", "quality")
    findings = context.study.quality
    if findings is None:
        return section.add(
            Paragraph("No data-quality findings were recorded for this study (no quality.json).")
        )
    if not findings:
        return section.add(Paragraph("quality.json is present and lists no findings."))
    frame = _findings_table(findings)
    counts = frame["severity"].value_counts(sort=False)
    folder, frame["file"] = _relative(frame["file"])
    where = f" Files relative to `{folder}`." if folder else ""
    section.add(
        Paragraph(
            "Findings by severity: "
            + ", ".join(f"{k}: {v}" for k, v in counts.items())
            + "."
            + where
        ),
        context.writer.table(
            "data_quality",
            "What the data checks found, most severe first",
            frame.reset_index(drop=True),
            index=False,
            source=SOURCE,
        ),
    )
    return section


def _relative(files: pd.Series) -> tuple[str, pd.Series]:
    """The folder common to every file (none for a single one) and the files relative
    to it, so that the table shows what differs."""
    paths = [str(f) for f in files]
    if len(set(paths)) < 2:
        return "", files
    try:
        common = os.path.commonpath(paths)
    except ValueError:  # absolute and relative paths mixed: nothing in common
        return "", files
    if not common or common == os.sep:
        return "", files
    return common, pd.Series([os.path.relpath(f, common) for f in paths], index=files.index)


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
