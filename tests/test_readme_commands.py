"""Every shell command of the README runs as written, from a folder that holds what a
fresh clone holds (``examples/``), and writes only under ``runs/``.

Two kinds of command are not run here, and why:

- the installs (``python3 -m venv .venv && .venv/bin/pip install -e .``, then ``-e
  '.[dev]'``) and the test commands (``.venv/bin/python -m pytest -q -n auto --dist
  loadfile``, and with ``-m "not slow"``): ``.ci/run`` installs the dev extra and runs
  the full suite exactly as written, which ``test_the_test_commands_are_what_ci_runs`` checks;
- the studies as sized in the README (the default study takes 45 s to 8 min of wall time):
  a study command that does not choose its participants, tasks and algorithms runs here
  on participant 1, tasks H and V, KNN and ridge, in one process (``SMALL_STUDY``), added
  as flags (which win over a config file),
  so that the whole file stays within about a minute of CPU. Everything else of the
  command (its config file, output folder, later commands reading that folder) is as
  written.

Commands mentioned inline in the prose (e.g. the forecast preset, 36 min) are too slow to
run; ``test_every_inline_command_parses`` checks that each names a real command and
flags it has.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shlex
import shutil
import tomllib
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: the flags a study command gets when it does not give them itself (see the docstring)
SMALL_STUDY = {
    ("-p", "--participants"): "1",
    ("-t", "--tasks"): "H,V",
    ("-a", "--algorithms"): "knn,ridge",
    ("-j", "--n-jobs"): "1",
}
#: the install and the test run: .ci/run performs them (checked below)
CI_RUNS = ("python3 -m venv", ".venv/bin/pip install", ".venv/bin/python -m pytest")

runner = CliRunner()


def shell_commands(text: str) -> list[str]:
    """The commands of the ```bash blocks, in order: backslash continuations joined,
    comments dropped, ``a && b`` split into its commands."""
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", text, flags=re.DOTALL):
        for line in block.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words:
                commands.extend(part.strip() for part in shlex.join(words).split(" '&&' "))
    return commands


def exogen_arguments(command: str) -> list[str]:
    """The arguments after ``exogen`` (or ``.venv/bin/exogen``), with ``$VARIABLES``
    expanded as the shell would."""
    program, *arguments = shlex.split(command)
    assert program in ("exogen", ".venv/bin/exogen"), command
    return [os.path.expandvars(argument) for argument in arguments]


def small(arguments: list[str]) -> list[str]:
    """A study's arguments with the ``SMALL_STUDY`` flags it does not give itself."""
    if arguments[0] != "study":
        return arguments
    added = [
        [names[0], value]
        for names, value in SMALL_STUDY.items()
        if not any(argument in names for argument in arguments)
    ]
    return arguments + [word for pair in added for word in pair]


def files_under(folder: Path) -> dict[str, str]:
    """Every file below ``folder`` (relative path -> sha256)."""
    return {
        str(path.relative_to(folder)): hashlib.sha256(path.read_bytes()).hexdigest()
        for path in folder.rglob("*")
        if path.is_file()
    }


#: the Quickstart's commands, as ``shell_commands`` gives them
USER_INSTALL = ".venv/bin/pip install -e ."
DEV_INSTALL = ".venv/bin/pip install -e '.[dev]'"
FULL_TESTS = ".venv/bin/python -m pytest -q -n auto --dist loadfile"
FAST_TESTS = ".venv/bin/python -m pytest -q -n auto --dist loadfile -m 'not slow'"


def test_the_readme_has_the_commands_this_file_expects():
    commands = shell_commands(README.read_text(encoding="utf-8"))
    assert commands[:3] == [
        "python3 -m venv .venv",
        USER_INSTALL,  # the runtime install: what the main job needs, no test tools
        ".venv/bin/exogen study --out runs/paper",
    ]
    tests = commands.index(DEV_INSTALL)
    assert commands[tests : tests + 3] == [DEV_INSTALL, FAST_TESTS, FULL_TESTS]
    assert "exogen report runs/paper" in commands


def ci_commands() -> list[str]:
    """The commands of ``.ci/run`` (comments and ``--quiet`` dropped, quotes as
    ``shell_commands`` writes them)."""
    found = []
    for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines():
        words = [w for w in shlex.split(line, comments=True) if w != "--quiet"]
        if words:
            found.append(shlex.join(words))
    return found


def test_the_test_commands_are_what_ci_runs():
    """CI installs the dev extra and runs the full suite exactly as the README says; the
    fast command is the full one with the ``slow`` marker left out, a marker pytest knows
    (``--strict-markers``: a misspelled mark fails)."""
    ci = ci_commands()
    assert "python3 -m venv .venv" in ci
    assert DEV_INSTALL in ci and FULL_TESTS in ci
    options = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    pytest_options = options["tool"]["pytest"]["ini_options"]
    assert "--strict-markers" in pytest_options["addopts"].split()
    assert any(marker.startswith("slow:") for marker in pytest_options["markers"])


def measured_commands(text: str) -> list[str]:
    """The commands the Quickstart's figures were measured with: each ``time ...`` code
    span (``time`` and ``bash -c`` dropped), split at ``&&``."""
    quickstart = text[text.index("## Quickstart") : text.index("### Three things to try next")]
    found = []
    for span in re.findall(r"`time ([^`]+)`", quickstart):
        words = shlex.split(span)
        if words[:2] == ["bash", "-c"]:
            words = shlex.split(words[2])
        found.extend(part.strip() for part in shlex.join(words).split(" '&&' "))
    return found


def test_each_figure_was_measured_with_the_command_it_is_given_for():
    text = " ".join(README.read_text(encoding="utf-8").split())
    measured = measured_commands(text)
    assert measured == ["python3 -m venv .venv", USER_INSTALL, DEV_INSTALL, FAST_TESTS]
    assert set(measured) <= set(shell_commands(README.read_text(encoding="utf-8")))


def test_every_readme_command_runs_as_written(pearl_root, tmp_path, monkeypatch):
    monkeypatch.setenv("EXOGEN_DATA_DIR", str(pearl_root.parent))
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    before = files_under(tmp_path)
    monkeypatch.chdir(tmp_path)
    commands = shell_commands(README.read_text(encoding="utf-8"))
    for command in commands:
        if command.startswith(CI_RUNS):
            continue
        result = runner.invoke(app, small(exogen_arguments(command)))
        assert result.exit_code == 0, f"{command}\n{result.output}"
    after = files_under(tmp_path)
    assert {name: after[name] for name in before} == before  # examples/ untouched
    assert all(name.startswith("runs/") for name in set(after) - set(before))
    predictions = pd.read_csv(tmp_path / "runs" / "predictions.csv")
    recording = pd.read_csv(pearl_root / "participant1" / "Processed_data_V.csv")
    assert len(predictions) == len(recording)  # one row per input row, as the README says
    assert (tmp_path / "runs" / "paper" / "report" / "index.html").is_file()


@pytest.mark.parametrize("as_json", [False, True], ids=["table", "json"])
def test_the_study_ends_by_naming_the_report_command_and_page(tmp_path, as_json):
    out = tmp_path / "runs" / "synthetic"
    result = runner.invoke(
        app,
        [
            "study",
            *("--dataset", "synthetic", "-p", "1", "-t", "H,V", "-a", "knn"),
            *("-j", "1", "--no-progress", "--out", str(out)),
            *(["--json"] if as_json else []),
        ],
    )
    assert result.exit_code == 0, result.output
    # beside --json, stdout holds the JSON alone and the line goes to stderr
    if as_json:
        assert json.loads(result.stdout)["algorithms"][0]["algorithm"] == "knn"
    shown = result.stderr if as_json else result.stdout
    last = shown.strip().splitlines()[-1]
    assert last == f"Next: exogen report {out}   then open {out / 'report' / 'index.html'}"


def inline_commands(text: str) -> list[str]:
    """The ``exogen ...`` code spans of the prose (outside the fenced blocks)."""
    prose = re.sub(r"```.*?```", "", text, flags=re.DOTALL).replace("\n", " ")
    return [span for span in re.findall(r"`(exogen [^`]+)`", prose) if " " in span]


@pytest.mark.parametrize("span", inline_commands(README.read_text(encoding="utf-8")))
def test_every_inline_command_parses(span):
    """``--help`` is read after the other words are parsed: an unknown command or flag
    still fails (exit 2); flag values are not checked."""
    result = runner.invoke(app, [*shlex.split(span)[1:], "--help"])
    assert result.exit_code == 0, f"{span}\n{result.output}"
