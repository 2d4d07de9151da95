"""Every ``--help`` reads well at 80 columns: no ``<bool>`` on a flag, no Python type name
(``<str>``, ``<list[str]>``, ``<path>``) where a word belongs, no option name or word cut
(``--participants,--part…``), the usage line in capitals (``MODEL INPUT``, not
``{model} {INPUT}``), and the list of commands wrapped where the column ends, never where
a docstring's source line ended."""

from __future__ import annotations

import itertools
import re
from typing import Any

import pytest
import typer
from typer.main import get_command
from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()
NARROW = {"COLUMNS": "80"}
#: what typer shows for a parameter that has no metavar in words
TYPE_NAMES = re.compile(r"<(bool|str|int|float|path|Path)>|list\[|\b(TEXT|INTEGER|FLOAT|BOOLEAN)\b")
BOX = "│╭╮╰╯─"


def command_paths(group: Any, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every group and command under ``group``, as the words that name it."""
    found = [prefix]
    if hasattr(group, "list_commands"):
        context = typer.Context(group)
        for name in group.list_commands(context):
            found += command_paths(group.get_command(context, name), (*prefix, name))
    return found


COMMANDS = command_paths(get_command(app))


def help_of(words: tuple[str, ...]) -> str:
    result = runner.invoke(app, [*words, "--help"], env=NARROW)
    assert result.exit_code == 0, result.output
    return result.stdout


def test_every_command_is_listed():
    names = {" ".join(words) for words in COMMANDS}
    assert {"", "study", "predict", "data quality", "data fetch", "models show"} <= names
    assert len(names) == 18


@pytest.mark.parametrize("words", COMMANDS, ids=lambda words: " ".join(words) or "exogen")
def test_help_at_80_columns_has_no_type_name_and_no_cut_word(words):
    text = help_of(words)
    assert max(len(line) for line in text.splitlines()) <= 80
    assert "<bool>" not in text
    assert not TYPE_NAMES.search(text), TYPE_NAMES.search(text)
    assert "…" not in text  # rich's mark of a cut name or word
    usage = next(line for line in text.splitlines() if "Usage:" in line)
    assert "{" not in usage
    assert usage.split()[-1].isupper() or usage.endswith("...")


def test_a_flag_shows_no_value_and_a_valued_option_its_words():
    text = help_of(("study",))
    rows = {line.split()[1]: line for line in text.splitlines() if line.startswith("│ --")}
    for flag in ("--json", "--csv", "--force", "--no-progress", "--help"):
        assert rows[flag].split()[2][0].isupper()  # the help text follows the name
    assert rows["--out"].split()[3] == "PATH"
    assert rows["--participants"].split()[3] == "N,..."
    assert rows["--algorithms"].split()[3] == "NAME,..."


def test_out_reads_path_in_every_command():
    for words in COMMANDS:
        rows = [line.split() for line in help_of(words).splitlines() if "│ --out " in line]
        for row in rows:
            assert row[row.index("--out") + 2 if row[2] == "-o" else 2] == "PATH", words


def test_preset_lists_the_presets_the_config_has():
    from exogen.cli.common import PRESETS
    from exogen.config.study import PRESETS as CONFIG_PRESETS

    assert PRESETS.split("|") == list(CONFIG_PRESETS)
    assert "--preset                paper|full|forecast" in help_of(("study",))


def test_usage_names_the_arguments_in_capitals():
    assert "predict [OPTIONS] MODEL INPUT" in help_of(("predict",))
    assert "report [OPTIONS] STUDY_DIR" in help_of(("report",))
    assert "data quality [OPTIONS] [FILES]..." in help_of(("data", "quality"))


def entries(panel: list[str]) -> list[list[str]]:
    """The rows of a help panel, each as the texts of its lines (the name column cut off);
    a line whose first column holds a name starts a new row."""
    rows: list[list[str]] = []
    for line in panel:
        inner = line.strip(BOX).rstrip()
        if not inner.strip():
            continue
        name, text = inner[:14], inner[14:].strip()
        if name.strip():
            rows.append([text])
        else:
            rows[-1].append(text)
    return rows


def test_the_list_of_commands_wraps_only_where_the_column_ends():
    """A line is broken only when the next word would not fit on it (a greedy wrap): the
    source's line ends inside a docstring do not show."""
    lines = help_of(()).splitlines()
    start = next(k for k, line in enumerate(lines) if "Commands" in line)
    end = next(k for k in range(start, len(lines)) if lines[k].startswith("╰"))
    rows = entries(lines[start + 1 : end])
    width = max(len(text) for row in rows for text in row)
    assert len(rows) == 10
    for row in rows:
        for line, after in itertools.pairwise(row):
            assert len(line) + 1 + len(after.split()[0]) > width, (line, after)
