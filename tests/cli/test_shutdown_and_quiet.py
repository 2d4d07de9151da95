"""SIGTERM to ``exogen study`` (what a job scheduler or ``kill`` sends): the process exits
143 with one line once its ``finally`` blocks have run, so no stale ``.exogen.lock.pid`` is
left, and loky's workers are shut down without a leaked-semaphore warning; the folder
holds no table. And ``-q`` is quiet on the dask backend too."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from tests.conftest import require

REPO = Path(__file__).resolve().parents[2]


def test_sigterm_leaves_no_lock_pid_and_no_leaked_semaphore(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "dataset": {"name": "synthetic", "params": {"participants": 3, "blocks": 3}},
                "algorithms": ["knn", "ridge", "svr"],
                "n_jobs": 2,
            }
        )
    )
    out = tmp_path / "study"
    env = os.environ | {"PYTHONPATH": str(REPO / "src"), "MPLBACKEND": "Agg"}
    process = subprocess.Popen(
        [sys.executable, "-m", "exogen", "study", "-c", str(config), "--out", str(out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    units = out / "units"
    deadline = time.monotonic() + 120
    while not any(units.rglob("*.json")) and process.poll() is None:
        assert time.monotonic() < deadline, "the study never stored a unit"
        time.sleep(0.05)
    assert process.poll() is None, process.communicate()
    assert (out / ".exogen.lock.pid").is_file()  # held while it runs
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143  # 128 + 15, as a shell reports SIGTERM
    text = stderr.decode()
    assert text.strip().splitlines()[-1] == "terminated"
    assert "leaked" not in text and "resource_tracker" not in text and "Traceback" not in text
    assert not (out / ".exogen.lock.pid").exists()
    assert not (out / "results.parquet").exists()


def test_the_dask_backend_is_quiet_under_q(tmp_path):
    """dask.distributed sets its own loggers to INFO; ``-q`` prints errors only."""
    require("dask.distributed", "the optional extra 'cluster'")
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
                "algorithms": ["ridge"],
                "n_jobs": 1,
                "backend": "dask",
            }
        )
    )
    env = os.environ | {"PYTHONPATH": str(REPO / "src"), "MPLBACKEND": "Agg"}
    out = tmp_path / "study"
    run = subprocess.run(
        [sys.executable, "-m", "exogen", "study", "-c", str(config), "--out", str(out), "-q"],
        env=env,
        capture_output=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr.decode()[-2000:]
    assert run.stderr.decode() == ""
    assert (out / "results.parquet").is_file()
