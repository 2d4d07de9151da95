"""``exogen plot``: the figures of a fitted model on a recording (or of a predictions
CSV), as PNG and SVG files in a folder (``exogen.experiments.plots``)."""

from __future__ import annotations

from pathlib import Path

import typer

from exogen.cli.common import command, console
from exogen.cli.progress import announce
from exogen.errors import ConfigError


@command()
def plot(
    files: list[Path] = typer.Argument(
        ...,
        metavar="FILES...",
        help="A model file of `exogen fit` and a Processed-format CSV (every figure), or a "
        "predictions CSV of `exogen predict` (the trajectories, and the reliability "
        "diagram when written with --intervals).",
    ),
    out: Path = typer.Option(
        ..., "--out", "-o", metavar="PATH", help="The folder to write the figures in."
    ),
    start: int | None = typer.Option(
        None,
        "--start",
        metavar="ROW",
        help="The recorded row the rollout starts from (default: the first with the "
        "model's history and the steps in its threshold block).",
    ),
    steps: int | None = typer.Option(
        None,
        "--steps",
        metavar="N",
        help="The steps of the rollout, 20 per second (default 40).",
    ),
) -> None:
    """Draw predicted against recorded states (trajectories.png), a rollout from a
    recorded row with the model's one-step intervals (rollout.png) and the intervals'
    measured coverage against their levels (reliability.png), each also as SVG."""
    announce("plot")
    from exogen.experiments.plots import plot_model, plot_predictions

    if len(files) == 2:
        plotted = plot_model(files[0], files[1], out, start=start, steps=steps)
    elif len(files) == 1 and start is None and steps is None:
        plotted = plot_predictions(files[0], out)
    elif len(files) == 1:
        raise ConfigError(
            "--start, --steps: a rollout needs the model: exogen plot MODEL RECORDING"
        )
    else:
        raise ConfigError(
            f"exogen plot takes a model file and a recording, or a predictions CSV; got "
            f"{len(files)} files"
        )
    for png, svg in zip(plotted.files[::2], plotted.files[1::2], strict=True):
        console.print(f"{png} (and {svg.name})", highlight=False, soft_wrap=True)
    measured = plotted.figures.coverage
    for level, rows in () if measured is None else measured.groupby("level", sort=False):
        shares = ", ".join(f"{r.quantity} {r.coverage:.1%}" for r in rows.itertuples())
        counted = f"{int(rows['n'].max()):,} rows"
        line = f"coverage of the {level:g} intervals ({counted}): {shares}"
        console.print(line, highlight=False, soft_wrap=True)
    for note in plotted.figures.notes:
        console.print(note, highlight=False, soft_wrap=True)
