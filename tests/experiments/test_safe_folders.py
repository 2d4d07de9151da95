"""A study folder is changed only by a study that will finish writing it: another config
is refused (unless forced), a bad ``out`` is refused before any work, a second study into
a busy folder is refused naming the lock, and a stopped study leaves no workers behind.
Each refusal leaves every file as it was (compared by hash)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.experiments import study_folder
from exogen.experiments.study import run_study
from exogen.experiments.study_folder import FolderInUseError
from exogen.results import read_results
from tests.evaluation.study_fakes import FakeRegistry, PairsSource
from tests.experiments.fake_studies import N_UNITS, scores, study
from tests.files import REPO, hashes

RUNNER = """
import sys
from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import FakeRegistry, PairsSource
raw = {"algorithms": {"sleepy": {"delay": float(sys.argv[3])}}, "selection": {"kind": "all"},
       "n_jobs": int(sys.argv[2]), "out": sys.argv[1]}
run_study(build_config(raw), build_run_options(raw), dataset=PairsSource(),
          registry=FakeRegistry())
"""


def background(out: Path, n_jobs: int, delay: float) -> subprocess.Popen:
    """A study of slow units (``delay`` seconds per fit) in another process."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO)])}
    return subprocess.Popen(
        [sys.executable, "-c", RUNNER, str(out), str(n_jobs), str(delay)],
        cwd=REPO,
        env=env,
        start_new_session=True,
    )


def wait_for(condition, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


# ---- another study in the folder --------------------------------------------------------


def test_a_rerun_with_another_config_is_refused_and_the_folder_is_unchanged(tmp_path):
    out = tmp_path / "study"
    study(out, seed=0, csv=True)
    before = hashes(out)
    with pytest.raises(ConfigError) as refused:
        study(out, seed=1)
    assert str(refused.value) == (
        f"{out} holds another study (its config.yaml differs in field 'seed'); use another "
        "--out, or force (--force) to replace its tables and report"
    )
    assert hashes(out) == before


@pytest.mark.parametrize(
    "content", [b"database: {host: localhost}\n", b"seed: 0\n# \xff\n"], ids=["other", "not UTF-8"]
)
def test_a_folder_with_a_foreign_config_yaml_is_refused(tmp_path, content):
    out = tmp_path / "project"
    out.mkdir()
    (out / "config.yaml").write_bytes(content)
    before = hashes(out)
    with pytest.raises(ConfigError, match=r"its config\.yaml is not a study config"):
        study(out)
    assert hashes(out) == before


def test_force_replaces_the_tables_and_removes_the_old_report(tmp_path):
    out = tmp_path / "study"
    study(out, seed=0, csv=True, folds="shuffled")
    (out / "report").mkdir()
    (out / "report" / "index.html").write_text("<p>the seed-0 study</p>")
    forced = study(out, seed=1, folds="shuffled", force=True)
    clean = study(tmp_path / "clean", seed=1, folds="shuffled")
    assert not (out / "report").exists()
    assert not (out / "results.csv").exists()  # the old study's, not written by the new
    pd.testing.assert_frame_equal(scores(forced.results), scores(clean.results))
    pd.testing.assert_frame_equal(read_results(out / "results.parquet"), forced.results)
    assert "seed: 1" in (out / "config.yaml").read_text()
    assert study(out, seed=1, folds="shuffled").summary["units"]["reused"] == N_UNITS


def test_a_rerun_of_the_same_config_resumes_whatever_its_run_options(tmp_path):
    out = tmp_path / "study"
    first = study(out)
    again = study(out, n_jobs=2, csv=True)
    assert first.summary["units"]["computed"] == N_UNITS
    assert again.summary["units"] == {
        "computed": 0,
        "reused": N_UNITS,
        "recomputed": 0,
        "recomputed_because": {},
    }
    pd.testing.assert_frame_equal(again.results, first.results)


# ---- a bad out --------------------------------------------------------------------------


def test_an_empty_out_is_refused_naming_the_field(tmp_path):
    with pytest.raises(ConfigError) as refused:
        build_run_options({"out": ""}, source="command line")
    assert str(refused.value) == "command line: field 'out': an empty path; name a folder (got '')"
    result = CliRunner().invoke(app, ["study", "--out", "", "--no-progress"])
    assert result.exit_code == 2
    assert "field 'out': an empty path" in result.output
    assert "Traceback" not in result.output


def test_an_out_that_is_a_file_is_refused_and_the_file_is_kept(tmp_path):
    out = tmp_path / "notes.txt"
    out.write_text("keep me")
    with pytest.raises(ConfigError) as refused:
        study(out)
    assert str(refused.value) == f"field 'out': {out} is an existing file, not a folder"
    assert out.read_text() == "keep me"
    under = out / "study"
    with pytest.raises(ConfigError) as refused:
        study(under)
    assert str(refused.value) == f"field 'out': {under} cannot be created: {out} is a file"


def unwritable_folder(tmp_path: Path) -> Path:
    """A folder this process cannot write in: read-only by mode, or (as root, whom modes
    do not stop) on a read-only file system."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    if not os.access(folder, os.W_OK):
        return folder
    for candidate in (Path("/proc/sys"), Path("/sys")):
        if candidate.is_dir() and not os.access(candidate, os.W_OK):
            return candidate
    pytest.skip("no folder here refuses writing to this user")


def test_an_unwritable_out_is_refused_before_any_work(tmp_path):
    parent = unwritable_folder(tmp_path)
    out = parent / "study"
    before = hashes(tmp_path)
    with pytest.raises(ConfigError) as refused:
        study(out)
    assert str(refused.value) == (
        f"field 'out': {out} is not writable ({parent} does not allow writing)"
    )
    assert not out.exists()
    assert hashes(tmp_path) == before


# ---- one writer per folder --------------------------------------------------------------


def test_a_second_study_into_a_busy_folder_is_refused_naming_the_lock(tmp_path, monkeypatch):
    monkeypatch.setattr(study_folder, "LOCK_TIMEOUT", 0.5)
    out = tmp_path / "study"
    first = background(out, n_jobs=1, delay=0.2)
    try:
        wait_for(lambda: (out / ".exogen.lock.pid").is_file())
        with pytest.raises(FolderInUseError) as refused:
            study(out)
        assert str(refused.value) == (
            f"{out} is in use by another study (lock {out / '.exogen.lock'}, held by pid "
            f"{first.pid}); wait for it to finish or use another --out"
        )
        # the refused study wrote nothing: the running one writes its files at its end
        assert not (out / "config.yaml").exists()
    finally:
        first.kill()
        first.wait()


# ---- stopping -----------------------------------------------------------------------------


def test_an_interrupted_study_keeps_its_folder_and_releases_the_lock(tmp_path):
    out = tmp_path / "study"
    study(out, seed=0)
    before = hashes(out)

    def interrupt(progress):
        if progress.done == 3:
            raise KeyboardInterrupt

    raw = {"algorithms": ["ridge"], "selection": {"kind": "all"}, "n_jobs": 1, "out": out}
    raw |= {"seed": 5, "force": True}
    with pytest.raises(KeyboardInterrupt):
        run_study(
            build_config(raw),
            build_run_options(raw),
            dataset=PairsSource(),
            registry=FakeRegistry(),
            progress=interrupt,
        )
    changed = {name for name, digest in hashes(out).items() if before.get(name) != digest}
    assert changed and all(name.startswith("units/") for name in changed)  # units only
    assert study(out, seed=5, force=True).summary["units"]["reused"] == 3


def test_the_cli_exits_130_on_ctrl_c_saying_the_study_can_resume(monkeypatch, tmp_path):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    # an empty working folder: a finished main job in ./runs/paper (the README's first
    # command, in a clone) would be reused without running the job
    monkeypatch.chdir(tmp_path)

    monkeypatch.setattr("exogen.experiments.unseen_answer.run_main_job", interrupted)
    result = CliRunner().invoke(app, ["study", "--no-progress"])
    assert result.exit_code == 130
    assert "interrupted; run the same command again to resume" in result.output


def test_killing_the_study_as_its_workers_start_leaves_none(tmp_path):
    """Workers that have not had a unit yet end with the study as well."""
    out = tmp_path / "study"
    parent = background(out, n_jobs=2, delay=30)
    try:
        parent_process = psutil.Process(parent.pid)

        def workers() -> list[psutil.Process]:
            return [
                child
                for child in parent_process.children(recursive=True)
                if "LokyProcess" in " ".join(child.cmdline())
            ]

        wait_for(lambda: len(workers()) >= 2)
        children = parent_process.children(recursive=True)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        _, alive = psutil.wait_procs(children, timeout=10)
        left = [process.pid for process in alive]
        for process in alive:
            process.kill()
        assert left == []
        assert not list((out / "units").glob("*/*.json"))  # no unit had finished
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()


def test_killing_the_study_leaves_no_worker_processes(tmp_path):
    out = tmp_path / "study"
    parent = background(out, n_jobs=2, delay=0.3)
    try:
        parent_process = psutil.Process(parent.pid)
        wait_for(lambda: len(list((out / "units").glob("*/*.json"))) >= 2)
        children = parent_process.children(recursive=True)
        assert len(children) >= 2  # the two workers (and perhaps loky's helpers)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        _, alive = psutil.wait_procs(children, timeout=10)
        left = [process.pid for process in alive]
        for process in alive:
            process.kill()
        assert left == []
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()


def test_a_study_failing_as_it_writes_leaves_the_previous_tables_whole(tmp_path, monkeypatch):
    """The tables, summary and config are built beside the folder and moved in together:
    a failure while writing them (here the summary's Markdown) changes no file of the
    previous study, and leaves no temporary folder."""
    from exogen.experiments import study as study_module

    out = tmp_path / "study"
    study(out, seed=0, folds="shuffled")
    tables = {name: digest for name, digest in hashes(out).items() if "/" not in name}

    def failing(summary):
        raise RuntimeError("the summary failed")

    monkeypatch.setattr(study_module, "summary_markdown", failing)
    with pytest.raises(RuntimeError, match="the summary failed"):
        study(out, seed=1, folds="shuffled", force=True)
    assert {name: d for name, d in hashes(out).items() if "/" not in name} == tables
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study"]
