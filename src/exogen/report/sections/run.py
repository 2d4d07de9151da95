"""How the study ran, from summary.json: what was restricted, what was not requested, the
warnings raised while fitting, the inputs left unscaled, and the work units (computed,
reused, recomputed) with the wall time; None without a summary."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Block, Bullets, Paragraph, Section

SOURCE = StudyDir(Path()).summary_json.name
#: list entries of summary.json shown as bullets, with the heading they are shown under
LISTS = {
    "restricted": "What was restricted",
    "not_requested": "References not requested (not part of this study)",
    "unscaled_inputs": "Inputs the scaler left unscaled",
}


def build(context: ReportContext) -> Section | None:
    summary = context.study.summary
    if summary is None:
        return None
    section = Section("Warnings, restrictions and work units", "run")
    for key, heading in LISTS.items():
        items = [str(item) for item in summary.get(key) or []]
        if items:
            section.add(Paragraph(f"{heading}:"), Bullets(tuple(items)))
    section.add(*_warnings(context, summary.get("warnings") or {}))
    section.add(*_units(context, summary))
    return section


def _warnings(context: ReportContext, warnings: Mapping[str, Any]) -> list[Block]:
    if not warnings:
        return [Paragraph("No warning was raised while fitting.")]
    frame = pd.DataFrame({"warning": list(warnings), "times": [int(n) for n in warnings.values()]})
    return [
        context.writer.table(
            "run_warnings",
            "Warnings raised while fitting, and how often",
            frame.sort_values("times", ascending=False, kind="stable"),
            index=False,
            source=SOURCE,
        )
    ]


def _units(context: ReportContext, summary: Mapping[str, Any]) -> list[Block]:
    units = summary.get("units") or {}
    blocks: list[Block] = []
    wall = summary.get("wall_seconds")
    if wall is not None:
        blocks.append(Paragraph(f"Wall time of the last run: {float(wall):.1f} s."))
    if units:
        blocks.append(
            context.writer.mapping_table("run_units", "Work units of the last run", units, SOURCE)
        )
    for key, title in (("store", "Unit store checks"), ("paths", "Where the files are")):
        if summary.get(key):
            blocks.append(context.writer.mapping_table(f"run_{key}", title, summary[key], SOURCE))
    return blocks
