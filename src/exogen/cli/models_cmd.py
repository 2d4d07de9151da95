"""``exogen models``: the registered regressors and references, their defaults and what is
tuned; ``exogen models show FILE``: the metadata of a model file (``exogen fit``)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from rich.markup import escape
from rich.table import Table

from exogen.cli.common import command, console, print_json
from exogen.cli.listing import Column, print_rows
from exogen.cli.progress import announce
from exogen.cli.readable import ReadableCommand, ReadableGroup

if TYPE_CHECKING:
    from exogen.models.registry import ModelSpec


def _format_params(params: Mapping[str, Any], empty: str) -> str:
    return "\n".join(f"{key}={value!r}" for key, value in params.items()) or empty


app = typer.Typer(
    cls=ReadableGroup, help="The registered models, and the model files of `exogen fit`."
)


@app.callback(invoke_without_command=True)
@command()
def models(
    context: typer.Context,
    as_json: bool = typer.Option(False, "--json", help="Print the models as JSON."),
) -> None:
    """List the regressors: defaults (the paper's settings) and tuned parameters.

    Tuned parameters are chosen by inner cross-validation on the home task."""
    announce("models")
    if context.invoked_subcommand is not None:
        return
    from exogen.models.registry import MODELS  # imports xgboost & co.: only when asked

    if as_json:
        print_json([_record(spec) for spec in MODELS.values()])
        return
    kinds = [_kind(spec) for spec in MODELS.values()]
    twins = len(kinds) - kinds.count("regressor") - kinds.count("reference")
    title = (
        f"{kinds.count('regressor')} regressors, {twins} scalable approximations (run when "
        f"named or by the full preset) and {kinds.count('reference')} references (what a "
        "learned model must beat; run when a study measures skill)"
    )
    rows = [
        (
            f"{spec.name} ({spec.display_name})\n[dim]{escape(spec.summary)}[/]",
            _kind(spec),
            escape(_format_params(spec.defaults, "(library defaults)")),
            escape(_format_params(spec.tune_grid, "-")),
        )
        for spec in MODELS.values()
    ]
    print_rows(title, MODEL_COLUMNS, rows, min_width=WIDE)


#: the terminal width from which the models are a table (below it, a list)
WIDE = 120
MODEL_COLUMNS = (
    Column("name", role="lead"),
    Column("kind"),
    Column("defaults", role="paragraph"),
    Column("tuned", role="paragraph"),
)


def _kind(spec: ModelSpec) -> str:
    """A spec's kind as a reader needs it: a twin says what it approximates."""
    return spec.kind if spec.approximates is None else f"approximation of {spec.approximates}"


def _record(spec: ModelSpec) -> dict[str, Any]:
    return {
        "name": spec.name,
        "display_name": spec.display_name,
        "kind": spec.kind,
        "approximates": spec.approximates,
        "summary": spec.summary,
        "defaults": dict(spec.defaults),
        "tuned": {key: list(values) for key, values in spec.tune_grid.items()},
    }


@app.command("show", cls=ReadableCommand)
@command()
def show(
    file: Path = typer.Argument(..., help="A model file written by `exogen fit`."),
    as_json: bool = typer.Option(False, "--json", help="Print the metadata as JSON."),
) -> None:
    """Print the metadata of a model file (read without loading the model)."""
    from exogen.experiments.model_file import read_metadata

    metadata = read_metadata(file)
    if as_json:
        print_json(metadata)
        return
    table = Table(title=f"model file {escape(str(file))}", show_header=False)
    table.add_column("field")
    table.add_column("value", overflow="fold")
    for key, value in metadata.items():
        shown = value if isinstance(value, str) else json.dumps(value, sort_keys=True)
        table.add_row(key, escape(shown))
    console.print(table)
