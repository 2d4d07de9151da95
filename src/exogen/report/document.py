"""The report as data: sections of paragraphs, lists, code, tables and figures.

The section builders (``sections``) fill one ``Document``; ``markdown`` and ``html`` each
render it, so the two reports cannot drift apart. Inline text may contain `code spans` in
backticks; nothing else is markup.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from exogen.report.figures.files import FigureFiles
from exogen.report.tables import TableFiles


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Code:
    text: str
    language: str = ""


@dataclass(frozen=True)
class Table:
    """A table's text (as it is shown) and, if it was written to disk, its files."""

    title: str
    text: pd.DataFrame
    files: TableFiles | None = None
    index: bool = True


@dataclass(frozen=True)
class FigureBlock:
    title: str
    caption: str
    files: FigureFiles


Block = Paragraph | Bullets | Code | Table | FigureBlock


@dataclass
class Section:
    title: str
    anchor: str
    blocks: list[Block] = field(default_factory=list)

    def add(self, *blocks: Block) -> Section:
        self.blocks.extend(blocks)
        return self


@dataclass
class Document:
    title: str
    subtitle: str
    sections: list[Section] = field(default_factory=list)
