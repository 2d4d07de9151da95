"""``exogen data``: fetch and describe datasets."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from exogen.cli.common import DATA_FLAG, command, console, open_chosen_dataset, print_json
from exogen.cli.progress import announce
from exogen.cli.readable import ReadableCommand, ReadableGroup

app = typer.Typer(
    cls=ReadableGroup, help="Fetch, describe and check datasets.", no_args_is_help=True
)

DEFAULT_DATASET = "pearl-myopro-2023"
DATASET_OPTION = typer.Option(
    None, "--dataset", "-d", metavar="NAME", help=f"Dataset name (default {DEFAULT_DATASET})."
)


@app.command(cls=ReadableCommand)
@command()
def fetch() -> None:
    """Download (or verify the local copy of) every file of the PeARL dataset."""
    from exogen.data.pearl import NAME, fetch_all

    paths = fetch_all()
    console.print(
        f"{len(paths)} files of {NAME} verified; first one at {paths[0]}",
        highlight=False,
        soft_wrap=True,
    )


@app.command(cls=ReadableCommand)
@command()
def info(
    dataset: str | None = DATASET_OPTION,
    data: Path | None = DATA_FLAG,
    as_json: bool = typer.Option(False, "--json", help="Print the rows as JSON records."),
) -> None:
    """A table per participant and task: rows, recordings, threshold blocks, NaN rows."""
    announce("data info")
    source = open_chosen_dataset(dataset, data, DEFAULT_DATASET)
    from exogen.data.summary import task_summary

    summary = task_summary(source)
    if as_json:
        print_json(summary.to_dict(orient="records"))
        return
    table = Table(
        title=f"{source.name}: {summary['participant'].nunique()} participants x "
        f"{summary['task'].nunique()} tasks"
    )
    for column in summary.columns:
        table.add_column(column, justify="right" if column != "task" else "left")
    for record in summary.itertuples(index=False):
        table.add_row(*(str(v) for v in record))
    console.print(table)


from exogen.cli import preprocess_cmd  # noqa: E402  (its commands join this group)

preprocess_cmd.register(app)

from exogen.cli import quality_cmd  # noqa: E402  (its command joins this group)

quality_cmd.register(app)
