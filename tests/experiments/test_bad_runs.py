"""Faults around a study run: a full disk, a folder that is not a study's, a forced
replacement, sizes larger than the data, the recordings missing or corrupt, and two
studies sharing one unit store at the same time. Each ends in one clear line (exit 2, or
3 for data) with every earlier file unchanged (by hash), or in the results of a clean
run."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data import pearl
from exogen.errors import ConfigError, OutputError
from exogen.experiments.sensitivity import run_sensitivity
from exogen.layout import StudyDir
from exogen.report.sensitivity_data import load_sensitivity
from exogen.results import read_results
from exogen.store.unit_store import UnitStore
from tests.evaluation.sensitivity_fakes import DriftSource, small_config
from tests.evaluation.study_fakes import FakeRegistry
from tests.experiments.fake_studies import N_UNITS, scores, study
from tests.files import REPO, hashes

runner = CliRunner()
ENOSPC = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def disk_full(*args, **kwargs):
    raise ENOSPC


# ---- a full disk ------------------------------------------------------------------------


def test_a_disk_full_at_the_end_changes_nothing_and_a_rerun_finishes(tmp_path, monkeypatch):
    out = tmp_path / "study"
    first = study(out)
    before = hashes(out)
    with monkeypatch.context() as patch:
        patch.setattr(os, "fsync", disk_full)  # the folder's files are flushed, then moved
        with pytest.raises(OutputError) as refused:
            study(out, csv=True)
    assert str(refused.value) == f"cannot write {out / 'config.yaml'}: No space left on device"
    assert hashes(out) == before  # and no stray temporary file either
    again = study(out, csv=True)
    assert again.summary["units"]["reused"] == N_UNITS
    pd.testing.assert_frame_equal(again.results, first.results)


def test_a_first_run_stopped_by_a_full_disk_resumes_in_its_own_leftovers(tmp_path, monkeypatch):
    out = tmp_path / "study"
    with monkeypatch.context() as patch:
        patch.setattr(os, "fsync", disk_full)
        with pytest.raises(OutputError):
            study(out)
    assert not (out / "config.yaml").exists() and (out / "units").is_dir()
    (out / ".results.parquet.0123.tmp").write_bytes(b"half")  # a killed atomic write
    (out / "sensitivity").mkdir()  # what a sensitivity grid creates first
    resumed = study(out)
    assert resumed.summary["units"] == {
        "computed": 0,
        "reused": N_UNITS,
        "recomputed": 0,
        "recomputed_because": {},
    }


def test_a_full_unit_store_names_the_unit_file_and_leaves_no_partial_file(tmp_path, monkeypatch):
    out, store = tmp_path / "study", tmp_path / "store"
    real_replace = os.replace

    def replace(source, target):
        if Path(target).is_relative_to(store):
            raise ENOSPC
        return real_replace(source, target)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OutputError) as refused:
        study(out, unit_store=str(store))
    message = str(refused.value)
    assert message.startswith(f"cannot write {store}") and message.endswith(
        ".json: No space left on device"
    )
    assert [p for p in store.rglob("*") if p.is_file() and p.name != ".exogen.lock"] == []
    assert not (out / "config.yaml").exists()


def test_the_cli_reports_a_full_disk_in_one_line_exit_2(tmp_path, monkeypatch):
    out = tmp_path / "out"
    monkeypatch.setattr(os, "fsync", disk_full)
    flags = ["-d", "synthetic", "-p", "1", "-t", "H,V", "-a", "ridge", "-j", "1", "-o", str(out)]
    result = runner.invoke(app, ["study", *flags, "--no-progress"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    steps, error = result.stderr.splitlines()[:-1], result.stderr.splitlines()[-1]
    assert error == f"error: cannot write {out / 'config.yaml'}: No space left on device"
    assert all(line.startswith("study: ") for line in steps)  # --no-progress: one line a step
    assert not (out / "results.parquet").exists()


# ---- the folder -------------------------------------------------------------------------


@pytest.mark.parametrize("force", [False, True])
def test_a_folder_with_files_but_no_study_is_refused_even_forced(tmp_path, force):
    out = tmp_path / "thesis"
    (out / "report").mkdir(parents=True)
    (out / "notes.txt").write_text("my notes")
    (out / "report" / "draft.md").write_text("# chapter 3")
    before = hashes(out)
    with pytest.raises(ConfigError) as refused:
        study(out, force=force)
    assert str(refused.value) == (
        f"field 'out': {out} is not empty and holds no study (it has 'notes.txt' and 1 more, "
        "but no config.yaml); use an empty or new folder"
    )
    assert hashes(out) == before
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report"]  # not even a lock


def test_force_removes_the_old_studys_sensitivity_grid(tmp_path):
    out = tmp_path / "study"
    study(out, seed=0, folds="shuffled")
    grid = StudyDir(out).sensitivity
    variant = grid.variant("target=next_state")
    variant.path.mkdir(parents=True)
    (variant.path / "config.yaml").write_text("seed: 0\n")
    grid.record.write_text('{"variants": []}')  # the grid around the seed-0 study
    study(out, seed=1, folds="shuffled", force=True)
    assert not grid.path.exists()
    assert load_sensitivity(out) is None  # the report shows no grid of another study


# ---- sizes larger than the data are said so ---------------------------------------------


def test_sizes_larger_than_every_task_are_stated_in_the_label(tmp_path):
    out = tmp_path / "big"
    sized = study(
        out,
        selection={"kind": "subsample", "n": 1000},
        max_test_samples=10**6,
        max_train_samples={"ridge": 5000},
    )
    whole = study(tmp_path / "all")  # PairsSource: 300 samples per task, A, B and C
    pd.testing.assert_frame_equal(scores(sized.results), scores(whole.results))
    notes = (
        "selection n=1000 is larger than 3 of 3 tasks, used whole (every valid sample): "
        "participant 1 task A (300), participant 1 task B (300), participant 1 task C (300); "
        "max_test_samples=1000000 is at least every test set (the largest task has 300 "
        "samples): no test set was cut; max_train_samples of ridge at least every task (300 "
        "samples): no training set was cut"
    )
    folder = StudyDir(out)
    assert sized.summary["label"].endswith(notes)
    assert folder.read_summary()["label"] == sized.summary["label"]
    assert folder.read_provenance()["label"] == sized.summary["label"]
    header = " ".join(
        line[2:] for line in folder.config.read_text().splitlines() if line[:2] == "# "
    )
    assert header == sized.summary["label"]
    assert (
        "larger than"
        not in study(tmp_path / "cut", selection={"kind": "subsample", "n": 200}).summary["label"]
    )


# ---- the recordings ---------------------------------------------------------------------


def test_a_missing_data_dir_is_a_data_error_exit_3(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(
        app,
        ["study", "-p", "1", "-t", "H,V", "-a", "ridge", "--out", str(out), "--no-progress"],
        env={pearl.DATA_DIR_ENV: str(tmp_path / "nowhere")},
    )
    assert result.exit_code == 3 and "Traceback" not in result.output
    assert result.stderr.count("\n") == 1
    assert (
        f"{pearl.DATA_DIR_ENV}={tmp_path / 'nowhere'} does not hold a pearl-myopro-2023/"
        in result.stderr
    )
    assert not out.exists()


def test_a_recording_that_fails_its_checksum_is_a_data_error_exit_3(tmp_path, pearl_root):
    relative = pearl.processed_path(1, "H")
    copy = tmp_path / pearl.NAME / relative
    copy.parent.mkdir(parents=True)
    data = (pearl_root / relative).read_bytes()
    copy.write_bytes(data.replace(b"\n", b"\n\n", 1))  # one blank line more: parses the same
    before = hashes(tmp_path)
    out = tmp_path / "out"
    result = runner.invoke(
        app,
        ["study", "-p", "1", "-t", "H", "-a", "ridge", "--out", str(out), "--no-progress"],
        env={pearl.DATA_DIR_ENV: str(tmp_path)},
    )
    assert result.exit_code == 3 and "Traceback" not in result.output
    line = " ".join(result.stderr.split())
    assert result.stderr.count("\n") == 1
    assert f"file {copy.resolve()}: checksum mismatch" in line
    assert not out.exists() and hashes(tmp_path) == before


# ---- two studies sharing one unit store at the same time --------------------------------

SHARED = """dataset: {name: synthetic, params: {participants: 1, tasks: "H,V", blocks: 3}}
algorithms: {ridge: {}, knn: {}}
selection: {kind: all}
n_jobs: 1
"""


def test_two_studies_sharing_a_store_at_once_give_the_results_of_one(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(SHARED)
    store = tmp_path / "store"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO)])}
    command = [sys.executable, "-m", "exogen", "study", "--config", str(config)]
    processes = [
        subprocess.Popen(
            [*command, "-o", str(tmp_path / name), "--unit-store", str(store), "--no-progress"],
            cwd=REPO,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        for name in ("first", "second")
    ]
    outputs = [process.communicate(timeout=300) for process in processes]
    assert [process.returncode for process in processes] == [0, 0], outputs
    alone = runner.invoke(
        app, ["study", "--config", str(config), "--out", str(tmp_path / "alone"), "--no-progress"]
    )
    assert alone.exit_code == 0, alone.output
    reference = scores(read_results(tmp_path / "alone" / "results.parquet"))
    for name in ("first", "second"):
        table = scores(read_results(tmp_path / name / "results.parquet"))
        pd.testing.assert_frame_equal(table, reference)
    assert UnitStore(store).verify() == []


# ---- damaged files of a study -----------------------------------------------------------


@pytest.mark.parametrize("content", [b"", b"\xff\xfe{}", b'{"key": "\xe9"}'])
def test_a_unit_file_that_is_empty_or_not_utf8_is_recomputed(tmp_path, content):
    first = study(tmp_path / "study")
    store = UnitStore(first.out / "units")
    victim = store.path(sorted(store.finished())[0])
    victim.write_bytes(content)
    rerun = study(tmp_path / "study")
    assert rerun.summary["store"]["rejected_first"][0]["path"] == str(victim)
    assert rerun.summary["units"]["computed"] == 1
    pd.testing.assert_frame_equal(scores(rerun.results), scores(first.results))


def test_a_grid_with_a_bad_model_parameter_changes_nothing(tmp_path):
    out = tmp_path / "out"
    grid = StudyDir(out).sensitivity
    grid.path.mkdir(parents=True)
    grid.record.write_text('{"variants": []}')  # what an earlier grid left
    before = hashes(out)
    config = small_config(out, {"algorithms": {"ridge": {}, "knn": {"n_neighbors": 0}}})
    with pytest.raises(ConfigError, match=r"^variant \S+: field 'algorithms.knn.n_neighbors'"):
        run_sensitivity(config, dataset=DriftSource(), registry=FakeRegistry())
    assert hashes(out) == before


def test_a_fit_that_fails_in_a_worker_stops_the_study_with_its_own_error(tmp_path):
    """time.sleep(-1) raises ValueError in a worker: the study raises it, names its
    cause and writes no table; the units finished before it stay in the store (joblib
    stops the workers, so a unit still running is lost, as after a kill), and the rerun
    reuses them and computes only the rest."""
    out = tmp_path / "study"
    with pytest.raises(ValueError, match="sleep length must be non-negative"):
        study(out, algorithms={"ridge": {}, "sleepy": {"delay": -1}}, n_jobs=2)
    assert not (out / "results.parquet").exists()
    stored = len(list((out / "units").glob("*/*.json")))
    assert stored > 0
    units = study(out).summary["units"]  # the ridge units alone, every one now
    assert units["reused"] == stored and units["reused"] + units["computed"] == N_UNITS
