"""The resolved configuration, verbatim (config.yaml)."""

from __future__ import annotations

from exogen.report.context import ReportContext
from exogen.report.document import Code, Paragraph, Section


def build(context: ReportContext) -> Section:
    section = Section("Configuration", "configuration")
    if context.study.config_text is None:
        return section.add(Paragraph("No config.yaml was recorded."))
    return section.add(
        Paragraph("The resolved configuration (`config.yaml`), every field the study used:"),
        Code(context.study.config_text, "yaml"),
    )
