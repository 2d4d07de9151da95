"""``folds: whole``: one model of each training set, scored only on the tasks it never saw,
checked against scikit-learn's Ridge fitted by hand on the pooled samples."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.linear_model import Ridge
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import exogen
from exogen.datasets import get_dataset
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study
from exogen.samples import build_samples

SYNTHETIC = {"participants": 1, "blocks": 2}
FIELDS = {
    "dataset": {"name": "synthetic", "params": SYNTHETIC},
    "tasks": ["H", "V", "E"],
    "algorithms": {"ridge": {"alpha": 1.0}},
    "selection": {"kind": "all"},
    "references": ["same_step"],
    "horizons": [5],
    "training": {"kind": "leave_one_task_out"},
    "folds": "whole",
}


def test_each_training_set_has_one_model_scored_on_its_unseen_task_only(tmp_path):
    config = exogen.build_config(FIELDS)
    outcome = exogen.run_study(config, exogen.RunOptions(out=tmp_path / "whole", n_jobs=1))
    rows = outcome.results
    r2 = rows[(rows["metric"] == "r2") & (rows["output"] == "all")]
    assert sorted(zip(r2["train_tasks"], r2["test_task"], strict=True)) == [
        ("H+E", "V"),
        ("H+V", "E"),
        ("V+E", "H"),
    ]
    assert set(r2["fold"]) == {0}
    dataset = get_dataset("synthetic", **SYNTHETIC)
    margin = resolve_study(config).margin
    samples = {
        task: build_samples(dataset.load_task(1, task), horizon=5, margin=margin)
        for task in ("H", "V", "E")
    }
    model = make_pipeline(StandardScaler(), Ridge(alpha=1.0))
    model.fit(
        np.vstack([samples["H"].X, samples["V"].X]), np.vstack([samples["H"].Y, samples["V"].Y])
    )
    truth = samples["E"].Y
    residual = truth - model.predict(samples["E"].X)
    by_hand = np.mean(1 - (residual**2).sum(0) / ((truth - truth.mean(0)) ** 2).sum(0))
    measured = r2.loc[r2["train_tasks"] == "H+V", "value"].item()
    assert measured == pytest.approx(100 * by_hand, rel=1e-9)  # R^2 in percent


def test_whole_training_sets_cannot_calibrate_intervals():
    with pytest.raises(ConfigError, match="'whole' holds no fold out"):
        exogen.build_config({**FIELDS, "intervals": [0.9]})
