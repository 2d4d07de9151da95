"""An error that is not the user's (a bug) is one line naming the file its traceback was
saved to, exit status 1, in every command and on every version of typer the install
allows (typer 0.2x ships its own copy of click without ``exceptions.Abort``, and the
error path named it: a double traceback). A SIGTERM to a program that runs a command
in-process (a test run) reaches that program instead of becoming the command's status."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest
from typer.main import get_command
from typer.testing import CliRunner

import exogen.cli.common as common
from exogen.cli.main import app
from tests.cli.command_tree import leaf_commands

REPO = Path(__file__).resolve().parents[2]
runner = CliRunner()
COMMANDS = leaf_commands(get_command(app))


def _required_arguments(command: Any) -> list[str]:
    """A command line that parses: ``1`` for every required parameter (a number, a name
    and a path alike; the command fails before it reads them)."""
    words: list[str] = []
    for param in command.params:
        if param.required:
            words += ["1"] if param.param_type_name == "argument" else [param.opts[0], "1"]
    return words


@contextlib.contextmanager
def _a_bug() -> Any:
    raise RuntimeError("something exogen did not expect\nover two lines")
    yield  # pragma: no cover


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_bug_in_any_command_is_one_line_naming_its_saved_traceback(name, monkeypatch, tmp_path):
    monkeypatch.setenv("EXOGEN_CACHE_DIR", str(tmp_path))
    # every command runs its function inside this block: a bug raised there is a bug
    # raised by the command, whatever its arguments
    monkeypatch.setattr(common, "_terminable", _a_bug)
    words = name.split()[1:]
    result = runner.invoke(app, [*words, *_required_arguments(COMMANDS[name])])
    assert result.exit_code == 1, (name, result.output)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, (name, result.stderr)
    (saved,) = (tmp_path / "errors").iterdir()
    assert lines[0] == (
        "error: internal error (a bug in exogen, not in your input): RuntimeError: something "
        f"exogen did not expect over two lines; its traceback is in {saved}; please report "
        "it with that file"
    )
    text = saved.read_text()
    assert "Traceback (most recent call last)" in text and "_a_bug" in text
    assert text.startswith("command: ") and "exogen " in text.splitlines()[1]


def test_a_bug_outside_any_command_is_one_line_too(monkeypatch, tmp_path):
    """A parameter's callback (``--version``) runs before any command."""
    monkeypatch.setenv("EXOGEN_CACHE_DIR", str(tmp_path))

    def broken(*args: Any, **kwargs: Any) -> None:
        raise KeyError("version")

    monkeypatch.setattr("exogen.cli.main.typer.echo", broken)
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 1
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.startswith("error: internal error (a bug in exogen, not in your input): ")
    assert "KeyError: 'version'" in line and str(tmp_path / "errors") in line


def test_a_traceback_that_cannot_be_saved_is_printed_after_the_line(monkeypatch, tmp_path):
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("EXOGEN_CACHE_DIR", str(blocker))
    monkeypatch.setattr(common, "_terminable", _a_bug)
    result = runner.invoke(app, ["models"])
    assert result.exit_code == 1
    first, *rest = result.stderr.splitlines()
    assert first.endswith("its traceback follows; please report it")
    assert rest[0] == "Traceback (most recent call last):"
    assert "RuntimeError: something exogen did not expect" in "\n".join(rest)


def test_the_user_errors_keep_their_statuses_beside_the_bugs(tmp_path):
    """What the bug path must not swallow: typer's usage errors (2), a command's own exit
    status (4 of a failed check), an ExogenError (2 for a folder that is not a study's,
    3 for a damaged results table)."""
    assert runner.invoke(app, ["models", "--colour"]).exit_code == 2
    broken = tmp_path / "participant1" / "Processed_data_H.csv"
    broken.parent.mkdir()
    broken.write_text("a,b\n1,2\n")
    assert runner.invoke(app, ["data", "quality", str(broken)]).exit_code == 4
    assert runner.invoke(app, ["report", str(tmp_path)]).exit_code == 2
    damaged = tmp_path / "study"
    damaged.mkdir()
    (damaged / "results.parquet").write_bytes(b"not a parquet file")
    assert runner.invoke(app, ["report", str(damaged)]).exit_code == 3


def test_the_error_path_names_no_internals_of_typer_or_click():
    source = (REPO / "src" / "exogen" / "cli" / "common.py").read_text()
    for internal in ("_click", "click.exceptions", "import click", "typer._"):
        assert internal not in source, internal


SLOW_COMMAND = """
import sys, time
import typer
from typer.testing import CliRunner
from exogen.cli.common import command

app = typer.Typer()

@app.command()
@command()
def slow() -> None:
    print("started", file=sys.__stdout__, flush=True)  # CliRunner captures stdout
    time.sleep(60)

@app.command()
@command()
def other() -> None:
    pass

result = CliRunner().invoke(app, ["slow"])
print("the program went on after the command, status", result.exit_code, flush=True)
"""


def test_a_sigterm_stops_a_program_that_runs_a_command_in_process(tmp_path):
    script = tmp_path / "in_process.py"
    script.write_text(textwrap.dedent(SLOW_COMMAND))
    env = os.environ | {"PYTHONPATH": str(REPO / "src")}
    process = subprocess.Popen(
        [sys.executable, str(script)], env=env, stdout=subprocess.PIPE, text=True
    )
    assert process.stdout is not None
    started = time.monotonic()
    assert "started" in process.stdout.readline()
    process.send_signal(signal.SIGTERM)
    rest, _ = process.communicate(timeout=30)
    assert process.returncode == -signal.SIGTERM, rest  # ended by the signal itself
    assert "went on" not in rest
    assert time.monotonic() - started < 30
