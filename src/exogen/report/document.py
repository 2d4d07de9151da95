"""The report as data: sections of paragraphs, lists, code, tables and figures, each
section in one part of the document (findings, the paper's analyses, extended analyses,
tables, appendix).

The section builders (``sections``) fill one ``Document``; ``markdown`` and ``html`` each
render it, so the two reports cannot drift apart. Inline text may contain `code spans` in
backticks; nothing else is markup (a link to a section is a ``Finding``'s own field).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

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
class Finding:
    """One sentence of "What this study found" and the section that shows its numbers
    (its anchor and title; an empty anchor: no link, as in a notebook)."""

    text: str
    anchor: str
    section: str


@dataclass(frozen=True)
class Findings:
    items: tuple[Finding, ...]


@dataclass(frozen=True)
class Table:
    """A table's text (as it is shown) and, if it was written to disk, its files.

    ``source`` names the study file the numbers come from (shown in the table's footer);
    ``exact`` maps the (row, column) position of a cell shown bounded (``< -1000``) to its
    exact value, for the HTML tooltip (the CSV keeps every value exact)."""

    title: str
    text: pd.DataFrame
    files: TableFiles | None = None
    index: bool = True
    source: str | None = None
    exact: Mapping[tuple[int, int], str] = field(default_factory=dict)


@dataclass(frozen=True)
class FigureBlock:
    """A figure: ``alt`` says what it shows to a reader who cannot see it."""

    title: str
    caption: str
    files: FigureFiles
    alt: str


#: a lone ``Finding`` is a paragraph with its link
Block = Paragraph | Bullets | Code | Finding | Findings | Table | FigureBlock

#: the parts of a report, in reading order
Part = Literal["findings", "paper", "extended", "tables", "appendix"]
PART_TITLES: dict[Part, str] = {
    "findings": "Findings",
    "paper": "The paper's analyses",
    "extended": "Extended analyses",
    "tables": "Tables",
    "appendix": "Appendix",
}


@dataclass
class Section:
    title: str
    anchor: str
    blocks: list[Block] = field(default_factory=list)
    part: Part = "paper"

    def add(self, *blocks: Block) -> Section:
        self.blocks.extend(blocks)
        return self


@dataclass
class Document:
    title: str
    subtitle: str
    sections: list[Section] = field(default_factory=list)

    def parts(self) -> list[tuple[Part, list[Section]]]:
        """The sections grouped by part, in reading order (parts without a section left
        out)."""
        return [
            (part, [s for s in self.sections if s.part == part])
            for part in PART_TITLES
            if any(s.part == part for s in self.sections)
        ]
