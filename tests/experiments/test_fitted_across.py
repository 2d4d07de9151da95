"""A model fitted on several tasks calibrates its intervals across them by default
(``interval_calibration: auto``): the half-width is the quantile of the residuals of the
same model fitted on the other tasks and scored on each task in turn, every task weighted
alike; computed here by hand with the registry's ridge and numpy's sort. One task, or
``within_task``, keeps the cross-conformal calibration; a learned scale, which a model
file does not carry, is refused in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exogen.config.study import build_config
from exogen.errors import ConfigError
from exogen.experiments.fitted import fit_model
from tests.evaluation.study_fakes import FakeRegistry, PairsSource, true_samples

#: tasks A and B cover the same square of the pairs dataset, C a square far from it
SOURCE = PairsSource(n_pairs=600)


def fitted(tasks: list[str], calibration: object = "auto", levels=(0.9,)):
    config = build_config(
        {"selection": {"kind": "all"}, "intervals": list(levels)}
        | {"interval_calibration": calibration}
    )
    return fit_model(
        "ridge", participant=1, tasks=tasks, config=config, dataset=SOURCE, registry=FakeRegistry()
    )


def hand_residuals(train: list[str], scored: str) -> np.ndarray:
    pairs = [true_samples(SOURCE, 1, t) for t in train]
    X, Y = (np.concatenate([pair[i] for pair in pairs]) for i in (0, 1))
    model = FakeRegistry().build_model("ridge").fit(X, Y)
    X_scored, Y_scored = true_samples(SOURCE, 1, scored)
    return np.abs(Y_scored - model.predict(X_scored))


@pytest.mark.parametrize("tasks", [["A", "B"], ["A", "B", "C"]])
def test_several_tasks_calibrate_across_them_as_a_hand_run_does(tasks):
    model = fitted(tasks, levels=(0.8, 0.9))
    record = model.metadata["calibration"]
    assert record["method"].startswith("across tasks")
    # every task holds 600 samples: equal weights are the split-conformal rank of the pool
    pooled = np.concatenate([hand_residuals([t for t in tasks if t != k], k) for k in tasks])
    assert record["n"] == len(pooled)
    for level in (0.8, 0.9):
        rank = math.ceil((len(pooled) + 1) * level)
        expected = np.sort(pooled, axis=0)[rank - 1]
        np.testing.assert_allclose(record["half_widths"][f"{level:g}"], expected, rtol=1e-9)


def test_the_guard_takes_the_widest_tasks_quantile():
    tasks = ["A", "B", "C"]
    record = fitted(tasks, {"kind": "cross_task", "guard": True}).metadata["calibration"]
    own = []
    for k in tasks:
        residuals = hand_residuals([t for t in tasks if t != k], k)
        own.append(np.sort(residuals, axis=0)[math.ceil((len(residuals) + 1) * 0.9) - 1])
    np.testing.assert_allclose(record["half_widths"]["0.9"], np.max(own, axis=0), rtol=1e-9)
    assert "guard" in record["method"]


@pytest.mark.parametrize(("tasks", "calibration"), [(["A"], "auto"), (["A", "B"], "within_task")])
def test_one_task_or_within_task_keeps_the_cross_conformal_calibration(tasks, calibration):
    assert (
        fitted(tasks, calibration).metadata["calibration"]["method"].startswith("cross-conformal")
    )


def test_a_learned_scale_is_refused_in_one_line():
    with pytest.raises(ConfigError, match=r"interval_calibration\.scale") as refused:
        fitted(["A", "B"], {"kind": "cross_task", "scale": "learned"})
    assert "\n" not in str(refused.value)
