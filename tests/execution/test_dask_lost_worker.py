"""A dask worker that dies mid-study takes the results it held with it, and the cluster
computes them again; the study names that (units computed twice by this study, a worker
lost), where it said "units also computed by another study at the same time" (issue 37:
23 times, and no other study ran). The results are those of a study without the loss."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from sklearn.linear_model import Ridge

import exogen
from exogen.errors import ExogenError
from exogen.experiments.study import LOST_WORKER
from exogen.models.registry import unregister_model
from tests.conftest import require

_FITS = [0]


class DiesOnceRidge(Ridge):
    """Ridge, except that the first worker process to fit it a second time dies there
    (``os._exit``: what the kernel's OOM killer or a ``kill -9`` does to a worker), unless
    the file ``marker`` exists (it is created first). The path is a parameter, so that it
    travels with the estimator: a worker process started before the test (loky reuses its
    workers) would not see an environment variable the test sets."""

    def __init__(self, alpha: float = 1.0, marker: str = "") -> None:
        super().__init__(alpha=alpha)
        self.marker = marker

    def fit(self, X: Any, y: Any, sample_weight: Any = None) -> DiesOnceRidge:
        _FITS[0] += 1
        marker = Path(self.marker)
        if _FITS[0] == 2 and not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(1)
        super().fit(X, y, sample_weight=sample_weight)
        return self


def _study(tmp_path: Path, name: str, backend: str) -> exogen.StudyOutcome:
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
            "algorithms": ["dies_once"],
            "tasks": ["H", "V"],
            "selection": {"kind": "all"},
        }
    )
    options = exogen.RunOptions(out=tmp_path / name, backend=backend, n_jobs=2)
    return exogen.run_study(config, options)


def test_a_dead_dask_worker_is_named_as_lost_not_as_another_study(tmp_path):
    require("dask.distributed", "the optional extra 'cluster'")
    marker = str(tmp_path / "killed")
    exogen.register_model("dies_once", DiesOnceRidge, defaults={"alpha": 1.0, "marker": marker})
    try:
        lost = _study(tmp_path, "lost", "dask")
        alone = _study(tmp_path, "alone", "joblib")  # the marker exists: nothing dies
    finally:
        unregister_model("dies_once")
    assert (tmp_path / "killed").is_file()  # a worker did die
    store = lost.summary["store"]
    assert store["computed_twice"] == 0 and store["computed_again"] >= 1
    warnings = lost.summary["warnings"]
    assert warnings[LOST_WORKER] == store["computed_again"]
    assert not any("another study" in warning for warning in warnings)
    columns = ["test_task", "fold", "output", "metric"]
    keep = lost.results["metric"].isin(["r2", "rmse", "mae"])
    expected = alone.results[alone.results["metric"].isin(["r2", "rmse", "mae"])]
    pd.testing.assert_frame_equal(
        lost.results[keep].sort_values(columns).reset_index(drop=True),
        expected.sort_values(columns).reset_index(drop=True),
    )
    assert np.isfinite(lost.results[keep]["value"]).all()


class AlwaysDies(Ridge):
    """A model whose fit kills its worker every time (as one that needs more memory than
    the machine has)."""

    def fit(self, X: Any, y: Any, sample_weight: Any = None) -> AlwaysDies:
        os._exit(1)


def test_a_unit_whose_workers_all_die_is_one_line_naming_it(tmp_path):
    require("dask.distributed", "the optional extra 'cluster'")
    import dask

    exogen.register_model("always_dies", AlwaysDies)
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
            "algorithms": ["always_dies"],
            "tasks": ["H"],
            "selection": {"kind": "all"},
        }
    )
    options = exogen.RunOptions(out=tmp_path / "study", backend="dask", n_jobs=1)
    try:
        with (
            dask.config.set({"distributed.scheduler.allowed-failures": 0}),
            pytest.raises(ExogenError) as caught,
        ):
            exogen.run_study(config, options)
    finally:
        unregister_model("always_dies")
    message = str(caught.value)
    assert message.startswith("dask: the workers computing always_dies for participant 1, ")
    assert "died each time (out of memory?" in message and "\n" not in message
    assert not (tmp_path / "study" / "results.parquet").exists()
