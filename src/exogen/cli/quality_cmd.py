"""``exogen data quality``: what is wrong with the recordings, before any model is fitted.

Registered on the ``exogen data`` group by ``register(app)`` (see ``data_cmd``). Exits with
status 0 when there are only warnings, 4 (``EXIT_CHECK_FAILED``) when a file is unusable (an
``error`` finding).
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.markup import escape

from exogen.cli.common import (
    DATA_FLAG,
    EXIT_CHECK_FAILED,
    command,
    console,
    open_chosen_dataset,
    split_ints,
    split_list,
)
from exogen.cli.listing import Column, print_rows
from exogen.cli.progress import announce
from exogen.cli.readable import ReadableCommand
from exogen.data.quality_limits import QualityLimits, Severity
from exogen.errors import ConfigError

if TYPE_CHECKING:
    from exogen.data.quality import Finding

DEFAULT_DATASET = "pearl-myopro-2023"
_STYLE = {Severity.ERROR: "bold red", Severity.WARNING: "yellow", Severity.INFO: "dim"}
_LIMITS = QualityLimits()

PARTICIPANTS_FLAG = typer.Option(
    None,
    "--participants",
    "-p",
    metavar="N,...",
    help="Only these participants, comma-separated or repeated.",
)
TASKS_FLAG = typer.Option(
    None,
    "--tasks",
    "-t",
    metavar="TASK,...",
    help="Only these task codes, comma-separated or repeated.",
)
SEVERITY_FLAG = typer.Option(
    Severity.INFO,
    "--min-severity",
    metavar="|".join(severity.value for severity in Severity),
    help="Hide findings below this severity.",
)


@command()
def quality(
    files: list[Path] | None = typer.Argument(
        None, help="Processed_data_*.csv or Model_data_*.csv files (instead of --dataset)."
    ),
    dataset: str | None = typer.Option(
        None, "--dataset", "-d", metavar="NAME", help=f"Dataset name (default {DEFAULT_DATASET})."
    ),
    data: Path | None = DATA_FLAG,
    participant: list[str] | None = PARTICIPANTS_FLAG,
    task: list[str] | None = TASKS_FLAG,
    as_json: bool = typer.Option(False, "--json", help="Print the findings as JSON."),
    min_severity: Severity = SEVERITY_FLAG,
    min_std: float = typer.Option(
        _LIMITS.min_std,
        metavar="NUMBER",
        help="Near-constant: population std below this (column units).",
    ),
    max_mode_fraction: float = typer.Option(
        _LIMITS.max_mode_fraction,
        metavar="FRACTION",
        help="Near-constant: most common value on this share of rows.",
    ),
) -> None:
    """Report constant, saturated and duplicate channels, angle drift, recording joins,
    threshold sweeps, time gaps and interpolated IMU rows, per file and per participant."""
    announce("data quality")
    from exogen.data.quality import assess_dataset, assess_files, findings_to_json, worst_severity

    limits = QualityLimits(min_std=min_std, max_mode_fraction=max_mode_fraction)
    if files:
        if dataset is not None or data is not None or participant or task:
            raise ConfigError("give files or --dataset/--data/--participants/--tasks, not both")
        findings = assess_files(files, limits)
        title = f"{len(files)} file(s)"
    else:
        source = open_chosen_dataset(dataset, data, DEFAULT_DATASET)
        findings = assess_dataset(
            source, split_ints(participant, "--participants"), split_list(task), limits
        )
        title = source.name
    shown = [f for f in findings if f.severity.rank >= min_severity.rank]
    if as_json:
        sys.stdout.write(findings_to_json(shown) + "\n")
    else:
        _print_table(shown, title)
        _print_counts(findings)
    if worst_severity(findings) is Severity.ERROR:
        raise typer.Exit(code=EXIT_CHECK_FAILED)


#: the terminal width from which the findings are a table (below it, a list)
WIDE = 160
FINDING_COLUMNS = (
    Column("severity", role="lead"),
    Column("check", role="lead"),
    Column("p", justify="right"),
    Column("task"),
    Column("file"),
    Column("column"),
    Column("row", justify="right"),
    Column("value", justify="right"),
    Column("message", role="paragraph", label=False),
)


def _print_table(findings: list[Finding], title: str) -> None:
    rows = [
        (
            f"[{_STYLE[f.severity]}]{f.severity}[/]",
            f.check,
            _text(f.participant),
            _text(f.task),
            escape(Path(f.file).name) if f.file else "",
            _text(f.column),
            _text(f.row),
            _text(f.value),
            escape(f.message),
        )
        for f in findings
    ]
    print_rows(f"data quality: {escape(title)}", FINDING_COLUMNS, rows, min_width=WIDE)


def _print_counts(findings: list[Finding]) -> None:
    counts = Counter((f.check, f.severity) for f in findings)
    summary = ", ".join(f"{check} {n} {severity}" for (check, severity), n in counts.items())
    console.print(f"{len(findings)} finding(s): {summary or 'none'}", highlight=False)


def _text(value: object) -> str:
    if value is None:
        return ""
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def register(app: typer.Typer) -> None:
    """Add ``quality`` to the ``exogen data`` group."""
    app.command("quality", cls=ReadableCommand)(quality)
