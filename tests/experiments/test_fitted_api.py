"""A loaded model as a scikit-learn regressor, and what its predictions and rollouts carry
(``exogen.experiments.fitted_api``, ``predicted_states``, ``simulation``).

Answers come from outside the code under test: scikit-learn's own ``clone``,
``is_regressor``, ``check_is_fitted``, ``cross_val_score`` and ``GridSearchCV``; R^2
computed with numpy; features, next states and residuals built by hand with pandas within
each (recording, threshold block); the two naive references, whose predictions are known
by hand (persistence: no change; constant velocity: the last step again); and a loop of
``model.step`` calls."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone, is_regressor
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GridSearchCV, KFold, cross_val_score
from sklearn.utils.validation import check_is_fitted
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config
from exogen.data.schema import INPUTS, STATE
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError, DataError
from exogen.experiments.fitted import FittedModel, fit_model, load_model
from exogen.experiments.streaming import ACTIONS

SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}
OUTPUTS = [f"{name}_delta" for name in STATE]
runner = CliRunner()


def small_config(**fields):
    return build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}, **fields}
    )


def small_frame(task: str) -> pd.DataFrame:
    return resolve_dataset("synthetic", SMALL).load_task(1, task)


def hand_made(frame: pd.DataFrame, ahead: int = 1) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The 12 inputs of every row and the states ``ahead`` rows later in its own
    (recording, threshold block), NaN where that row is not in it."""
    later = frame.groupby(["recording", "block"], sort=False)[list(STATE)].shift(-ahead)
    return frame[list(INPUTS)], later


@pytest.fixture(scope="module")
def loaded(tmp_path_factory) -> FittedModel:
    """Ridge without history on every sample of task H, saved and loaded."""
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config())
    return load_model(model.save(tmp_path_factory.mktemp("api") / "ridge.skops"))


@pytest.fixture(scope="module")
def training() -> tuple[np.ndarray, np.ndarray]:
    """Task H's samples built by hand: what the loaded model was trained on."""
    X, later = hand_made(small_frame("H"))
    Y = later - small_frame("H")[list(STATE)]
    valid = Y.notna().all(axis=1).to_numpy()
    return X.to_numpy()[valid], Y.to_numpy()[valid]


# ---- the estimator interface -------------------------------------------------------------


def test_a_loaded_model_is_a_fitted_regressor_whose_clone_is_not_fitted(loaded):
    assert is_regressor(loaded)
    check_is_fitted(loaded)
    copy = clone(loaded)
    assert type(copy) is FittedModel and copy is not loaded
    with pytest.raises(NotFittedError):
        check_is_fitted(copy)
    with pytest.raises(NotFittedError, match="unfitted copy"):
        copy.predict(small_frame("V"))
    # the same parameters: the recipe, and every parameter of the pipeline
    assert list(loaded.get_params(deep=False)) == ["estimator", "recipe"]
    assert copy.recipe == loaded.recipe and copy.estimator is not loaded.estimator
    ours, theirs = loaded.get_params(), copy.get_params()
    assert ours.keys() == theirs.keys()
    assert ours["estimator__model__alpha"] == loaded.metadata["resolved_params"]["alpha"]
    for name, value in ours.items():
        if isinstance(value, int | float | str | bool | type(None)):  # estimators: cloned
            assert theirs[name] == value, name
    assert "algorithm" not in copy.metadata  # no training record: nothing says on what
    # the fields stay as the constructor set them, as a frozen dataclass's do
    with pytest.raises(dataclasses.FrozenInstanceError):
        loaded.recipe = copy.recipe
    with pytest.raises(dataclasses.FrozenInstanceError):
        del loaded.record_json
    assert {loaded: 1}[loaded] == 1  # hashable, as the frozen dataclass was


def test_a_clone_fitted_on_the_training_samples_predicts_as_the_model(loaded, training):
    """scikit-learn's exact clone: same parameters and data, the same predictions."""
    X, Y = training
    assert loaded.metadata["n_train"] == len(X) and loaded.metadata["features"] == list(INPUTS)
    refit = clone(loaded).fit(X, Y)
    test, _ = hand_made(small_frame("V"))
    np.testing.assert_array_equal(refit.predict(test.to_numpy()), loaded.predict(test.to_numpy()))


def test_predict_takes_feature_rows_in_the_metadatas_order(loaded):
    frame = small_frame("V")
    table = loaded.predict(frame)
    rows = frame[loaded.metadata["features"]]
    got = loaded.predict(rows.to_numpy())
    assert got.shape == (len(frame), 4)
    np.testing.assert_array_equal(got, table[OUTPUTS].to_numpy())
    np.testing.assert_array_equal(loaded.predict(rows), got)  # a frame of those columns


def r2_by_hand(truth: np.ndarray, guess: np.ndarray) -> float:
    """The coefficient of determination of each output, averaged over the outputs."""
    r2 = 1 - ((truth - guess) ** 2).sum(axis=0) / ((truth - truth.mean(axis=0)) ** 2).sum(axis=0)
    return float(r2.mean())


def test_score_is_r2_as_a_float_computed_by_hand(loaded):
    test = small_frame("V")
    X_test, later = hand_made(test)
    truth = (later - test[list(STATE)]).to_numpy()
    valid = np.isfinite(truth).all(axis=1)
    score = loaded.score(X_test.to_numpy()[valid], truth[valid])
    guess = loaded.predict(X_test.to_numpy())
    assert isinstance(score, float)
    assert score == pytest.approx(r2_by_hand(truth[valid], guess[valid]), rel=1e-12)
    # a frame alone: the samples exogen.score scores, those with a row before them too
    first = test.groupby(["recording", "block"]).cumcount().to_numpy() == 0
    scored = valid & ~first
    by_hand = r2_by_hand(truth[scored], guess[scored])
    assert loaded.score(test) == pytest.approx(by_hand, rel=1e-12)
    assert loaded.skill(test).r2 == loaded.score(test)


def test_the_samples_of_a_frame_are_the_ones_its_score_scores(loaded):
    test = small_frame("V")
    X, y = loaded.samples_xy(test)
    inputs, later = hand_made(test)
    truth = later - test[list(STATE)]
    first = test.groupby(["recording", "block"]).cumcount().to_numpy() == 0
    keep = truth.notna().all(axis=1).to_numpy() & ~first
    np.testing.assert_array_equal(X, inputs.to_numpy()[keep])
    np.testing.assert_array_equal(y, truth.to_numpy()[keep])
    assert loaded.score(X, y) == pytest.approx(loaded.score(test), rel=1e-12)


def test_scikit_learns_model_selection_takes_the_model(loaded, training):
    X, Y = training
    folds = KFold(3)
    expected = cross_val_score(clone(loaded.estimator), X, Y, cv=folds)
    np.testing.assert_array_equal(cross_val_score(loaded, X, Y, cv=folds), expected)
    search = GridSearchCV(loaded, {"estimator__model__alpha": [1e-3, 1e3]}, cv=folds).fit(X, Y)
    assert search.best_params_ == {"estimator__model__alpha": 1e-3}  # nearly noise-free
    assert isinstance(search.best_estimator_, FittedModel)
    assert search.best_estimator_.get_params()["estimator__model__alpha"] == 1e-3


def test_set_params_and_fit_change_only_a_model_without_a_record(loaded, training, tmp_path):
    X, Y = training
    for call in (lambda: loaded.set_params(estimator__model__alpha=2.0), lambda: loaded.fit(X, Y)):
        with pytest.raises(ConfigError, match=r"sklearn.base.clone\(model\)"):
            call()
    assert loaded.get_params()["estimator__model__alpha"] == loaded.metadata["tuned"]["alpha"]
    copy = clone(loaded).set_params(estimator__model__alpha=2.0)
    assert copy.get_params()["estimator__model__alpha"] == 2.0
    with pytest.raises(ConfigError, match="'alpha' is not a parameter of the model"):
        copy.set_params(alpha=2.0)
    with pytest.raises(ConfigError, match="argument 'y': one row per row of X"):
        copy.fit(X, Y[:-1])
    copy.fit(X, Y)
    with pytest.raises(ConfigError, match="save: the model has no training record"):
        copy.save(tmp_path / "copy.skops")
    assert not (tmp_path / "copy.skops").exists()


# ---- what a prediction carries ---------------------------------------------------------------


@pytest.mark.parametrize("horizon", [1, 3])
def test_persistence_predicts_the_state_it_starts_from(horizon):
    """zero_delta predicts no change: the predicted state is the row's own, the residual
    the recorded change ``horizon`` rows later, NaN past the end of each block."""
    model = fit_model(
        "zero_delta", participant=1, tasks=["H"], config=small_config(horizons=[horizon])
    )
    frame = small_frame("V")
    table = model.predict(frame)
    _, later = hand_made(frame, ahead=horizon)
    for name in STATE:
        np.testing.assert_array_equal(table[f"predicted_{name}"], frame[name])
        np.testing.assert_array_equal(table[f"recorded_{name}"], later[name])
        np.testing.assert_array_equal(table[f"residual_{name}"], later[name] - frame[name])
    # the last `horizon` rows of each block of 60 have no recorded state ahead
    missing = np.flatnonzero(table["recorded_elbow_angle"].isna().to_numpy())
    ends = [end - k for end in (59, 119) for k in range(horizon)]
    assert sorted(missing.tolist()) == sorted(ends)


def test_constant_velocity_predicts_the_last_step_again():
    model = fit_model("same_step", participant=1, tasks=["H"], config=small_config())
    frame = small_frame("E")
    table = model.predict(frame)
    before = frame.groupby(["recording", "block"], sort=False)[list(STATE)].shift(1)
    _, later = hand_made(frame)
    for name in STATE:
        expected = 2 * frame[name] - before[name]
        np.testing.assert_allclose(table[f"predicted_{name}"], expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            table[f"residual_{name}"], later[name] - expected, rtol=1e-12, atol=1e-12
        )
    assert table.loc[[0, 60], "predicted_elbow_angle"].isna().all()  # no step before


def test_the_columns_that_were_there_stay_and_the_states_follow_the_outputs(loaded):
    table = loaded.predict(small_frame("E"))
    states = [f"{kind}_{name}" for name in STATE for kind in ("predicted", "recorded", "residual")]
    assert list(table.columns) == ["row", *OUTPUTS, *states, "reason"]


def test_exogen_predict_writes_the_states(tmp_path, loaded):
    recording = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(recording)
    model, out = tmp_path / "ridge.skops", tmp_path / "predictions.csv"
    fit_model("ridge", participant=1, tasks=["H"], config=small_config()).save(model)
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(out)])
    assert result.exit_code == 0, result.output
    written = pd.read_csv(out, keep_default_na=False, na_values=[""])
    expected = load_model(model).predict_file(recording)
    assert list(written.columns) == list(expected.columns)
    states = [c for c in expected.columns if c.startswith(("predicted_", "recorded_", "residual_"))]
    assert len(states) == 12
    np.testing.assert_allclose(written[states].to_numpy(), expected[states].to_numpy(), rtol=1e-15)


# ---- simulate(x0, actions) ---------------------------------------------------------------------


def step_loop(model: FittedModel, x0: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """The states a controller's loop gives: each row's prediction added to its state."""
    model.reset()
    states = [row for row in x0]
    for i, action in enumerate(actions):
        change = model.step(states[i], action)
        if i + 1 >= len(states):
            states.append(states[i] + change)
    model.reset()
    return np.array(states)


def test_a_simulation_from_any_state_equals_a_loop_of_steps():
    """Ridge with 2 rows of history from the first 3 rows of a block of task E, then 40
    steps of its actions: bit for bit, the features being built by the same function."""
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config(history=2))
    frame = small_frame("E")
    x0 = frame[list(STATE)].to_numpy()[60:63]
    actions = frame[list(ACTIONS)].iloc[60:100]
    paths = model.simulate(x0, actions)
    assert paths["step"].tolist() == list(range(41))
    assert paths["simulated"].tolist() == [False] * 3 + [True] * 38
    expected = step_loop(model, x0, actions.to_numpy())
    np.testing.assert_array_equal(paths[list(STATE)].to_numpy(), expected)
    np.testing.assert_array_equal(paths[list(STATE)].to_numpy()[:3], x0)


def test_the_references_simulate_as_computed_by_hand():
    """Persistence stays at x0; constant velocity goes on by the step between x0's rows."""
    frame = small_frame("E")
    actions = frame[list(ACTIONS)].to_numpy()[:25]
    persistence = fit_model("zero_delta", participant=1, tasks=["H"], config=small_config())
    x0 = frame[list(STATE)].to_numpy()[0]
    still = persistence.simulate(x0, actions)[list(STATE)].to_numpy()
    np.testing.assert_array_equal(still, np.tile(x0, (26, 1)))
    velocity = fit_model("same_step", participant=1, tasks=["H"], config=small_config())
    two = frame[list(STATE)].to_numpy()[:2]
    line = velocity.simulate(two, actions)[list(STATE)].to_numpy()
    expected = two[0] + np.arange(26)[:, None] * (two[1] - two[0])
    np.testing.assert_allclose(line, expected, rtol=1e-12, atol=1e-9)


def test_simulate_names_what_it_lacks():
    model = fit_model("ridge", participant=1, tasks=["H"], config=small_config(history=2))
    frame = small_frame("E")
    states, actions = frame[list(STATE)].to_numpy(), frame[list(ACTIONS)].to_numpy()
    cases = [
        (lambda: model.simulate(states[0], actions[:5]), ConfigError, "first 3 rows"),
        (lambda: model.simulate(states[:3], actions[:2]), ConfigError, "a row of actions per row"),
        (lambda: model.simulate(states[:3], actions[:5, :4]), ConfigError, "rows of the 8 values"),
        (lambda: model.simulate(states[:3], actions[:5], stride=2), ConfigError, "field 'stride'"),
    ]
    bad = actions[:5].copy()
    bad[2, 0] = 500  # a threshold the device never takes
    cases.append((lambda: model.simulate(states[:3], bad), DataError, "biceps_threshold"))
    for call, kind, words in cases:
        with pytest.raises(kind) as caught:
            call()
        assert words in str(caught.value) and "\n" not in str(caught.value), str(caught.value)


def test_the_rollouts_from_recorded_rows_still_take_a_horizon(loaded):
    frame = small_frame("E")
    paths = loaded.simulate(frame, 3, stride=50)
    assert paths[["row", "step"]].head(3).values.tolist() == [[1, 1], [1, 2], [1, 3]]
    pd.testing.assert_frame_equal(loaded.simulate(frame, horizon=3, stride=50), paths)
