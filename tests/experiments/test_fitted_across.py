"""A model fitted on several tasks calibrates its intervals across them by default
(``interval_calibration: auto``): the half-width is the quantile of the residuals of the
same model fitted on the other tasks and scored on each task in turn, every task weighted
alike; computed here by hand with the registry's ridge and numpy's sort. One task, or
``within_task``, keeps the cross-conformal calibration. With a learned scale the widths
follow a difficulty sigma(x) and each row gets a difficulty score and flag, measured on a
known heteroscedastic system."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exogen.config.study import build_config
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


#: tasks A and B, whose noise grows with |elbow angle| from 0.01 to 0.31 (a known scale)
HETERO = PairsSource(n_pairs=3000, noise_slope=0.3)
#: fresh rows of the same square, never seen by the model (another seed)
FRESH = PairsSource(n_pairs=20_000, seed=1, noise_slope=0.3)


@pytest.fixture(scope="module")
def learned_model():
    config = build_config(
        {
            "selection": {"kind": "all"},
            "intervals": [0.9],
            "interval_calibration": {"kind": "cross_task", "scale": "learned"},
        }
    )
    return fit_model(
        "ridge",
        participant=1,
        tasks=["A", "B"],
        config=config,
        dataset=HETERO,
        registry=FakeRegistry(),
    )


@pytest.fixture(scope="module")
def fresh_table(learned_model):
    return learned_model.predict_interval(FRESH.load_task(1, "A"), [0.9])


def _fresh_rows():
    """The fresh pairs' first rows (those predicted), their known noise scale and truth."""
    frame = FRESH.load_task(1, "A")
    angle = frame["elbow_angle"].to_numpy()[0::2]
    _, Y = true_samples(FRESH, 1, "A")
    return FRESH.noise_scale(angle), Y


def test_a_learned_scale_widens_the_intervals_where_the_noise_is_larger(learned_model, fresh_table):
    """The model file records the learned scale; sigma(x) of each output follows the
    known noise scale (correlation above 0.95), and the 90% interval covers each third
    of the known scale at 0.9 within 4 binomial standard errors of its 6,667 rows and the
    6,000 calibrating ones."""
    record = learned_model.metadata["calibration"]
    assert record["learned_scale"]["flag_level"] == 0.9
    assert "learned difficulty" in record["method"]
    rows = fresh_table.iloc[0::2]  # a pair's first row is the sample (its next is known)
    known, Y = _fresh_rows()
    tolerance = 4 * np.sqrt(0.09 / (len(known) / 3) + 0.09 / 6000)
    thirds = np.array_split(np.argsort(known), 3)
    outputs = learned_model.outputs
    for j, output in enumerate(outputs):
        sigma = rows[f"difficulty_{output}"].to_numpy()
        assert np.corrcoef(sigma, known)[0, 1] > 0.95
        low, high = (rows[f"{b}_0.9_{output}"].to_numpy() for b in ("lower", "upper"))
        inside = (Y[:, j] >= low) & (Y[:, j] <= high)
        for third in thirds:
            assert abs(inside[third].mean() - 0.9) <= tolerance


def test_the_difficult_flag_fires_at_its_level_and_on_the_noisy_rows(fresh_table):
    """On fresh rows of the training square about 1 - flag_level = 10% are flagged (within
    4 binomial standard errors), all of them among the noisier half of the known scale."""
    rows = fresh_table.iloc[0::2]
    flagged = rows["difficult"].to_numpy(dtype=bool)
    known, _ = _fresh_rows()
    assert abs(flagged.mean() - 0.1) <= 4 * np.sqrt(0.09 / len(flagged) + 0.09 / 6000)
    assert np.all(known[flagged] > np.median(known))


def test_a_learned_scale_survives_the_model_file(learned_model, fresh_table, tmp_path):
    from exogen.experiments.fitted import load_model

    again = load_model(learned_model.save(tmp_path / "m.skops"))
    frame = FRESH.load_task(1, "A")
    import pandas as pd

    pd.testing.assert_frame_equal(again.predict_interval(frame, [0.9]), fresh_table)


def test_constant_widths_have_no_difficulty_columns():
    table = fitted(["A", "B"]).predict_interval(SOURCE.load_task(1, "A"), [0.9])
    assert not [c for c in table.columns if c.startswith("difficult")]


def test_a_streamed_row_gets_the_interval_score_and_flags_of_predict_interval(
    learned_model, fresh_table
):
    """``step_with_trust`` row by row equals ``predict_interval`` on the frame (no
    history here: each row is a sample of its own)."""
    from exogen.data.schema import STATE
    from exogen.experiments.streaming import ACTIONS

    frame = FRESH.load_task(1, "A")
    outputs = learned_model.outputs
    for i in range(0, 40, 2):
        found = learned_model.step_with_trust(
            frame.loc[i, list(STATE)].to_numpy(float), frame.loc[i, list(ACTIONS)].to_numpy(float)
        )
        row = fresh_table.iloc[i]
        np.testing.assert_allclose(found.prediction, row[list(outputs)].to_numpy(float))
        for bound, values in (("lower", found.lower), ("upper", found.upper)):
            expected = [row[f"{bound}_0.9_{output}"] for output in outputs]
            np.testing.assert_allclose(values, expected)
        difficulty = [row[f"difficulty_{output}"] for output in outputs]
        np.testing.assert_allclose(found.difficulty, difficulty)
        assert found.ood_score == pytest.approx(row["ood_score"])
        assert (found.ood, found.difficult) == (bool(row["ood"]), bool(row["difficult"]))


def test_a_streamed_row_of_constant_widths_has_no_difficulty():
    from exogen.data.schema import STATE
    from exogen.experiments.streaming import ACTIONS

    model = fitted(["A", "B"])
    frame = SOURCE.load_task(1, "A")
    found = model.step_with_trust(
        frame.loc[0, list(STATE)].to_numpy(float), frame.loc[0, list(ACTIONS)].to_numpy(float)
    )
    assert found.difficulty is None and found.difficult is None
    assert np.all(found.lower < found.prediction) and np.all(found.prediction < found.upper)
