"""Configuration and provenance: the resolved config verbatim, and provenance.json
(dataset checksums, package versions, evaluation choices) as tables."""

from __future__ import annotations

from exogen.report.context import ReportContext
from exogen.report.document import Code, Paragraph, Section


def build(context: ReportContext) -> Section:
    study = context.study
    section = Section("Configuration and provenance", "configuration")
    if study.config_text is not None:
        section.add(
            Paragraph("The resolved configuration (`config.yaml`):"),
            Code(study.config_text, "yaml"),
        )
    else:
        section.add(Paragraph("No config.yaml was recorded."))
    if study.provenance is None:
        return section.add(Paragraph("No provenance.json was recorded."))
    section.add(
        Paragraph(
            "Dataset checksums, package versions and evaluation choices, as recorded in "
            "`provenance.json`:"
        ),
        *context.writer.mapping_tables("provenance", "Provenance", study.provenance),
    )
    return section
