"""``exogen report DIR``: the study report (HTML and Markdown) from a study directory."""

from __future__ import annotations

from pathlib import Path

import typer

from exogen.cli.common import command, console
from exogen.cli.progress import announce


@command()
def report(
    study_dir: Path = typer.Argument(..., help="The --out directory of `exogen study`."),
    threshold: float = typer.Option(
        80.0,
        "--threshold",
        metavar="PERCENT",
        help="R² threshold (%, 0 to 100) of the threshold analysis (paper 80).",
    ),
) -> None:
    """Write STUDY_DIR/report/index.html and report.md, with figures/ and tables/."""
    announce("report")
    from exogen.report import build_report

    index = build_report(study_dir, threshold=threshold)
    console.print(
        f"report written: {index} (and {index.with_name('report.md').name})",
        highlight=False,
        soft_wrap=True,
    )
