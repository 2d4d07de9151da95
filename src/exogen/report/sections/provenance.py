"""Provenance (provenance.json): the recordings and their checksums, every algorithm's
parameters, the package versions and the platform, each as a table with a human title."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.labels import label

SOURCE = StudyDir(Path()).provenance.name
#: the titles of provenance.json's entries; others are titled by their key
TITLES = {
    "dataset": "The recordings: source and sha256 checksum of every file",
    "packages": "Package versions",
    "choices": "Evaluation choices",
}
#: entries shown elsewhere (the label heads "What the results hold")
SHOWN_ELSEWHERE = ("label",)


def build(context: ReportContext) -> Section:
    section = Section("Provenance: data checksums, parameters and versions", "provenance")
    provenance = context.study.provenance
    if provenance is None:
        return section.add(Paragraph("No provenance.json was recorded."))
    writer = context.writer
    scalars = {
        k: v
        for k, v in provenance.items()
        if not isinstance(v, Mapping) and k not in SHOWN_ELSEWHERE
    }
    if scalars:
        section.add(writer.mapping_table("provenance", "Python and platform", scalars, SOURCE))
    for key, value in provenance.items():
        if key == "algorithms" and isinstance(value, Mapping):
            section.add(
                *(
                    writer.mapping_table(
                        f"provenance_{name}", f"{label(name)}'s parameters", entry, SOURCE
                    )
                    for name, entry in value.items()
                )
            )
        elif isinstance(value, Mapping) and value:
            title = TITLES.get(key, key.replace("_", " ").capitalize())
            section.add(writer.mapping_table(f"provenance_{key}", title, value, SOURCE))
    return section
