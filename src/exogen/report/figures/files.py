"""Writing a figure as ``figures/<name>.png`` and ``.svg`` beside the report, atomically
and reproducibly (no dates or random ids in the files, so a rebuild changes no byte)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

from exogen.atomic import replace_atomically

FIGURES_DIR = "figures"


@dataclass(frozen=True)
class FigureFiles:
    """Where one figure was written, relative to the report directory."""

    png: Path
    svg: Path


def save_figure(figure: Figure, report_dir: Path, name: str) -> FigureFiles:
    """Write ``figures/<name>.png`` and ``.svg`` under the report directory."""
    files = FigureFiles(Path(FIGURES_DIR) / f"{name}.png", Path(FIGURES_DIR) / f"{name}.svg")
    with matplotlib.rc_context({"svg.hashsalt": "exogen"}):
        replace_atomically(
            report_dir / files.png,
            lambda path: figure.savefig(path, format="png", dpi=110, metadata={"Software": None}),
        )
        figure.set_layout_engine("none")  # keep the layout just computed: draw it as is
        replace_atomically(
            report_dir / files.svg,
            lambda path: figure.savefig(path, format="svg", metadata={"Date": None}),
        )
    return files
