"""Render a report ``Document`` as Markdown (figures and tables linked relative to it):
the same sections in the same order as the HTML page, each part under its own heading,
the appendix at the end (unfolded: Markdown has no folding)."""

from __future__ import annotations

import re

from exogen.report.document import (
    PART_TITLES,
    Block,
    Bullets,
    Code,
    Document,
    FigureBlock,
    Finding,
    Findings,
    Paragraph,
    Table,
)
from exogen.report.tables import markdown_table

_CODE_SPAN = re.compile(r"(`[^`]*`)")


def inline(text: str) -> str:
    """Escape Markdown emphasis characters outside code spans."""
    parts = _CODE_SPAN.split(text)
    return "".join(
        part if part.startswith("`") else re.sub(r"([*_\\<>])", r"\\\1", part) for part in parts
    )


def finding_markdown(finding: Finding) -> str:
    return f"{inline(finding.text)} ([→ {inline(finding.section)}](#{finding.anchor}))"


def table_markdown(table: Table) -> list[str]:
    lines = [f"**{inline(table.title)}**", "", markdown_table(table.text, table.index)]
    footer = [f"From [{table.source}](../{table.source})"] if table.source else []
    if table.files is not None:
        footer.append(
            f"download: [CSV]({table.files.csv.as_posix()}), "
            f"[Markdown]({table.files.markdown.as_posix()}), "
            f"[LaTeX]({table.files.latex.as_posix()})"
        )
    return lines + (["; ".join(footer), ""] if footer else [])


def block_markdown(block: Block) -> list[str]:
    match block:
        case Paragraph(text):
            return [inline(text), ""]
        case Bullets(items):
            return [f"- {inline(item)}" for item in items] + [""]
        case Finding():
            return [finding_markdown(block), ""]
        case Findings(items):
            return [f"- {finding_markdown(item)}" for item in items] + [""]
        case Code(text, language):
            return [f"```{language}", text.rstrip("\n"), "```", ""]
        case Table():
            return table_markdown(block)
        case FigureBlock(title, caption, files, alt):
            return [
                f"![{inline(alt)}]({files.png.as_posix()})",
                "",
                f"*{inline(title)}.* {inline(caption)} ([SVG]({files.svg.as_posix()}))",
                "",
            ]
    raise TypeError(f"not a report block: {block!r}")


def render_markdown(document: Document) -> str:
    lines = [f"# {inline(document.title)}", "", inline(document.subtitle), "", "**Contents**", ""]
    for part, sections in document.parts():
        lines += [f"- {PART_TITLES[part]}"]
        lines += [f"  - [{inline(s.title)}](#{s.anchor})" for s in sections]
    for part, sections in document.parts():
        if part != "findings":
            lines += ["", f"# {PART_TITLES[part]}"]
        for section in sections:
            lines += ["", f'<a id="{section.anchor}"></a>', "", f"## {inline(section.title)}", ""]
            for block in section.blocks:
                lines += block_markdown(block)
    return "\n".join(lines).rstrip("\n") + "\n"
