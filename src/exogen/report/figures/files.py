"""Writing a figure as ``figures/<name>.png`` and ``.svg`` beside the report (or, for
``exogen plot``, as any two paths: ``write_figure``), atomically
and reproducibly (no dates or random ids in the files, so a rebuild changes no byte).

The PNG is quantized to a palette of ``PALETTE_COLOURS`` colours (no dithering): a figure
of flat fills, lines and text loses nothing a reader sees, and the file shrinks to about a
third, which keeps the self-contained HTML page within its size budget.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure
from PIL import Image

from exogen.atomic import replace_atomically, write_atomic

FIGURES_DIR = "figures"
PALETTE_COLOURS = 256
DPI = 110


@dataclass(frozen=True)
class FigureFiles:
    """Where one figure was written, relative to the report directory."""

    png: Path
    svg: Path


def compressed_png(figure: Figure) -> bytes:
    """The figure as a palette PNG (``PALETTE_COLOURS`` colours, no dithering)."""
    rendered = io.BytesIO()
    figure.savefig(rendered, format="png", dpi=DPI, metadata={"Software": None})
    image = Image.open(rendered).convert("RGB")
    palette = image.quantize(
        colors=PALETTE_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    packed = io.BytesIO()
    palette.save(packed, format="PNG", optimize=True)
    return packed.getvalue()


def save_figure(figure: Figure, report_dir: Path, name: str) -> FigureFiles:
    """Write ``figures/<name>.png`` and ``.svg`` under the report directory."""
    files = FigureFiles(Path(FIGURES_DIR) / f"{name}.png", Path(FIGURES_DIR) / f"{name}.svg")
    write_figure(figure, report_dir / files.png, report_dir / files.svg)
    return files


def write_figure(figure: Figure, png: Path, svg: Path) -> None:
    """Write the figure as the PNG ``png`` and the SVG ``svg``, each atomically."""
    with matplotlib.rc_context({"svg.hashsalt": "exogen"}):
        write_atomic(png, compressed_png(figure))
        figure.set_layout_engine("none")  # keep the layout just computed: draw it as is
        replace_atomically(
            svg, lambda path: figure.savefig(path, format="svg", metadata={"Date": None})
        )
