"""At 80 columns, `exogen models` and `exogen data quality` split no word and no value:
every whitespace-separated token of what they show (taken from the registry and from
`exogen data quality --json`, not from the rendering) appears whole in the text."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.models.registry import MODELS

runner = CliRunner()
NARROW = {"COLUMNS": "80"}


def tokens(text: str) -> set[str]:
    """The whitespace-separated words of ``text``, the table's box characters and quotes
    dropped (JSON holds a kernel as text, which the listing shows as the object)."""
    boxes = "│┃┏┓┗┛┡┩└┘┌┐├┤┳┻╇━─╭╮╰╯"
    return set(text.translate({ord(c): " " for c in boxes}).replace("'", "").split())


def test_models_at_80_columns_keep_every_name_and_value_whole():
    result = runner.invoke(app, ["models"], env=NARROW)
    assert result.exit_code == 0, result.output
    assert max(len(line) for line in result.stdout.splitlines()) <= 80
    shown = tokens(result.stdout)
    for spec in MODELS.values():
        expected = [spec.name, *spec.summary.split(), spec.kind]
        expected += [f"{k}={v!r}" for k, v in spec.defaults.items()]
        expected += [f"{k}={list(v)!r}" for k, v in spec.tune_grid.items()]
        assert tokens(" ".join(expected)) <= shown, sorted(set(expected) - shown)


def test_the_wide_models_table_is_still_a_table():
    result = runner.invoke(app, ["models"], env={"COLUMNS": "200"})
    assert "┃ name" in result.stdout and "lwpr (LWPR)" in result.stdout


@pytest.mark.parametrize("where", [["-d", "synthetic"], ["-p", "1", "-t", "H,E"]])
def test_data_quality_at_80_columns_keeps_every_word_whole(where, request):
    if "-p" in where:
        request.getfixturevalue("pearl_root")  # the PeARL files, or a skip
    found = json.loads(runner.invoke(app, ["data", "quality", *where, "--json"]).stdout)
    result = runner.invoke(app, ["data", "quality", *where], env=NARROW)
    assert result.exit_code == 0, result.output
    assert max(len(line) for line in result.stdout.splitlines()) <= 80
    shown = tokens(result.stdout)
    findings = found["findings"] if isinstance(found, dict) else found
    assert findings
    for finding in findings:
        expected = [finding["severity"], finding["check"], *finding["message"].split()]
        expected += [str(finding[k]) for k in ("column", "task") if finding.get(k)]
        assert set(expected) <= shown, sorted(set(expected) - shown)
    assert f"{len(findings)} finding(s)" in " ".join(result.stdout.split())
