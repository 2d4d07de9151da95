"""A usage error that typer finds (an unknown command or flag, a missing argument, a
value of the wrong type) is one ``error:`` line naming the command, exit status 2, like
the errors exogen finds itself; help and ``--version`` still exit 0."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()
CASES = {
    "unknown command": (["nope"], "error: exogen: No such command 'nope'. (exogen --help)"),
    # click names the argument STUDY_DIR before 8.2.1, study_dir since: either is the case
    "missing argument": (["report"], "error: exogen report: missing argument 'study_dir'."),
    "a value of the wrong type": (
        ["report", "--threshold", "abc", "x"],
        "error: exogen report: Invalid value for '--threshold'",
    ),
    "unknown flag": (["models", "--colour"], "error: exogen models: No such option: --colour"),
}


@pytest.mark.parametrize(("arguments", "start"), CASES.values(), ids=CASES.keys())
def test_a_usage_error_is_one_line_and_exit_2(arguments, start):
    result = runner.invoke(app, arguments, prog_name="exogen")
    assert result.exit_code == 2
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.lower().startswith(start.lower()), line


@pytest.mark.parametrize("arguments", [["--help"], ["report", "--help"], ["--version"]])
def test_help_and_version_exit_0(arguments):
    result = runner.invoke(app, arguments, prog_name="exogen")
    assert result.exit_code == 0 and result.stdout.strip()


def test_a_group_without_a_command_shows_its_help_as_before():
    result = runner.invoke(app, ["data"], prog_name="exogen")
    assert result.exit_code == 2
    assert "Usage: exogen data" in result.output and "error:" not in result.output
