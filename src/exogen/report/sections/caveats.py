"""Data caveats: what a reader must know about the recordings (the text is
``exogen.report.caveats``), measured on the PeARL files: shown only in a report of a
study of the PeARL dataset (another dataset's files were never measured so)."""

from __future__ import annotations

from typing import Any

from exogen.data.pearl import NAME as PEARL
from exogen.report.caveats import CAVEATS
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section

TITLE = "Data caveats: what the recordings are"
ANCHOR = "caveats"


def build(context: ReportContext) -> Section | None:
    if not is_pearl_study(context.study.config):
        return None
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


def is_pearl_study(config: dict[str, Any] | None) -> bool:
    """Whether the study's ``config.yaml`` names the PeARL dataset, as a mapping (what a
    study writes) or by its name alone (a config by hand); a folder without a config is
    unknown, so no caveat is claimed for it."""
    dataset = (config or {}).get("dataset")
    name = dataset.get("name") if isinstance(dataset, dict) else dataset
    return bool(name == PEARL)
