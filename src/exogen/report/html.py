"""Render a report ``Document`` as one self-contained HTML page.

The style sheet is inline (``html_style``) and there is no script and no external
address: the page renders offline from the file alone (the table and figure files beside
it are linked for download). Each figure is embedded in the smaller of two forms: its SVG
inline (ids prefixed per figure, so that two figures never share one) or its palette PNG
as base64. The findings stand beside the headline figure; the appendix's sections are
folded (``<details>``).
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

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
    Section,
    Table,
)
from exogen.report.html_style import STYLE
from exogen.report.tables import MISSING, table_rows

_CODE_SPAN = re.compile(r"`([^`]*)`")
#: the parts of an SVG file that an inline copy must not carry
_SVG_PROLOGUE = re.compile(r"<\?xml.*?\?>|<!DOCTYPE.*?>|<metadata>.*?</metadata>", re.DOTALL)
_SVG_ID = re.compile(r'(\bid="|href="#|url\(#)([^")]+)')


def inline(text: str) -> str:
    """Escape text; backtick spans become ``<code>``."""
    return _CODE_SPAN.sub(lambda m: f"<code>{m.group(1)}</code>", html.escape(text))


def _numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return cell == MISSING or cell.startswith("< ")
    return True


def table_html(table: Table, files: bool = True) -> str:
    """A table whose index levels and text columns are left-aligned, numbers right-aligned;
    a cell shown bounded (``< -1000``) carries its exact value as a tooltip. ``files``:
    the footer with its source file and downloads (not outside a report folder)."""
    header, body = table_rows(table.text, table.index)
    keys = table.text.index.nlevels if table.index else 0
    left = [i < keys or not all(_numeric(row[i]) for row in body) for i in range(len(header))]

    def cell(tag: str, row: int, column: int, text: str) -> str:
        exact = table.exact.get((row, column - keys)) if row >= 0 else None
        attributes = (" class=key" if left[column] else "") + (
            f' title="exact value: {exact}"' if exact else ""
        )
        return f"<{tag}{attributes}>{html.escape(text)}</{tag}>"

    head = "".join(cell("th", -1, j, c) for j, c in enumerate(header))
    rows = "".join(
        "<tr>" + "".join(cell("td", i, j, c) for j, c in enumerate(r)) + "</tr>"
        for i, r in enumerate(body)
    )
    return (
        f'<h3>{html.escape(table.title)}</h3><div class="scroll"><table><thead><tr>{head}'
        f"</tr></thead><tbody>{rows}</tbody></table></div>{_table_footer(table) if files else ''}"
    )


def _table_footer(table: Table) -> str:
    """The quiet line under a table: the study file it comes from, its downloads."""
    parts = []
    if table.source is not None:
        parts.append(
            f'From <a href="../{html.escape(table.source)}">{html.escape(table.source)}</a>'
        )
    if table.files is not None:
        links = (
            ("CSV", table.files.csv),
            ("Markdown", table.files.markdown),
            ("LaTeX", table.files.latex),
        )
        parts.append(
            "download: "
            + ", ".join(f'<a href="{html.escape(p.as_posix())}">{name}</a>' for name, p in links)
        )
    return f'<p class="files">{"; ".join(parts)}</p>' if parts else ""


def inline_svg(svg: str, prefix: str, alt: str) -> str:
    """An SVG file as markup to inline: no prologue or metadata, every id prefixed, and
    ``role="img"`` with the alt text as its label and title."""
    body = _SVG_PROLOGUE.sub("", svg).strip()
    body = _SVG_ID.sub(lambda m: f"{m.group(1)}{prefix}-{m.group(2)}", body)
    label = html.escape(alt)
    return re.sub(
        r"<svg\b([^>]*)>",
        lambda m: f'<svg{m.group(1)} role="img" aria-label="{label}"><title>{label}</title>',
        body,
        count=1,
    )


def figure_html(block: FigureBlock, report_dir: Path, files: bool = True) -> str:
    """The figure in the smaller of its two embeddings, with its caption and (``files``)
    its downloads."""
    png = base64.b64encode((report_dir / block.files.png).read_bytes()).decode("ascii")
    svg = inline_svg(
        (report_dir / block.files.svg).read_text(encoding="utf-8"), block.files.svg.stem, block.alt
    )
    image = (
        svg
        if len(svg) < len(png)
        else (f'<img alt="{html.escape(block.alt)}" src="data:image/png;base64,{png}">')
    )
    downloads = ", ".join(
        f'<a href="{html.escape(p.as_posix())}">{name}</a>'
        for name, p in (("SVG", block.files.svg), ("PNG", block.files.png))
    )
    footer = f' <span class="files">Download: {downloads}</span>' if files else ""
    return (
        f"<figure>{image}<figcaption><b>{html.escape(block.title)}.</b> "
        f"{inline(block.caption)}{footer}</figcaption></figure>"
    )


def finding_html(finding: Finding) -> str:
    """A finding and its link (none without an anchor: a finding shown outside a report)."""
    if not finding.anchor:
        return inline(finding.text)
    return (
        f'{inline(finding.text)} <a class="to" href="#{html.escape(finding.anchor)}">'
        f"&rarr; {html.escape(finding.section)}</a>"
    )


def block_html(block: Block, report_dir: Path, files: bool = True) -> str:
    match block:
        case Paragraph(text):
            return f"<p>{inline(text)}</p>"
        case Bullets(items):
            return "<ul>" + "".join(f"<li>{inline(i)}</li>" for i in items) + "</ul>"
        case Finding():
            return f"<p>{finding_html(block)}</p>"
        case Findings(items):
            return "<ul>" + "".join(f"<li>{finding_html(f)}</li>" for f in items) + "</ul>"
        case Code(text, _):
            return f"<pre><code>{html.escape(text)}</code></pre>"
        case Table():
            return table_html(block, files)
        case FigureBlock():
            return figure_html(block, report_dir, files)
    raise TypeError(f"not a report block: {block!r}")


def section_html(section: Section, report_dir: Path, files: bool = True) -> str:
    """A section: the findings beside the headline figure; an appendix section folded.
    ``files``: the links to the files beside the report (none outside its folder)."""
    heading = f"<h2>{html.escape(section.title)}</h2>"
    if section.part == "findings":
        text = [b for b in section.blocks if not isinstance(b, FigureBlock | Table)]
        shown = [b for b in section.blocks if isinstance(b, FigureBlock | Table)]
        columns = "".join(
            "<div>" + "".join(block_html(b, report_dir, files) for b in part) + "</div>"
            for part in (text, shown)
        )
        return (
            f'<section id="{section.anchor}">{heading}<div class="lead">{columns}</div></section>'
        )
    body = "".join(block_html(b, report_dir, files) for b in section.blocks)
    if section.part == "appendix":
        return (
            f'<details class="appendix" id="{section.anchor}"><summary>{heading}</summary>'
            f"{body}</details>"
        )
    return f'<section id="{section.anchor}">{heading}{body}</section>'


def toc_html(document: Document) -> str:
    """The table of contents, by part."""
    parts = [
        f"<p>{html.escape(PART_TITLES[part])}</p><ol>"
        + "".join(f'<li><a href="#{s.anchor}">{html.escape(s.title)}</a></li>' for s in sections)
        + "</ol>"
        for part, sections in document.parts()
    ]
    return (
        '<nav class="toc" aria-label="Contents"><p class="toc-title">Contents</p>'
        + "".join(parts)
        + "</nav>"
    )


def render_html(document: Document, report_dir: Path) -> str:
    """The page; ``report_dir`` is where the figures' files are read from."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(document.title)}</title><style>{STYLE}</style></head><body>",
        toc_html(document),
        f"<main><h1>{html.escape(document.title)}</h1>",
        f'<p class="subtitle">{inline(document.subtitle)}</p>',
    ]
    for part, sections in document.parts():
        if part != "findings":
            parts.append(f'<p class="part-name">{html.escape(PART_TITLES[part])}</p>')
        parts += [section_html(section, report_dir) for section in sections]
    parts.append("</main></body></html>")
    return "\n".join(parts) + "\n"
