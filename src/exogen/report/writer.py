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
from exogen.report.tables import GENERAL, Formatter, format_frame, write_table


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


def _is_records(value: Any) -> bool:
    """A non-empty list of mappings: shown as a table with a column per key."""
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)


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
    ) -> Table:
        text = format_frame(values, formats, default)
        files = write_table(values, text, self.report_dir, name, title, index)
        return Table(title, text, files, index)

    def mapping_tables(self, name: str, title: str, mapping: Mapping[str, Any]) -> list[Table]:
        """A JSON object as tables: its scalars in one key/value table, each nested object
        as a key/value table and each list of objects as a table of records."""
        scalars = {
            k: v for k, v in mapping.items() if not isinstance(v, Mapping) and not _is_records(v)
        }
        blocks = []
        if scalars:
            blocks.append(self.table(name, title, key_values(scalars), index=False))
        for key, value in mapping.items():
            if isinstance(value, Mapping) and value:
                blocks.append(
                    self.table(f"{name}_{key}", f"{title}: {key}", key_values(value), index=False)
                )
            elif _is_records(value):
                records = pd.DataFrame.from_records([dict(flatten(v)) for v in value])
                blocks.append(self.table(f"{name}_{key}", f"{title}: {key}", records, index=False))
        return blocks

    def figure(self, name: str, title: str, caption: str, figure: Figure) -> FigureBlock:
        return FigureBlock(title, caption, save_figure(figure, self.report_dir, name))
