"""Output read by another program (``exogen data fetch | cat``, a log) keeps each path on
one line: rich wraps a pipe's text at 80 columns, which would split a long path in two."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

import exogen.data.pearl as pearl
from exogen.cli.main import app

runner = CliRunner()


def test_data_fetch_prints_a_long_path_on_one_line(tmp_path, monkeypatch):
    deep = tmp_path.joinpath(*["a-folder-of-recordings"] * 5, "Model_data_20231212-104544_V.csv")
    assert len(str(deep)) > 120
    monkeypatch.setattr(pearl, "fetch_all", lambda: [deep, deep.with_name("other.csv")])
    result = runner.invoke(app, ["data", "fetch"], env={"COLUMNS": None})
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines == [f"2 files of {pearl.NAME} verified; first one at {deep}"]


def test_data_fetch_through_a_pipe_keeps_each_path_whole(pearl_root):
    """The real command in a pipe, as a user runs it: every path it prints is a file."""
    shown = subprocess.run(
        [sys.executable, "-m", "exogen", "data", "fetch"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    paths = [word for word in shown.split() if "/" in word]
    assert paths and all(Path(path).is_file() for path in paths), shown
    assert all(any(path in line for line in shown.splitlines()) for path in paths)
