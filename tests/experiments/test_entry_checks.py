"""Every entry of a fitted model refuses alike: the replayed cases of issue 37 (a numpy
array, an empty or concatenated frame, a horizon of 2.5, a stride of 0, a state of text
or of a dict, a state of 1e7 degrees or a threshold of 500 given to ``step``, a score on
3 rows), each one ``ExogenError`` line naming the argument, never a numpy or pandas
error. ``step`` meets the device checks ``predict`` meets, with the loaders' message."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest

import exogen
from exogen.data.device import check_device_values
from exogen.data.schema import INPUTS, STATE
from exogen.errors import ConfigError, DataError, ExogenError
from exogen.experiments.streaming import ACTIONS

SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


@pytest.fixture(scope="module")
def model() -> exogen.FittedModel:
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "history": 1, "intervals": [0.5]}
    )
    return exogen.fit_model("ridge", participant=1, tasks=["H", "V"], config=config)


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return exogen.get_dataset("synthetic", **SMALL).load_task(1, "E")


def refused(kind: type[ExogenError], call, words: str) -> str:
    with pytest.raises(kind) as caught:
        call()
    message = str(caught.value)
    assert words in message and "\n" not in message, message
    return message


def test_a_numpy_array_is_no_frame(model, frame):
    refused(ConfigError, lambda: model.simulate(frame.to_numpy(), 3), "argument 'frame'")
    # predict and score also take feature rows: an array of other columns is none
    refused(ConfigError, lambda: model.predict(frame.to_numpy()), "argument 'X': predict takes")
    refused(ConfigError, lambda: model.score(frame.to_numpy()), "argument 'y': score of")


def test_an_empty_frame_is_refused(model, frame):
    refused(DataError, lambda: model.predict(frame.iloc[:0]), "the frame has no rows")
    refused(DataError, lambda: exogen.score(model, frame.iloc[:0]), "the frame has no rows")


def test_a_frame_given_twice_is_refused_naming_the_row(model, frame):
    doubled = pd.concat([frame, frame])
    message = refused(DataError, lambda: model.predict(doubled), "row 0 appears twice")
    assert f"file {frame.attrs['source']}, column 'row', row {len(frame)}: " in message
    assert f"positions 0 and {len(frame)}" in message


def test_a_repeated_index_label_changes_no_prediction(model, frame):
    relabelled = frame.set_axis([7] * len(frame))
    pd.testing.assert_frame_equal(model.predict(relabelled), model.predict(frame))


def test_a_non_finite_signal_is_named_by_column_and_row(model, frame):
    holed = frame.copy()
    holed.loc[5, "biceps_effort"] = np.nan
    message = refused(DataError, lambda: model.predict(holed), "non-finite value nan")
    assert "column 'biceps_effort', row 5" in message and "built by hand" in message


@pytest.mark.parametrize("horizon", [2.5, 0, -1, True, "3"])
def test_a_horizon_is_a_whole_number_of_steps(model, frame, horizon):
    refused(ConfigError, lambda: model.simulate(frame, horizon), "field 'horizon'")


def test_a_stride_of_zero_names_the_stride(model, frame):
    message = refused(ConfigError, lambda: model.simulate(frame, 5, stride=0), "field 'stride'")
    assert "horizon" not in message


@pytest.mark.parametrize(
    ("state", "actions"),
    [
        (["a"] * 4, np.zeros(8)),
        ({}, {}),
        (np.zeros(3), np.zeros(8)),
        (np.zeros(4), None),
        (np.ones(4, dtype=bool), np.zeros(8)),  # the fresh probe: streamed as 1.0 before
    ],
)
def test_step_takes_numbers_of_the_states_and_actions(model, state, actions):
    refused(ConfigError, lambda: model.step(state, actions), "step takes 4 numbers")


def device_reason(row: np.ndarray) -> str:
    """What the loaders say of this row in a frame (``exogen.data.device``)."""
    with pytest.raises(DataError) as caught:
        check_device_values(pd.DataFrame([row], columns=list(INPUTS)), "a file")
    return caught.value.reason


@pytest.mark.parametrize(
    ("column", "value"),
    [
        ("elbow_angle", 1e7),
        ("wrist_velocity", 2500.0),
        ("biceps_threshold", 500.0),
        ("triceps_threshold", 12.5),
        ("hand_open_effort", -2e6),
    ],
)
def test_step_meets_the_device_checks_of_predict(model, frame, column, value):
    row = np.zeros(len(INPUTS))
    row[INPUTS.index(column)] = value
    message = refused(DataError, lambda: model.step(row[:4], row[4:]), device_reason(row))
    assert f"column {column!r}" in message
    bad = frame.copy()
    bad.loc[3, column] = value
    refused(DataError, lambda: model.predict(bad), device_reason(row))


def test_a_refused_row_leaves_the_stream_as_it_was(model, frame):
    rows = frame[[*STATE, *ACTIONS]].to_numpy()[:5]
    model.reset()
    expected = [model.step(row[:4], row[4:]) for row in rows]
    model.reset()
    streamed = []
    for row in rows:
        with pytest.raises(DataError):
            model.step(np.full(4, 1e7), row[4:])
        streamed.append(model.step(row[:4], row[4:]))
    np.testing.assert_array_equal(np.array(streamed), np.array(expected))
    model.reset()


def test_a_score_on_one_sample_is_refused_as_a_study_refuses_it(model, frame):
    message = refused(DataError, lambda: exogen.score(model, frame.iloc[:3]), "1 sample(s)")
    assert "at least 2" in message


@pytest.mark.parametrize("levels", ["0.5", [1.5], [], [0.5, 0.5], [True], 0.5])
def test_levels_are_distinct_coverages(model, frame, levels):
    refused(ConfigError, lambda: model.predict_interval(frame, levels), "field 'levels'")


@pytest.mark.parametrize("values", [np.zeros((3, 5)), np.zeros(24), [["a"] * 24]])
def test_feature_rows_have_the_recipes_width(model, values):
    refused(ConfigError, lambda: model.predict_features(values), "of the 24 features")


def test_fit_model_refuses_more_neighbours_than_samples_before_fitting():
    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}})
    words = "field 'algorithms.knn.n_neighbors': n_neighbors=1000000000 needs at least"
    message = refused(
        ConfigError,
        lambda: exogen.fit_model(
            "knn", participant=1, tasks=["H"], config=config, params={"n_neighbors": 10**9}
        ),
        words,
    )
    assert "the training set of participant 1 (H)" in message


# ---- the fourth round's fresh probe: cases not on issue 37's list ----------------------


def test_a_path_that_is_no_path_is_named(model):
    """``load_model(123)`` raised ``TypeError`` from ``os.fspath``."""
    for call, entry in ((exogen.load_model, "load_model"), (model.save, "save")):
        message = refused(ConfigError, lambda call=call: call(123), "argument 'path'")
        assert message == (
            f"argument 'path': {entry} takes a path (a str or a pathlib.Path); got int"
        )


@pytest.mark.parametrize(
    ("arguments", "words"),
    [
        ({"config": {"seed": 1}}, "argument 'config': fit_model takes a StudyConfig"),
        ({"params": [("alpha", 1.0)]}, "argument 'params': a mapping of parameter names"),
        ({"tasks": "HV"}, "field 'tasks': a list of task codes, e.g. ['H', 'V']; got 'HV'"),
        ({"dataset": "synthetic"}, "argument 'dataset': fit_model takes a dataset source"),
    ],
    ids=["a dict for the config", "pairs for the params", "a text for the tasks", "a name"],
)
def test_fit_model_names_an_argument_of_another_type(arguments, words):
    """A dict config raised ``AttributeError``, a dataset's name another; the text "HV"
    trained on tasks H and V without a word."""
    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}})
    given = {"participant": 1, "tasks": ["H"], "config": config, **arguments}
    refused(ConfigError, lambda: exogen.fit_model("ridge", **given), words)


def test_a_column_given_twice_is_named(model, frame):
    """An ``IndexError`` from the device checks before."""
    doubled = pd.concat([frame, frame[["elbow_angle"]]], axis=1)
    refused(DataError, lambda: model.predict(doubled), "column(s) ['elbow_angle'] appear twice")


def test_text_in_a_signal_is_named_by_column_and_row(model, frame):
    """numpy's ``ValueError: could not convert string to float`` before; a column of
    numbers written as text is read as the numbers."""
    texts = frame.assign(elbow_angle=frame["elbow_angle"].astype(str))
    pd.testing.assert_frame_equal(model.predict(texts), model.predict(frame))
    worded = frame.astype({"elbow_angle": object})
    worded.loc[4, "elbow_angle"] = "abc"
    message = refused(DataError, lambda: model.predict(worded), "non-numeric value 'abc'")
    assert "column 'elbow_angle', row 4: " in message


def test_a_row_number_that_is_no_whole_number_is_named(model, frame):
    """A NaN row number was read as row -9223372036854775808 in the order check's line."""
    holed = frame.astype({"row": float})
    holed.loc[3, "row"] = np.nan
    message = refused(DataError, lambda: model.predict(holed), "row number nan: the column")
    assert "column 'row', row 3: " in message


def test_a_score_of_no_model_names_the_model(frame):
    """``AttributeError: 'NoneType' object has no attribute 'recipe'`` before."""
    refused(ConfigError, lambda: exogen.score(None, frame), "argument 'model': score takes")


def test_a_simulation_longer_than_every_block_is_refused_at_once(model, frame):
    """It allocated 8 GB of step numbers and returned an empty table after 22 s
    (blocks of 60 rows: no row has 1,000 rows after it either)."""
    for horizon in (10**9, 1000):
        start = time.perf_counter()
        refused(DataError, lambda h=horizon: model.simulate(frame, h), "a simulation at horizon")
        assert time.perf_counter() - start < 5


def test_no_feature_rows_are_not_blamed_on_the_model_file(model):
    """The estimator's own error was read as "its file was damaged or edited"."""
    empty = np.zeros((0, model.recipe.n_features))
    message = refused(DataError, lambda: model.predict_features(empty), "no feature rows")
    assert "damaged" not in message


def test_booleans_for_a_signal_are_named(model, frame):
    """``frame["biceps_effort"] > 0`` was predicted as efforts of 0 and 1."""
    tested = frame.assign(biceps_effort=frame["biceps_effort"] > 0)
    message = refused(DataError, lambda: model.predict(tested), "holds booleans (True/False)")
    assert "column 'biceps_effort'" in message


def test_tasks_of_a_generator_are_read_once():
    """The check of the tasks' type reads them once, and the fit trains on them."""
    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}})
    model = exogen.fit_model("ridge", participant=1, tasks=(t for t in "HV"), config=config)
    assert model.metadata["tasks"] == ["H", "V"]
