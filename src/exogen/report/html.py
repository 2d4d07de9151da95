"""Render a report ``Document`` as one self-contained HTML page.

Figures are embedded as base64 PNG, the style sheet is inline, and there is no script and
no external address: the page renders offline from the file alone (the SVG and table
files beside it are linked for download only).
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

import pandas as pd

from exogen.report.document import Bullets, Code, Document, FigureBlock, Paragraph, Table
from exogen.report.tables import MISSING, table_rows

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1200px; padding: 1.5em; color: #111; line-height: 1.45; }
h1 { font-size: 1.7em; } h2 { border-bottom: 2px solid #444; padding-bottom: 0.2em;
     margin-top: 2em; }
nav ol { columns: 2; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.85em; }
th, td { border-bottom: 1px solid #bbb; padding: 0.2em 0.6em; text-align: right; }
th { border-bottom: 2px solid #444; background: #f2f2f2; }
td.key, th.key { text-align: left; }
.scroll { overflow-x: auto; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; height: auto;
                                           border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #333; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
code { background: #f1f1f1; padding: 0 0.2em; }
.files { font-size: 0.85em; color: #444; }
"""

_CODE_SPAN = re.compile(r"`([^`]*)`")


def inline(text: str) -> str:
    """Escape text; backtick spans become ``<code>``."""
    return _CODE_SPAN.sub(lambda m: f"<code>{m.group(1)}</code>", html.escape(text))


def _numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return cell == MISSING
    return True


def table_html(text: pd.DataFrame, index: bool = True) -> str:
    """A table whose index levels and text columns are left-aligned, numbers right-aligned."""
    header, body = table_rows(text, index)
    keys = text.index.nlevels if index else 0
    left = [i < keys or not all(_numeric(row[i]) for row in body) for i in range(len(header))]

    def cells(row: list[str], tag: str) -> str:
        return "".join(
            f"<{tag}{' class=key' if left[i] else ''}>{html.escape(c)}</{tag}>"
            for i, c in enumerate(row)
        )

    rows = "".join(f"<tr>{cells(r, 'td')}</tr>" for r in body)
    return (
        f'<div class="scroll"><table><thead><tr>{cells(header, "th")}</tr></thead>'
        f"<tbody>{rows}</tbody></table></div>"
    )


def _figure(block: FigureBlock, report_dir: Path) -> str:
    data = base64.b64encode((report_dir / block.files.png).read_bytes()).decode("ascii")
    title = html.escape(block.title)
    return (
        f'<figure><img alt="{title}" src="data:image/png;base64,{data}">'
        f"<figcaption><b>{title}.</b> {inline(block.caption)} "
        f'<a href="{html.escape(block.files.svg.as_posix())}">SVG</a></figcaption></figure>'
    )


def render_html(document: Document, report_dir: Path) -> str:
    """The page; ``report_dir`` is where the figures' PNG files are read from."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(document.title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{html.escape(document.title)}</h1><p>{inline(document.subtitle)}</p>",
        "<nav><h2>Contents</h2><ol>",
        *(f'<li><a href="#{s.anchor}">{html.escape(s.title)}</a></li>' for s in document.sections),
        "</ol></nav>",
    ]
    for section in document.sections:
        parts.append(f'<section id="{section.anchor}"><h2>{html.escape(section.title)}</h2>')
        for block in section.blocks:
            match block:
                case Paragraph(text):
                    parts.append(f"<p>{inline(text)}</p>")
                case Bullets(items):
                    parts.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in items) + "</ul>")
                case Code(text, _):
                    parts.append(f"<pre><code>{html.escape(text)}</code></pre>")
                case Table(title, text, files, index):
                    parts.append(f"<h3>{html.escape(title)}</h3>{table_html(text, index)}")
                    if files is not None:
                        links = ", ".join(
                            f'<a href="{html.escape(p.as_posix())}">{name}</a>'
                            for name, p in (
                                ("Markdown", files.markdown),
                                ("LaTeX", files.latex),
                                ("CSV", files.csv),
                            )
                        )
                        parts.append(f'<p class="files">Files: {links}</p>')
                case FigureBlock():
                    parts.append(_figure(block, report_dir))
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
