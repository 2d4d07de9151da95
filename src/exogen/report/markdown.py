"""Render a report ``Document`` as Markdown (figures and tables linked relative to it)."""

from __future__ import annotations

import re

from exogen.report.document import Bullets, Code, Document, FigureBlock, Paragraph, Table
from exogen.report.tables import markdown_table

_CODE_SPAN = re.compile(r"(`[^`]*`)")


def inline(text: str) -> str:
    """Escape Markdown emphasis characters outside code spans."""
    parts = _CODE_SPAN.split(text)
    return "".join(
        part if part.startswith("`") else re.sub(r"([*_\\<>])", r"\\\1", part) for part in parts
    )


def render_markdown(document: Document) -> str:
    lines = [f"# {inline(document.title)}", "", inline(document.subtitle), "", "## Contents", ""]
    lines += [f"- [{inline(s.title)}](#{s.anchor})" for s in document.sections]
    for section in document.sections:
        lines += ["", f'<a id="{section.anchor}"></a>', "", f"## {inline(section.title)}", ""]
        for block in section.blocks:
            match block:
                case Paragraph(text):
                    lines += [inline(text), ""]
                case Bullets(items):
                    lines += [f"- {inline(item)}" for item in items] + [""]
                case Code(text, language):
                    lines += [f"```{language}", text.rstrip("\n"), "```", ""]
                case Table(title, text, files, index):
                    lines += [f"**{inline(title)}**", "", markdown_table(text, index)]
                    if files is not None:
                        lines += [
                            f"Files: [Markdown]({files.markdown.as_posix()}), "
                            f"[LaTeX]({files.latex.as_posix()}), [CSV]({files.csv.as_posix()})",
                            "",
                        ]
                case FigureBlock(title, caption, files):
                    lines += [
                        f"![{inline(title)}]({files.png.as_posix()})",
                        "",
                        f"*{inline(title)}.* {inline(caption)} ([SVG]({files.svg.as_posix()}))",
                        "",
                    ]
    return "\n".join(lines).rstrip("\n") + "\n"
