"""A study killed mid-way and run again ends with the table of an uninterrupted run, and
the same config and seed give the same numbers, whatever the number of workers."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import yaml

from exogen.config.study import load_config, load_run_options
from exogen.experiments.study import run_study
from exogen.results import read_results
from exogen.store.unit_store import UnitStore
from tests.conftest import require
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

REPO = Path(__file__).resolve().parents[2]
PARTICIPANTS = (1, 2)
RUNNER = f"""
import sys
from exogen.config.study import load_config, load_run_options
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import FakeRegistry, PairsSource
run_study(load_config(sys.argv[1]), load_run_options(sys.argv[1]),
          dataset=PairsSource(participants={PARTICIPANTS}), registry=FakeRegistry())
"""
#: 2 participants x 3 tasks x 2 algorithms x 5 folds
N_UNITS = 60
KEYS = ["participant", "algorithm", "home_task", "fold", "test_task", "output", "metric"]


def write_config(path: Path, out: Path, **fields) -> Path:
    raw = {
        "selection": {"kind": "all"},
        "algorithms": {"sleepy": {"delay": 0.08}, "knn": {}},
        "out": str(out),
        **fields,
    }
    path.write_text(yaml.safe_dump(raw))
    return path


def scores(table: pd.DataFrame) -> pd.DataFrame:
    """The rows whose values are numbers of the models (timings vary from run to run)."""
    kept = table[table["metric"].isin(["r2", "rmse", "mae"])]
    return kept.sort_values(KEYS).reset_index(drop=True)


def in_process(config_path: Path):
    return run_study(
        load_config(config_path),
        load_run_options(config_path),
        dataset=PairsSource(participants=PARTICIPANTS),
        registry=FakeRegistry(),
    )


def test_killed_study_resumes_to_the_uninterrupted_table(tmp_path):
    config = write_config(tmp_path / "killed.yaml", tmp_path / "killed", n_jobs=2)
    store = UnitStore(tmp_path / "killed" / "units")
    # the tree under test first (an editable install may point at another checkout)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO)])}
    process = subprocess.Popen(
        [sys.executable, "-c", RUNNER, str(config)],
        cwd=REPO,
        env=env,
        start_new_session=True,  # its own process group: the kill reaches its workers too
    )
    try:
        deadline = time.monotonic() + 60
        while len(store.finished()) < 12 and time.monotonic() < deadline:
            assert process.poll() is None, "the study ended before it could be killed"
            time.sleep(0.01)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    done_at_kill = len(store.finished())
    assert 12 <= done_at_kill < N_UNITS, done_at_kill
    assert not (tmp_path / "killed" / "results.parquet").exists()  # never a partial table

    resumed = in_process(config)
    assert resumed.summary["units"]["reused"] >= done_at_kill
    assert resumed.summary["units"]["computed"] + resumed.summary["units"]["reused"] == N_UNITS
    assert len(store.finished()) == N_UNITS

    reference = in_process(write_config(tmp_path / "ref.yaml", tmp_path / "ref", n_jobs=1))
    assert reference.summary["units"] == {
        "computed": N_UNITS,
        "reused": 0,
        "recomputed": 0,
        "recomputed_because": {},
    }
    table = resumed.results
    assert not table.duplicated(KEYS).any()
    assert len(table[table["metric"] == "fit_seconds"]) == N_UNITS
    pd.testing.assert_frame_equal(scores(table), scores(reference.results))
    on_disk = read_results(tmp_path / "killed" / "results.parquet")
    pd.testing.assert_frame_equal(on_disk, table)


def test_same_config_and_seed_give_identical_numbers_with_any_number_of_workers(tmp_path):
    fields = {
        "folds": "shuffled",
        "selection": {"kind": "subsample", "n": 200},
        "seed": 11,
        "algorithms": ["knn", "ridge"],
        "max_train_samples": {"ridge": 60},
    }
    one = in_process(write_config(tmp_path / "a.yaml", tmp_path / "a", n_jobs=1, **fields))
    two = in_process(write_config(tmp_path / "b.yaml", tmp_path / "b", n_jobs=2, **fields))
    loky = in_process(
        write_config(tmp_path / "l.yaml", tmp_path / "l", n_jobs=2, backend="joblib", **fields)
    )
    assert one.summary["units"]["computed"] == two.summary["units"]["computed"] == N_UNITS
    pd.testing.assert_frame_equal(scores(one.results), scores(two.results))
    pd.testing.assert_frame_equal(scores(one.results), scores(loky.results))
    other_seed = in_process(
        write_config(tmp_path / "c.yaml", tmp_path / "c", n_jobs=1, **{**fields, "seed": 12})
    )
    assert not scores(one.results)["value"].equals(scores(other_seed.results)["value"])


def test_dask_backend_gives_the_joblib_numbers(tmp_path):
    require("dask.distributed", "the optional extra 'cluster'")
    fields = {"algorithms": ["tuned_knn"], "tasks": ["A", "C"]}
    joblib_run = in_process(write_config(tmp_path / "j.yaml", tmp_path / "j", n_jobs=1, **fields))
    dask_run = in_process(
        write_config(tmp_path / "d.yaml", tmp_path / "d", n_jobs=1, backend="dask", **fields)
    )
    assert dask_run.summary["units"] == {
        "computed": 2 * 2 * (1 + 5),
        "reused": 0,
        "recomputed": 0,
        "recomputed_because": {},
    }
    pd.testing.assert_frame_equal(scores(joblib_run.results), scores(dask_run.results))
    assert dask_run.summary["tuned"] == joblib_run.summary["tuned"]
