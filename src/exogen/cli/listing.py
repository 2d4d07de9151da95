"""Tables that stay readable at any terminal width.

A rich table squeezed into 80 columns folds its cells letter by letter ("severit / y",
"final_lambda=0.9 / 9999"). ``print_rows`` draws the table only where it fits
(``min_width`` columns or more) and otherwise prints one block per row: the leading
columns in bold, the short ones as ``name value`` pairs, and the long text as an indented
paragraph, all wrapped at spaces, so a word or a value is split only if it is wider than
the terminal itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rich.console import JustifyMethod
from rich.padding import Padding
from rich.table import Table
from rich.text import Text

from exogen.cli.common import console


@dataclass(frozen=True)
class Column:
    """A column: its name, its alignment in the table, and how the list shows it:
    ``lead`` (bare and bold, first; the cell's further lines as a paragraph below),
    ``pair`` (``name value`` on the first line) or ``paragraph`` (own indented lines,
    after ``name`` when ``label``)."""

    name: str
    justify: JustifyMethod = "left"
    role: str = "pair"
    label: bool = True


def print_rows(
    title: str, columns: Sequence[Column], rows: Sequence[Sequence[str]], *, min_width: int
) -> None:
    """``rows`` (rich markup; a cell's lines are its items) as a table at ``min_width``
    columns or more, else as a list of blocks."""
    if console.width >= min_width:
        table = Table(title=title)
        for column in columns:
            table.add_column(column.name, justify=column.justify, overflow="fold")
        for row in rows:
            table.add_row(*row)
        console.print(table)
        return
    console.print(Text.from_markup(title, style="bold"))
    for row in rows:
        _print_block(columns, row)


def _print_block(columns: Sequence[Column], row: Sequence[str]) -> None:
    """One row as a block: leads and pairs on the first (wrapped) line, then the leads'
    further lines and the paragraphs, indented."""
    first, below = Text(), []
    for column, cell in zip(columns, row, strict=True):
        lines = cell.splitlines()
        if not lines:
            continue
        if column.role == "paragraph":
            below.append(_joined([column.name] if column.label else [], lines))
            continue
        if first.plain:
            first.append("  ")
        if column.role == "lead":
            first.append_text(Text.from_markup(lines[0], style="bold"))
            below.extend(Text.from_markup(line) for line in lines[1:])
        else:
            first.append(f"{column.name} ", style="dim")
            first.append_text(_joined([], lines))
    console.print(first)
    for text in below:
        console.print(Padding(text, (0, 0, 0, 2)))


def _joined(label: list[str], lines: list[str]) -> Text:
    """A cell's lines as one text, after its dim ``label``, joined by two spaces."""
    text = Text(f"{label[0]}: ", style="dim") if label else Text()
    return text.append_text(Text("  ").join(Text.from_markup(line) for line in lines))
