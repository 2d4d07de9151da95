"""What every section uses to show a table or a figure: ``ReportWriter`` writes it under
the report directory (tables as Markdown, LaTeX and CSV; figures as PNG and SVG) and
returns the block that the Markdown and HTML renderings show."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.figure import Figure

from exogen.report.document import FigureBlock, Table
from exogen.report.figures.files import save_figure
from exogen.report.tables import GENERAL, Formatter, bounded_cells, format_frame, write_table


def flatten(value: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """Nested mappings and lists as ``a.b.c: value`` rows (lists of scalars joined into
    text; other scalars kept, so that numbers are formatted as numbers)."""
    if isinstance(value, Mapping):
        rows = []
        for key, item in value.items():
            rows += flatten(item, f"{prefix}.{key}" if prefix else str(key))
        return rows
    if isinstance(value, list | tuple):
        if all(not isinstance(v, Mapping | list | tuple) for v in value):
            return [(prefix, ", ".join(str(v) for v in value))]
        rows = []
        for i, item in enumerate(value):
            rows += flatten(item, f"{prefix}[{i}]")
        return rows
    return [(prefix, value)]


def key_values(value: Any) -> pd.DataFrame:
    """A JSON-like value as a two-column table of flattened keys and their values."""
    return pd.DataFrame(flatten(value), columns=["key", "value"])


class ReportWriter:
    """Writes each table and figure of the report under its directory."""

    def __init__(self, report_dir: Path) -> None:
        self.report_dir = report_dir

    def table(
        self,
        name: str,
        title: str,
        values: pd.DataFrame,
        formats: Mapping[str, Formatter] | None = None,
        default: Formatter = GENERAL,
        index: bool = True,
        *,
        source: str | None = None,
        headers: Mapping[str, str] | None = None,
    ) -> Table:
        """Write the table's files and return its block. ``source`` is the study file the
        numbers come from; ``headers`` rename columns for display only (with units, when
        the global labels of ``tables.COLUMN_LABELS`` would be ambiguous)."""
        text = format_frame(values, formats, default)
        exact = bounded_cells(values, text)
        text = text.rename(columns=dict(headers or {}))
        files = write_table(values, text, self.report_dir, name, title, index)
        return Table(title, text, files, index, source, exact)

    def mapping_table(self, name: str, title: str, mapping: Any, source: str) -> Table:
        """A JSON-like value as one key/value table (nested keys joined by dots)."""
        return self.table(name, title, key_values(mapping), index=False, source=source)

    def records_table(self, name: str, title: str, records: list, source: str) -> Table:
        """A list of JSON objects as a table with a column per key."""
        frame = pd.DataFrame.from_records([dict(flatten(v)) for v in records])
        return self.table(name, title, frame, index=False, source=source)

    def figure(self, name: str, title: str, caption: str, figure: Figure, alt: str) -> FigureBlock:
        """Write the figure's files and return its block; ``alt`` says what it shows."""
        if not alt.strip():
            raise ValueError(f"figure {name!r} needs an alt text")
        return FigureBlock(title, caption, save_figure(figure, self.report_dir, name), alt)
