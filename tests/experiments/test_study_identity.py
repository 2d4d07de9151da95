"""A study folder carries one identity, the sha256 of its ``config.yaml``'s study fields
(run options left out): recorded in
``results.parquet``, ``summary.json`` and ``summary.md``, and in the record of a plan
computed from it. A file of another study (copied in, the config edited) is one
``DataError`` line naming the files, exit 3 from ``exogen report``, with every file of
the folder unchanged; a folder written before studies had an identity is still read."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.run_options import RUN_FIELDS
from exogen.errors import DataError
from exogen.experiments.planning import run_plan
from exogen.parquet import parquet_metadata, read_parquet, write_parquet
from exogen.report import build_report
from tests.evaluation.study_fakes import FakeRegistry
from tests.experiments.plan_configs import SOURCE, plan_config
from tests.files import hashes

runner = CliRunner()


def identity_of(folder: Path) -> str:
    """The sha256 of the study fields of config.yaml, computed here from its YAML."""
    values = yaml.safe_load((folder / "config.yaml").read_text(encoding="utf-8"))
    science = {k: v for k, v in values.items() if k not in RUN_FIELDS}
    text = json.dumps(science, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@pytest.fixture(scope="module")
def studies(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Two small synthetic studies that differ in their seed."""
    root = tmp_path_factory.mktemp("identity")
    folders = []
    for seed in (0, 1):
        config = root / f"study{seed}.yaml"
        config.write_text(
            yaml.safe_dump(
                {
                    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
                    "algorithms": ["ridge"],
                    "seed": seed,
                    "n_jobs": 1,
                }
            )
        )
        out = root / f"study{seed}"
        result = runner.invoke(app, ["study", "-c", str(config), "--out", str(out), "-q"])
        assert result.exit_code == 0, result.output
        folders.append(out)
    return folders[0], folders[1]


@pytest.fixture
def study(studies, tmp_path) -> Path:
    copy = tmp_path / "study"
    shutil.copytree(studies[0], copy, ignore=shutil.ignore_patterns("units"))
    return copy


def test_the_identity_is_the_sha256_of_the_config_in_every_file(studies):
    folder = studies[0]
    identity = identity_of(folder)
    assert parquet_metadata(folder / "results.parquet")["exogen.study"] == identity
    assert json.loads((folder / "summary.json").read_text())["study"] == identity
    assert f"- Study identity (sha256 of config.yaml's study fields): {identity}" in (
        (folder / "summary.md").read_text().splitlines()
    )
    assert identity_of(studies[1]) != identity


def report_refused(folder: Path, words: list[str]) -> None:
    before = hashes(folder)
    result = runner.invoke(app, ["report", str(folder)])
    assert result.exit_code == 3, result.output
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: file {folder}: ") and "Traceback" not in result.output
    assert all(word in line for word in words), line
    assert hashes(folder) == before and not (folder / "report").exists()


@pytest.mark.parametrize("name", ["results.parquet", "summary.json", "summary.md"])
def test_a_file_of_another_study_is_refused_by_the_report(study, studies, name):
    shutil.copy(studies[1] / name, study / name)
    report_refused(study, [name, "config.yaml", "not of one study"])


def test_an_edited_config_is_refused_by_the_report(study):
    config = study / "config.yaml"
    config.write_text(config.read_text().replace("seed: 0", "seed: 7"))
    assert "seed: 7" in config.read_text()
    report_refused(study, ["results.parquet records study", "config.yaml"])


def test_other_run_options_are_the_same_study(study):
    config = study / "config.yaml"
    config.write_text(config.read_text().replace("n_jobs: 1", "n_jobs: 2"))
    assert "n_jobs: 2" in config.read_text()
    result = runner.invoke(app, ["report", str(study)])
    assert result.exit_code == 0, result.output


def test_a_folder_written_before_studies_had_an_identity_is_reported(study):
    results = study / "results.parquet"
    write_parquet(read_parquet(results), results)  # no key-value metadata
    summary = json.loads((study / "summary.json").read_text())
    del summary["study"]
    (study / "summary.json").write_text(json.dumps(summary))
    markdown = study / "summary.md"
    lines = [line for line in markdown.read_text().splitlines() if "Study identity" not in line]
    markdown.write_text("\n".join(lines))
    result = runner.invoke(app, ["report", str(study)])
    assert result.exit_code == 0, result.output


def test_a_plan_of_another_study_is_refused_by_the_report(tmp_path):
    outs = []
    for seed in (0, 1):
        out = tmp_path / f"plan{seed}"
        # the paper's preset and R^2: the fake registry has no model of the plan defaults
        config = plan_config(
            out, seed=seed, preset="paper", plan={"budget": [1, 2], "metric": "r2"}
        )
        run_plan(config, dataset=SOURCE, registry=FakeRegistry())
        outs.append(out)
    record = json.loads((outs[0] / "plan" / "plan.json").read_text())
    assert record["study_id"] == identity_of(outs[0])
    build_report(outs[1])  # its own plan: reported
    shutil.rmtree(outs[1] / "plan")
    shutil.copytree(outs[0] / "plan", outs[1] / "plan")
    with pytest.raises(DataError, match=r"plan/plan\.json was computed from study") as caught:
        build_report(outs[1])
    assert "\n" not in str(caught.value)


def test_a_grid_record_of_another_study_is_refused_by_the_report(study, studies):
    """The grid's record names its default variant's study (the folder's own)."""
    grid = study / "sensitivity"
    grid.mkdir()
    other = identity_of(studies[1])
    record = {"variants": [{"name": "default", "default": True, "study_id": other}]}
    (grid / "sensitivity.json").write_text(json.dumps(record))
    before = hashes(study)
    with pytest.raises(DataError, match=r"sensitivity/sensitivity\.json was computed from study"):
        build_report(study)
    assert hashes(study) == before
