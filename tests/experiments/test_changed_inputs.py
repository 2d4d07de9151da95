"""Rerunning a study after one of its recordings changed names the participant, the task
and the file that changed, and how many units that computed again; a rerun of unchanged
data says nothing of the kind and gives the same table, byte for byte."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from tests.data.folder_helpers import processed_folder, ridge_study

runner = CliRunner()


def run(config: Path, out: Path) -> list[str]:
    result = runner.invoke(app, ["study", "-c", str(config), "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    return result.stdout.splitlines()


def units(lines: list[str]) -> tuple[int, int]:
    (line,) = [line for line in lines if line.startswith("Units: ")]
    found = re.match(r"Units: (\d+) computed, (\d+) reused", line)
    assert found, line
    return int(found[1]), int(found[2])


@pytest.fixture
def study(tmp_path) -> tuple[Path, Path, Path, list[str]]:
    """A study of ridge on a folder of two participants' crafted H and V files."""
    root = processed_folder(tmp_path / "lab", n_rows=60)
    config = ridge_study(root, tmp_path / "study.yaml")
    out = tmp_path / "study"
    return root, config, out, run(config, out)


def test_a_changed_recording_is_named_with_the_units_computed_again(study):
    root, config, out, first = study
    computed, reused = units(first)
    assert reused == 0 and computed % 2 == 0  # the same units for each participant
    path = root / "participant2" / "Processed_data_V.csv"
    raw = pd.read_csv(path, index_col=0)
    raw.loc[3, "Bi_cl_effort"] += 1.0
    raw.to_csv(path)
    again = run(config, out)
    assert units(again) == (computed // 2, computed // 2)  # participant 2's, then 1's
    (line,) = [line for line in again if line.startswith("Changed since")]
    assert line == (
        "Changed since this study was written: participant 2, task V (file "
        f"participant2/Processed_data_V.csv): {computed // 2} unit(s) computed again, "
        f"{computed // 2} reused"
    )


def test_a_rerun_of_unchanged_data_names_no_change_and_gives_the_same_table(study):
    _, config, out, first = study
    before = hashlib.sha256((out / "results.parquet").read_bytes()).hexdigest()
    again = run(config, out)
    assert not [line for line in [*first, *again] if line.startswith("Changed since")]
    assert units(again) == (0, units(first)[0])
    assert hashlib.sha256((out / "results.parquet").read_bytes()).hexdigest() == before
