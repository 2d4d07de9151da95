"""A fitted model in a notebook: the whole-dataset frame, scores, rollouts and streaming
(``exogen.datasets.Dataset.frame``, ``exogen.experiments.applied``, ``streaming``).

Answers come from outside the code under test: targets built by hand with pandas within
each (recording, threshold block), scikit-learn's ``r2_score``, a model that is the
reference itself (skill exactly 0), constant-velocity rollouts computed by hand, and
``FittedModel.predict`` on the same rows for the streamed predictions."""

from __future__ import annotations

import doctest
import importlib
import pickle

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import r2_score

import exogen
from exogen.config.study import build_config
from exogen.data.schema import INPUTS, STATE
from exogen.errors import ConfigError, DataError
from exogen.experiments.fitted import fit_model
from exogen.experiments.streaming import ACTIONS

SMALL = {"participants": 2, "blocks": 2, "block_rows": 60}


def small_config(**fields):
    return build_config({"dataset": {"name": "synthetic", "params": SMALL}, **fields})


@pytest.fixture(scope="module")
def data():
    return exogen.load_dataset("synthetic", **SMALL)


def hand_targets(frame: pd.DataFrame, horizon: int, before: int) -> tuple[np.ndarray, ...]:
    """x[t+h] - x[t] and x[t] - x[t-1] of the states, for the rows with ``before`` rows
    before and ``horizon`` after them in their (participant, task, recording, block)."""
    keys = ["participant", "task", "recording", "block"]
    group = frame.groupby(keys, observed=True, sort=False)
    position = group.cumcount()
    remaining = group[STATE[0]].transform("size") - 1 - position
    keep = ((position >= before) & (remaining >= horizon)).to_numpy()
    states = frame[list(STATE)]
    ahead = group[list(STATE)].shift(-horizon)
    previous = group[list(STATE)].shift(1)
    truth = (ahead - states).to_numpy()[keep]
    last = (states - previous).to_numpy()[keep]
    return truth, last, keep


# ---- frame ----------------------------------------------------------------------------


def test_the_frame_is_every_task_of_every_participant_one_below_the_other(data):
    frame = data.frame()
    parts = [data.load_task(p, t) for p in (1, 2) for t in data.tasks()]
    assert len(frame) == sum(len(part) for part in parts)
    expected = pd.concat(parts, ignore_index=True)
    assert frame[list(INPUTS)].equals(expected[list(INPUTS)])
    assert frame["participant"].tolist() == expected["participant"].tolist()
    assert frame["task"].astype(str).tolist() == expected["task"].astype(str).tolist()
    assert list(frame["task"].cat.categories) == list(data.tasks())


def test_the_frame_refuses_a_task_the_dataset_lacks_naming_the_field(data):
    with pytest.raises(ConfigError, match=r"field 'tasks': \['X'\].*valid: H, V"):
        data.frame(tasks=["H", "X"])


def test_the_opened_dataset_is_still_its_source(data):
    assert data.provenance() == exogen.get_dataset("synthetic", **SMALL).provenance()
    assert data.participants() == (1, 2)
    again = pickle.loads(pickle.dumps(data))  # as a worker or a copy receives it
    assert again.provenance() == data.provenance() and again.frame().equals(data.frame())


# ---- score ----------------------------------------------------------------------------


def test_a_score_is_r2_and_skill_as_fractions_on_hand_built_targets(data):
    model = fit_model("ridge", participant=1, tasks=["H", "V"], config=small_config())
    frame = data.frame(tasks=["E", "P"])
    result = exogen.score(model, frame, reference="same_step")
    truth, last, keep = hand_targets(frame, horizon=1, before=1)
    predicted = pd.concat(
        [
            model.predict(part)
            for _, part in frame.groupby(["participant", "task"], sort=False, observed=True)
        ],
        ignore_index=True,
    )[list(model.outputs)].to_numpy()[keep]
    assert result.n == len(truth)
    assert result.r2 == pytest.approx(r2_score(truth, predicted), rel=1e-12)
    mse = ((truth - predicted) ** 2).mean(axis=0)
    reference_mse = ((truth - last) ** 2).mean(axis=0)
    assert result.skill == pytest.approx(np.mean(1 - mse / reference_mse), rel=1e-12)
    assert result.percent()["r2"] == pytest.approx(100 * result.r2, rel=1e-15)
    assert model.skill(frame).skill == result.skill  # the method of exogen.score
    # scikit-learn's score: R^2, a float, uniform over the outputs as r2_score's default
    assert isinstance(model.score(frame), float)
    assert model.score(frame) == pytest.approx(r2_score(truth, predicted), rel=1e-12)


@pytest.mark.parametrize("reference", ["same_step", "zero_delta"])
def test_the_reference_itself_has_no_skill(data, reference):
    model = fit_model(reference, participant=1, tasks=["H"], config=small_config())
    result = exogen.score(model, data.frame(tasks=["V"]), reference=reference)
    assert result.skill == 0.0
    assert (result.outputs["skill"] == 0.0).all()


def test_constant_velocity_rolled_out_is_constant_velocity_at_every_horizon(data):
    model = fit_model("same_step", participant=1, tasks=["H"], config=small_config())
    frame = data.frame(participants=[2], tasks=["LR"])
    result = exogen.score(model, frame, reference="same_step", horizon=4)
    truth, _, _ = hand_targets(frame, horizon=4, before=1)
    assert (result.prediction, result.n) == ("rollout", len(truth))
    assert abs(result.skill) < 1e-12


def test_a_direct_model_scores_only_at_its_horizon(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config(horizons=[2]))
    assert exogen.score(model, data.frame(tasks=["V"])).horizon == 2
    with pytest.raises(ConfigError, match=r"field 'horizon'.*valid: 2$"):
        exogen.score(model, data.frame(tasks=["V"]), horizon=3)


def test_an_unknown_reference_is_refused_naming_the_valid_ones(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    with pytest.raises(ConfigError, match=r"field 'reference'.*valid: same_step, zero_delta"):
        exogen.score(model, data.frame(tasks=["V"]), reference="persistence")


@pytest.mark.parametrize("horizon", [1, 3])
def test_a_frame_without_a_signal_the_model_reads_is_a_data_error(data, horizon):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    frame = data.load_task(1, "V").drop(columns=["biceps_effort"])
    with pytest.raises(DataError, match=r"missing column\(s\) \['biceps_effort'\]"):
        exogen.score(model, frame, horizon=horizon)
    with pytest.raises(DataError, match=r"missing column\(s\) \['biceps_effort'\]"):
        model.simulate(frame, horizon=horizon)


def test_without_a_reference_a_score_has_no_skill(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    result = exogen.score(model, data.frame(tasks=["V"]), reference=None)
    assert np.isnan(result.skill) and list(result.percent()) == ["r2"]


def test_a_frame_without_participant_and_task_is_a_data_error(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    frame = data.load_task(1, "V").drop(columns=["task"])
    with pytest.raises(DataError, match=r"missing column\(s\) \['task'\]"):
        exogen.score(model, frame)


# ---- simulate -------------------------------------------------------------------------


def test_a_simulated_constant_velocity_continues_the_last_step(data):
    model = fit_model("same_step", participant=1, tasks=["H"], config=small_config())
    frame = data.load_task(1, "V")
    paths = model.simulate(frame, horizon=3, stride=7)
    states = frame[list(STATE)].to_numpy()
    for start, step, *values in paths[["row", "step", *STATE]].itertuples(index=False):
        last = states[start] - states[start - 1]
        np.testing.assert_allclose(values, states[start] + step * last, rtol=0, atol=1e-9)
    assert paths["step"].tolist()[:3] == [1, 2, 3] and set(paths["task"]) == {"V"}


def test_simulate_refuses_a_model_of_another_horizon(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config(horizons=[2]))
    with pytest.raises(ConfigError, match=r"field 'horizon'.*horizon 2"):
        model.simulate(data.load_task(1, "V"), horizon=3)


# ---- step -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("algorithm", "history", "params"),
    [("ridge", 2, {}), ("knn", 0, {}), ("lwpr", 1, {"init_D": 0.01})],
)
@pytest.mark.filterwarnings("ignore::UserWarning")  # LWPR's field warning, per step
def test_streamed_predictions_are_the_frame_predictions(data, algorithm, history, params):
    config = small_config(history=history)
    model = fit_model(algorithm, participant=1, tasks=["H"], config=config, params=params)
    frame = data.load_task(1, "V")
    segment = frame[(frame["recording"] == 0) & (frame["block"] == 0)]
    expected = model.predict(segment)[list(model.outputs)].to_numpy()
    streamed = np.array(
        [
            model.step(row[: len(STATE)], row[len(STATE) :])
            for row in segment[[*STATE, *ACTIONS]].to_numpy()
        ]
    )
    np.testing.assert_array_equal(np.isnan(streamed), np.isnan(expected))
    np.testing.assert_allclose(streamed, expected, rtol=1e-12, atol=1e-12)
    model.reset()
    assert np.isnan(
        model.step(segment[list(STATE)].iloc[0], segment[list(ACTIONS)].iloc[0])
    ).all() == (model.metadata["rows_before"] > 0)


def test_a_step_with_the_wrong_number_of_values_names_what_it_takes(data):
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    with pytest.raises(ConfigError, match=r"takes 4 numbers .* and 8 numbers .*shape \(7,\)"):
        model.step(np.zeros(4), np.zeros(7))


# ---- the examples of the methods (``tests/test_public_examples.py`` reads the names) ----


@pytest.mark.parametrize(
    "module",
    [
        "exogen.experiments.applied",
        "exogen.experiments.fitted",
        "exogen.experiments.fitted_api",
        "exogen.datasets",
    ],
)
def test_the_examples_of_the_methods_run_as_written(module, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    result = doctest.testmod(importlib.import_module(module), optionflags=flags)
    assert result.attempted > 0 and result.failed == 0
