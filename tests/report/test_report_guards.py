"""``exogen report``: a threshold no R² can reach is refused before anything is read or
written, and the data caveats measured on the PeARL files appear only in a report of the
PeARL dataset."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.report.sections.caveats import is_pearl_study
from tests.files import hashes

runner = CliRunner()


@pytest.fixture
def study(tmp_path: Path) -> Path:
    """A small synthetic study, reported once."""
    config = tmp_path / "study.yaml"
    config.write_text(
        "dataset: {name: synthetic, params: {participants: 1, blocks: 2}}\n"
        "algorithms: [ridge]\nn_jobs: 1\n"
    )
    out = tmp_path / "study"
    result = runner.invoke(app, ["study", "-c", str(config), "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    assert runner.invoke(app, ["report", str(out)]).exit_code == 0
    return out


@pytest.mark.parametrize("threshold", ["150", "-5", "nan"])
def test_a_threshold_outside_0_to_100_is_refused(study, threshold):
    before = hashes(study)
    result = runner.invoke(app, ["report", str(study), "--threshold", threshold])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: --threshold: {float(threshold):g} is not a reachable R²")
    assert line.endswith("valid: 0 to 100 (the paper's: 80)")
    assert hashes(study) == before


def test_the_pearl_caveats_are_left_out_of_another_datasets_report(study):
    text = (study / "report" / "report.md").read_text(encoding="utf-8")
    assert "Files of 4 MiB or more upstream" not in text and "Data caveats" not in text
    shutil.rmtree(study / "report")


def test_the_caveats_are_for_the_pearl_dataset_only():
    assert is_pearl_study({"dataset": {"name": "pearl-myopro-2023"}})
    assert is_pearl_study({"dataset": "pearl-myopro-2023"})
    assert not is_pearl_study({"dataset": {"name": "folder", "params": {"path": "lab"}}})
    assert not is_pearl_study(None)


def test_a_results_table_that_is_a_folder_is_named_so(tmp_path):
    """The fresh probe: "no results.parquet here" of a folder that has one, as a folder."""
    (tmp_path / "results.parquet").mkdir()
    before = hashes(tmp_path)
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 3, result.output
    assert result.stderr.strip() == (
        f"error: file {tmp_path / 'results.parquet'}: is a folder, not a file"
    )
    assert hashes(tmp_path) == before and not (tmp_path / "report").exists()
