"""Sizes bounded before anything is allocated, and an empty input list refused: each a
``ConfigError`` of one line (exit 2) naming the field, with nothing written."""

from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.samples.selection import MAX_TRIAL_POINTS

SYNTHETIC = {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}
CASES = {
    "a runaway trial length": (
        {"selection": {"kind": "averaged_trials", "length": 10_000_000}},
        f"field 'selection.length': 4 trials of 10000000 points are 40000000 points per "
        f"task, above the bound of {MAX_TRIAL_POINTS}",
    ),
    "no inputs": ({"inputs": []}, "field 'inputs': no input columns: name at least one"),
}


@pytest.mark.parametrize(("fields", "words"), CASES.values(), ids=CASES.keys())
def test_refused_in_one_line_before_anything_is_written(tmp_path, fields, words):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"dataset": SYNTHETIC, "algorithms": ["ridge"], **fields}))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["study", "-c", str(config), "--out", str(out), "-q"])
    assert result.exit_code == 2, result.output
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.startswith("error:") and words in line, line
    assert not out.exists()
