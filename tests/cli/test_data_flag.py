"""``--data DIR`` on the commands that read a dataset, and folder paths in config files."""

from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.sensitivity import load_sensitivity_config
from exogen.config.study import load_config
from exogen.data.pearl import CACHE_DIR_ENV
from tests.data.folder_helpers import describe, processed_folder

runner = CliRunner()


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))


@pytest.mark.parametrize(
    "command",
    [["study"], ["sensitivity"], ["data", "info"], ["data", "quality"]],
)
def test_data_and_dataset_together_is_one_line_and_status_2(tmp_path, command):
    root = processed_folder(tmp_path / "lab")
    result = runner.invoke(app, [*command, "--data", str(root), "--dataset", "synthetic"])
    assert result.exit_code == 2, result.output
    assert result.output.strip() == (
        "error: --data and --dataset are mutually exclusive: give one of them"
    )


def test_data_info_reads_a_folder_with_its_own_task_codes(tmp_path):
    root = processed_folder(tmp_path / "lab", participants=(4,), tasks=("CUP", "DOOR"), n_rows=9)
    result = runner.invoke(app, ["data", "info", "--data", str(root), "--json"])
    assert result.exit_code == 0, result.output
    rows = {(r["participant"], r["task"]): r["rows"] for r in json.loads(result.stdout)}
    assert rows == {(4, "CUP"): 9, (4, "DOOR"): 9}


def test_data_quality_assesses_a_folder(tmp_path):
    root = processed_folder(tmp_path / "lab", participants=(1,), tasks=("H",), n_rows=30)
    result = runner.invoke(app, ["data", "quality", "--data", str(root), "--json"])
    assert result.exit_code in (0, 4), result.output
    files = {f["file"] for f in json.loads(result.stdout) if f["file"]}
    assert files == {str(root / "participant1" / "Processed_data_H.csv")}


def test_data_quality_of_files_takes_any_task_code(tmp_path):
    root = processed_folder(tmp_path / "lab", participants=(3,), tasks=("CUP",), n_rows=30)
    path = root / "participant3" / "Processed_data_CUP.csv"
    result = runner.invoke(app, ["data", "quality", str(path), "--json"])
    assert result.exit_code in (0, 4), result.output
    findings = json.loads(result.stdout)
    assert findings and {(f["participant"], f["task"]) for f in findings} == {(3, "CUP")}
    assert "load_failed" not in {f["check"] for f in findings}


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda path: None, "no such folder"),
        (lambda path: path.write_text("x"), "is a file, not a folder"),
        (lambda path: path.symlink_to(path), "is a loop of symbolic links"),
        (lambda path: path.symlink_to(path.with_name("gone")), "which does not exist"),
    ],
)
def test_a_folder_that_is_none_is_a_usage_error_that_says_what_is_there(tmp_path, make, words):
    path = tmp_path / "nope"
    make(path)
    result = runner.invoke(app, ["data", "info", "--data", str(path)])
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: dataset folder {path}: ") and words in line


def test_a_relative_folder_in_a_config_is_relative_to_the_config_file(tmp_path, monkeypatch):
    configs = tmp_path / "configs"
    processed_folder(configs / "lab", participants=(1,), tasks=("A", "B"), n_rows=80)
    describe(configs / "lab", {"tasks": [{"code": "A", "name": "Arm"}, {"code": "B"}]})
    config = configs / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "preset": "full",
                "dataset": {"name": "folder", "params": {"path": "lab"}},
                "algorithms": ["ridge"],
                "n_jobs": 1,
                "out": str(tmp_path / "run"),
            }
        )
    )
    assert load_config(config).dataset.params["path"] == str(configs / "lab")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    result = runner.invoke(app, ["study", "--config", "../configs/study.yaml", "--no-progress"])
    assert result.exit_code == 0, result.output
    provenance = json.loads((tmp_path / "run" / "provenance.json").read_text())
    assert provenance["dataset"]["path"] == str(configs / "lab")
    assert provenance["dataset"]["tasks"] == {"A": "Arm", "B": "B"}


def test_a_relative_folder_in_a_sensitivity_base_is_relative_to_its_file(tmp_path):
    config = tmp_path / "configs" / "grid.yaml"
    config.parent.mkdir()
    config.write_text(
        yaml.safe_dump({"base": {"dataset": {"name": "folder", "params": {"path": "../lab"}}}})
    )
    resolved = load_sensitivity_config(config)
    assert resolved.base.dataset.params["path"] == str(tmp_path / "lab")


def test_data_on_the_command_line_is_relative_to_the_current_folder(tmp_path, monkeypatch):
    from pathlib import Path

    from exogen.cli.common import study_overrides

    monkeypatch.chdir(tmp_path)
    overrides = study_overrides(
        dataset=None, data=Path("lab"), algorithms=None, participants=None, tasks=None
    )
    assert overrides == {"dataset": {"name": "folder", "params": {"path": str(tmp_path / "lab")}}}
