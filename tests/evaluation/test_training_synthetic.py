"""Training sets on the synthetic MyoPro, whose task design is known (docs/synthetic.md):
``H`` covers every other task's region, the others are single movements. Pooling the
other five tasks therefore covers a held-out task at least as well as the best of them
alone; for ``H`` itself far better, since no single other task spans its region."""

from __future__ import annotations

import pandas as pd
import pytest

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study

TASKS = ("H", "V", "LR", "RL", "E", "P")
SYNTHETIC = {"participants": 1, "blocks": 9, "seed": 0}


@pytest.fixture(scope="module")
def cells(tmp_path_factory) -> pd.Series:
    """(home task, test task) -> mean R^2 over folds, for every single task and every
    leave-one-task-out set, from one subsets study (sizes 1 and 5)."""
    raw = {
        "dataset": {"name": "synthetic", "params": SYNTHETIC},
        "selection": {"kind": "subsample", "n": 300},
        "algorithms": {"xgboost": {"n_estimators": 30}},
        "n_folds": 2,
        "training": {"kind": "subsets", "sizes": [1, 5]},
        "n_jobs": 1,
        "out": tmp_path_factory.mktemp("loto") / "out",
    }
    results = run_study(build_config(raw), build_run_options(raw)).results
    r2 = results[(results["metric"] == "r2") & (results["output"] == "all")]
    return r2.groupby(["home_task", "test_task"])["value"].mean()


@pytest.mark.parametrize("held_out", TASKS)
def test_leave_one_task_out_beats_the_best_single_task_on_the_held_out_task(cells, held_out):
    """Measured once (seed 0, the same study run by a script): the margin is 6 to 35
    points of R^2 (H: 73.4 against 38.9 from E; the smallest, RL: 96.5 against 90.6 from
    H)."""
    others = [task for task in TASKS if task != held_out]
    pooled = cells["+".join(others), held_out]
    best_single = max(cells[home, held_out] for home in others)
    assert pooled > best_single
