"""One output guard for every writer (``exogen.data.outputs``): ``predict --out``, ``fit
--out``, ``data process --out``, a study's ``--out`` and ``--unit-store`` and the report
never write over a recording_csv, a model file, a file of a study, a folder a dataset reads
from, or another program's file; only over the same kind of exogen output. Each refusal
is one line, exit 2, and the file it would have replaced keeps its sha256; a symbolic or
hard link is the file it names."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.model_files import load_model_file
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError
from exogen.preprocess.pipeline import process_task, write_processed_csv
from tests.cli.fit_helpers import SMALL, fit
from tests.data.model_file_lines import NAME as MODEL_NAME
from tests.data.model_file_lines import synthetic_lines, write

runner = CliRunner()


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def refused(arguments: list[str], victim: Path, words: str) -> None:
    """The command exits 2 with one line holding ``words``; ``victim`` is unchanged."""
    before = digest(victim)
    result = runner.invoke(app, arguments)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.startswith("error:") and words in line, line
    assert digest(victim) == before


def predict(model: Path, recording: Path, out: Path) -> list[str]:
    return ["predict", str(model), str(recording), "--out", str(out)]


@pytest.fixture
def fit_config(tmp_path) -> Path:
    """A study config on the small synthetic MyoPro (``test_fit_cli``'s)."""
    path = tmp_path / "fit.yaml"
    dataset = {"name": "synthetic", "params": SMALL}
    path.write_text(yaml.safe_dump({"dataset": dataset, "selection": {"kind": "all"}}))
    return path


@pytest.fixture
def recording_csv(tmp_path) -> Path:
    """Task E of the same synthetic wearer, as a Processed-format CSV."""
    path = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(path)
    return path


@pytest.fixture
def model_file(tmp_path, fit_config) -> Path:
    path = tmp_path / "model.skops"
    assert fit(fit_config, path).exit_code == 0
    return path


@pytest.fixture
def study_folder(tmp_path) -> Path:
    """The files of a study folder (their content does not matter to the guard)."""
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "config.yaml").write_text("seed: 0\n")
    (folder / "summary.md").write_text("# a study\n")
    return folder


@pytest.fixture
def dataset_folder(tmp_path, recording_csv) -> Path:
    """A folder dataset in the ``participant<N>/`` layout."""
    folder = tmp_path / "lab"
    (folder / "participant1").mkdir(parents=True)
    shutil.copy(recording_csv, folder / "participant1" / "Processed_data_E.csv")
    return folder


def test_predict_never_writes_over_a_model_file(tmp_path, model_file, recording_csv):
    other = tmp_path / "other.skops"
    shutil.copy(model_file, other)
    refused(predict(model_file, recording_csv, other), other, "is a model file; not replaced")


def test_predict_never_writes_over_a_file_of_a_study(model_file, recording_csv, study_folder):
    summary = study_folder / "summary.md"
    refused(predict(model_file, recording_csv, summary), summary, "is a file of the study in")


def test_predict_never_writes_into_a_dataset_folder(model_file, recording_csv, dataset_folder):
    victim = dataset_folder / "participant1" / "Processed_data_E.csv"
    refused(predict(model_file, recording_csv, victim), victim, "lies in the dataset folder")
    new = dataset_folder / "participant1" / "predictions.csv"
    refused(predict(model_file, recording_csv, new), victim, "lies in the dataset folder")
    assert not new.exists()


def test_predict_never_writes_over_another_programs_file(tmp_path, model_file, recording_csv):
    notes = tmp_path / "notes.csv"
    notes.write_text("a,b\n1,2\n")
    refused(predict(model_file, recording_csv, notes), notes, "another program's file")


def test_links_are_the_files_they_name(tmp_path, model_file, recording_csv):
    link = tmp_path / "link.csv"
    link.symlink_to(recording_csv)
    refused(predict(model_file, recording_csv, link), recording_csv, "is an input of the command")
    hard = tmp_path / "hard.csv"
    os.link(recording_csv, hard)
    refused(predict(model_file, recording_csv, hard), recording_csv, "is an input of the command")
    notes = tmp_path / "notes.csv"
    notes.write_text("a,b\n1,2\n")
    via = tmp_path / "via.csv"
    via.symlink_to(notes)
    refused(predict(model_file, recording_csv, via), notes, "another program's file")


def test_predict_replaces_its_own_predictions_until_they_are_edited(
    tmp_path, model_file, recording_csv
):
    out = tmp_path / "predictions.csv"
    assert runner.invoke(app, predict(model_file, recording_csv, out)).exit_code == 0
    first = digest(out)
    assert runner.invoke(app, predict(model_file, recording_csv, out)).exit_code == 0
    assert digest(out) == first  # the same model, the same rows
    with out.open("a") as handle:
        handle.write("a line of the user's\n")
    refused(predict(model_file, recording_csv, out), out, "another program's file")


def test_fit_never_writes_over_a_file_of_a_study(fit_config, study_folder):
    summary = study_folder / "summary.md"
    refused(
        ["fit", "-a", "knn", "-p", "1", "-t", "H", "-c", str(fit_config), "-o", str(summary)],
        summary,
        "is a file of the study in",
    )


def test_process_replaces_only_its_own_processed_files(tmp_path):
    raw = write(tmp_path / MODEL_NAME, synthetic_lines(6))
    notes = tmp_path / "notes.csv"
    notes.write_text("a,b\n1,2\n")
    refused(["data", "process", str(raw), "--out", str(notes)], notes, "another program's")
    out = tmp_path / "Processed_data_X.csv"
    for _ in range(2):  # new, then its own
        result = runner.invoke(app, ["data", "process", str(raw), "--out", str(out)])
        assert result.exit_code == 0, result.output
    frame = process_task([load_model_file(raw)]).frame
    with pytest.raises(ConfigError, match="another program's file"):
        write_processed_csv(frame, notes)


def test_a_study_never_writes_into_a_dataset_folder(tmp_path, dataset_folder):
    victim = dataset_folder / "participant1" / "Processed_data_E.csv"
    config = tmp_path / "study.yaml"
    tiny = {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}
    config.write_text(yaml.safe_dump({"dataset": tiny, "algorithms": ["ridge"]}))
    out = dataset_folder / "runs"
    refused(["study", "-c", str(config), "--out", str(out)], victim, "lies in the dataset folder")
    assert not out.exists()
    store = ["--unit-store", str(dataset_folder / "units")]
    refused(
        ["study", "-c", str(config), "--out", str(tmp_path / "o"), *store],
        victim,
        "field 'unit_store'",
    )


def test_a_report_folder_holding_a_users_file_is_refused(tmp_path):
    study = tmp_path / "study"
    (study / "report").mkdir(parents=True)
    shutil.copy(Path(__file__).parents[1] / "fixtures" / "pyarrow_study" / "results.parquet", study)
    notes = study / "report" / "notes.txt"
    notes.write_text("mine")
    refused(["report", str(study)], notes, "which exogen did not write")


def test_a_plan_folder_holding_a_users_file_is_refused_before_the_study(tmp_path):
    from exogen.experiments.planning import run_plan
    from tests.evaluation.study_fakes import FakeRegistry, PairsSource
    from tests.experiments.plan_configs import plan_config

    notes = tmp_path / "plan" / "notes.txt"
    notes.parent.mkdir()
    notes.write_text("mine")
    with pytest.raises(ConfigError, match=r"holds 'notes\.txt', which exogen did not write"):
        run_plan(plan_config(tmp_path), dataset=PairsSource(), registry=FakeRegistry())
    assert notes.read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]  # no study was run
