"""The ``exogen`` command. Each concern adds its sub-commands from its own cli module."""

from __future__ import annotations

import typer

from exogen.cli import data_cmd, models_cmd, report_cmd, sensitivity_cmd, study_cmd

app = typer.Typer(
    help="exogen: learn exoskeleton dynamics models and measure how they generalize across "
    "motion tasks.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)
app.add_typer(data_cmd.app, name="data")
app.command("models")(models_cmd.models)
app.command("study")(study_cmd.study)
app.command("report")(report_cmd.report)
app.command("sensitivity")(sensitivity_cmd.sensitivity)
