"""Data caveats: what a reader must know about the recordings (the text is
``exogen.report.caveats``); always shown."""

from __future__ import annotations

from exogen.report.caveats import CAVEATS
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section

TITLE = "Data caveats: what the recordings are"
ANCHOR = "caveats"


def build(context: ReportContext) -> Section:
    section = Section(TITLE, ANCHOR)
    section.add(
        Paragraph(
            "What the recordings are, measured on the PeARL files; read before "
            "trusting any number of this report."
        )
    )
    for title, text in CAVEATS:
        section.add(Paragraph(f"{title}. {text}"))
    return section
