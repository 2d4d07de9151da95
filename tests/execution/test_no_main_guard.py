"""A plain script that runs a study in parallel needs no ``if __name__ == "__main__"``
guard: the workers never run the script again, and the numbers are those of a serial run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd

from exogen.results import read_results

REPO = Path(__file__).resolve().parents[2]
SCRIPT = """
import sys
import exogen

print("the script's top level ran", flush=True)
config = exogen.build_config(
    {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
        "algorithms": ["ridge", "knn"],
        "tasks": ["H", "V"],
        "selection": {"kind": "subsample", "n": 100},
        "n_folds": 2,
    }
)
for n_jobs in (1, 2):
    exogen.run_study(config, exogen.RunOptions(out=f"{sys.argv[1]}/{n_jobs}", n_jobs=n_jobs))
"""


def scores(folder: Path) -> pd.Series:
    """The study's values but its timings, by row."""
    table = read_results(folder / "results.parquet")
    table = table[~table["metric"].astype(str).str.endswith("seconds")]
    keys = [c for c in table.columns if c != "value"]
    return table.astype({c: str for c in keys}).set_index(keys)["value"].sort_index()


def test_a_script_without_a_main_guard_runs_once_and_matches_the_serial_run(tmp_path):
    script = tmp_path / "study.py"
    script.write_text(SCRIPT, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    run = subprocess.run(
        [sys.executable, str(script), str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.count("the script's top level ran") == 1
    serial, parallel = scores(tmp_path / "1"), scores(tmp_path / "2")
    assert len(serial) > 0
    pd.testing.assert_series_equal(serial, parallel, check_exact=True)
