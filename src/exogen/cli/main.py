"""The ``exogen`` command. Each concern adds its sub-commands from its own cli module."""

from __future__ import annotations

import typer

from exogen.cli import (
    choose_cmd,
    data_cmd,
    fit_cmd,
    models_cmd,
    plan_cmd,
    plot_cmd,
    report_cmd,
    sensitivity_cmd,
    study_cmd,
)
from exogen.cli.common import EXIT_STATUSES, OneLineErrors, run_as_whole_process
from exogen.cli.readable import ReadableCommand, ReadableGroup
from exogen.version import __version__


class RootGroup(ReadableGroup, OneLineErrors):
    """``exogen`` itself: one-line usage errors, and help that reads as the commands'."""


app = typer.Typer(
    cls=RootGroup,
    help="exogen: learn exoskeleton dynamics models and measure how they generalize across "
    "motion tasks.",
    epilog=EXIT_STATUSES,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"exogen {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: bool = typer.Option(
        False,
        "--version",
        callback=_print_version,
        is_eager=True,
        help="Print exogen's version and exit.",
    ),
) -> None:
    """The options of ``exogen`` itself, before a command (the app's help describes it)."""


app.add_typer(data_cmd.app, name="data")
app.add_typer(models_cmd.app, name="models")
app.command("study", cls=ReadableCommand)(study_cmd.study)
app.command("report", cls=ReadableCommand)(report_cmd.report)
app.command("sensitivity", cls=ReadableCommand)(sensitivity_cmd.sensitivity)
app.command("fit", cls=ReadableCommand)(fit_cmd.fit)
app.command("predict", cls=ReadableCommand)(fit_cmd.predict)
app.command("plot", cls=ReadableCommand)(plot_cmd.plot)
app.command("plan", cls=ReadableCommand)(plan_cmd.plan)
app.command("choose", cls=ReadableCommand)(choose_cmd.choose)


def run() -> None:
    """``exogen`` (the console script and ``python -m exogen``)."""
    run_as_whole_process()
    app(prog_name="exogen")
