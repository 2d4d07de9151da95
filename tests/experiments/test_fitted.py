"""Fitting, keeping and applying one model (``exogen.experiments.fitted``, ``model_file``).

Answers come from outside the code under test: features and targets built by hand with
pandas within each (recording, threshold block), ordinary least squares from
scikit-learn, the estimator's own predictions before it was saved, and the published
PeARL checksums."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from sklearn.linear_model import LinearRegression

from exogen.config.study import build_config
from exogen.data.pearl import CHECKSUMS, processed_path
from exogen.data.schema import INPUTS, STATE
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError, DataError
from exogen.experiments.fitted import fit_model, load_model
from exogen.experiments.model_file import METADATA_MEMBER, read_metadata
from exogen.models.registry import build_model, model_names
from exogen.samples import averaged_trials, build_samples
from tests.experiments.model_archives import with_metadata

#: a synthetic MyoPro small enough to fit every model in a second: 2 blocks of 60 rows
SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}
STATE_DELTAS = tuple(f"{name}_delta" for name in STATE)
EFFORTS = ["biceps_effort", "triceps_effort", "hand_close_effort", "hand_open_effort"]


def small_config(**fields):
    return build_config({"dataset": {"name": "synthetic", "params": SMALL}, **fields})


def small_frame(task: str) -> pd.DataFrame:
    return resolve_dataset("synthetic", SMALL).load_task(1, task)


def rewrite_member(path: Path, member: str, change) -> None:
    """Replace one member of a zip archive by ``change(its text)``."""
    with zipfile.ZipFile(path) as archive:
        contents = {name: archive.read(name) for name in archive.namelist()}
    contents[member] = change(contents[member].decode("utf-8")).encode("utf-8")
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name, data in contents.items():
            archive.writestr(name, data)
    path.write_bytes(buffer.getvalue())


# ---- fit -> save -> load -> predict ---------------------------------------------------


@pytest.mark.parametrize("algorithm", model_names())
def test_a_saved_model_predicts_what_the_fitted_one_does(tmp_path, algorithm):
    config = small_config(selection={"kind": "subsample", "n": 40})
    fitted = fit_model(algorithm, participant=1, tasks=["H", "V"], config=config)
    loaded = load_model(fitted.save(tmp_path / "model.skops"))
    test = small_frame("E")
    expected = fitted.predict(test)
    got = loaded.predict(test)
    pd.testing.assert_frame_equal(got, expected, check_exact=True)
    assert len(got) == len(test)
    assert got[list(STATE_DELTAS)].notna().any().all()
    assert loaded.metadata == json.loads(json.dumps(fitted.metadata))


def test_the_metadata_says_what_the_model_reads_and_predicts(tmp_path):
    config = small_config(selection={"kind": "all"}, history=1, seed=3)
    fitted = fit_model(
        "knn", participant=1, tasks=["H", "V"], params={"n_neighbors": 3}, config=config
    )
    meta = read_metadata(fitted.save(tmp_path / "knn.skops"))
    assert meta["format"] == "exogen-model"
    assert meta["algorithm"] == "knn"
    assert meta["params"] == {"n_neighbors": 3}
    assert meta["resolved_params"] == {"n_neighbors": 3, "weight_power": 1.0}
    assert meta["outputs"] == list(STATE_DELTAS)
    assert meta["target"] == "forward_delta"
    assert (meta["history"], meta["horizon"], meta["seed"]) == (1, 1, 3)
    assert meta["features"][:12] == meta["inputs"]
    assert meta["features"][12] == "elbow_angle_diff1"
    assert (meta["participant"], meta["tasks"]) == (1, ["H", "V"])
    assert meta["dataset"]["name"] == "synthetic"
    assert meta["dataset"]["params"] == SMALL
    assert [(d["task"], d["rows"]) for d in meta["training_data"]] == [("H", 120), ("V", 120)]
    # 2 tasks x 2 blocks of 60 rows, each block losing its first row (history) and last
    assert meta["n_train"] == 2 * 2 * 58
    assert {"numpy", "scikit-learn", "skops", "xgboost"} <= set(meta["libraries"])


# ---- the preprocessing is the study's -------------------------------------------------


def hand_made(frame: pd.DataFrame, inputs: list[str]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Inputs now and their last step, and the forward delta of the states, of the rows
    whose previous and next rows lie in their own (recording, threshold block)."""
    groups = frame.groupby(["recording", "block"], sort=False)
    previous = groups[inputs].shift(1)
    following = groups[list(STATE)].shift(-1)
    X = pd.concat([frame[inputs], frame[inputs] - previous], axis=1)
    Y = following - frame[list(STATE)]
    return X, Y


def test_history_features_and_targets_match_a_hand_made_least_squares_fit():
    config = small_config(selection={"kind": "all"}, history=1, inputs=[*STATE, *EFFORTS])
    fitted = fit_model(
        "ridge", participant=1, tasks=["H", "V"], params={"alpha": 1e-9}, config=config
    )
    inputs = [*STATE, *EFFORTS]
    parts = [hand_made(small_frame(task), inputs) for task in ("H", "V")]
    X = pd.concat([p[0] for p in parts])
    Y = pd.concat([p[1] for p in parts])
    valid = X.notna().all(axis=1) & Y.notna().all(axis=1)
    assert fitted.metadata["n_train"] == int(valid.sum())
    ols = LinearRegression().fit(X[valid].to_numpy(), Y[valid].to_numpy())

    test = small_frame("E")
    X_test, _ = hand_made(test, inputs)
    has_history = X_test.notna().all(axis=1).to_numpy()
    predicted = fitted.predict(test)
    expected = ols.predict(X_test[has_history].to_numpy())
    got = predicted.loc[has_history, list(STATE_DELTAS)].to_numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-9)
    # the first row of each of the 2 threshold blocks has no history
    assert np.flatnonzero(~has_history).tolist() == [0, 60]
    assert predicted.loc[~has_history, list(STATE_DELTAS)].isna().all().all()
    assert (predicted["reason"] != "").to_numpy().tolist() == (~has_history).tolist()
    assert predicted["reason"].iloc[0].startswith("incomplete history")


def test_the_selection_of_the_config_applies_to_the_training_samples():
    """Preset paper: the model is trained on the averaged trials of each task."""
    fitted = fit_model("knn", participant=1, tasks=["H"], config=small_config())
    samples = averaged_trials(build_samples(small_frame("H")), 4, 250)
    by_hand = build_model("knn").fit(samples.X, samples.Y)
    test = small_frame("V")
    got = fitted.predict(test)[list(STATE_DELTAS)].to_numpy()
    np.testing.assert_array_equal(got, by_hand.predict(test[list(INPUTS)].to_numpy()))
    assert fitted.metadata["n_train"] == 250


# ---- refused files ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("model") / "knn.skops"
    fit_model("knn", participant=1, tasks=["H"], config=small_config()).save(path)
    return path


def copy_of(saved: Path, tmp_path: Path) -> Path:
    path = tmp_path / "copy.skops"
    path.write_bytes(saved.read_bytes())
    return path


def test_a_file_edited_to_build_an_untrusted_type_is_refused(saved, tmp_path):
    path = copy_of(saved, tmp_path)
    found = []

    def retarget(node):
        """Make the KNN regressor's node build ``subprocess.Popen`` instead."""
        if isinstance(node, dict):
            if node.get("__class__") == "WeightedKNNRegressor":
                node.update({"__class__": "Popen", "__module__": "subprocess"})
                found.append(node)
            for value in node.values():
                retarget(value)
        elif isinstance(node, list):
            for value in node:
                retarget(value)

    def inject(schema: str) -> str:
        tree = json.loads(schema)
        retarget(tree)
        assert len(found) == 1
        return json.dumps(tree)

    rewrite_member(path, "schema.json", inject)
    # with its checksum recomputed: the check of the types holds behind the checksum
    path.write_bytes(with_metadata(path.read_bytes()))
    with pytest.raises(DataError, match=r"untrusted type\(s\) subprocess\.Popen") as caught:
        load_model(path)
    assert "\n" not in str(caught.value)


def test_a_model_of_another_format_version_is_refused(saved, tmp_path):
    path = copy_of(saved, tmp_path)

    def bump(text: str) -> str:
        return json.dumps({**json.loads(text), "format_version": 99, "exogen_version": "9.0"})

    rewrite_member(path, METADATA_MEMBER, bump)
    for read in (load_model, read_metadata):
        with pytest.raises(DataError, match=r"model format version 99 \(written by exogen 9\.0\)"):
            read(path)


def test_files_that_are_not_model_files_are_refused(tmp_path):
    import skops.io as sio

    plain = tmp_path / "plain.skops"
    sio.dump({"a": 1}, plain)
    with pytest.raises(DataError, match="not an exogen model file"):
        load_model(plain)
    text = tmp_path / "text.skops"
    text.write_text("hello")
    with pytest.raises(DataError, match="not a skops zip archive"):
        load_model(text)
    with pytest.raises(DataError, match="no such model file"):
        load_model(tmp_path / "absent.skops")


# ---- what fit refuses, before training -------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        ({"algorithm": "nope"}, "field 'algorithms'"),
        ({"tasks": ["H", "X"]}, "field 'tasks'"),
        ({"tasks": []}, "field 'tasks'"),
        ({"participant": 7}, "field 'participants'"),
        ({"params": {"n_neighbours": 3}}, "unknown parameter"),
        ({"horizon": 4}, "field 'horizon'"),
    ],
)
def test_fit_names_the_field_of_a_bad_request(call, message):
    arguments = {"algorithm": "knn", "participant": 1, "tasks": ["H"], **call}
    with pytest.raises(ConfigError, match=message):
        fit_model(config=small_config(), **arguments)


def test_several_horizons_need_one_chosen():
    config = small_config(selection={"kind": "all"}, horizons=[1, 5])
    with pytest.raises(ConfigError, match="choose one"):
        fit_model("ridge", participant=1, tasks=["H"], config=config)
    fitted = fit_model("ridge", participant=1, tasks=["H"], config=config, horizon=5)
    assert fitted.metadata["horizon"] == 5


def test_progress_is_reported_through_the_callback():
    lines: list[str] = []
    fit_model("ridge", participant=1, tasks=["H"], config=small_config(), progress=lines.append)
    assert lines[0].startswith("loading participant 1")
    assert any(line.startswith("tuning alpha") for line in lines)
    assert lines[-1].startswith("fitting ridge on 250 samples")


# ---- PeARL --------------------------------------------------------------------------------


def test_a_pearl_model_records_the_published_checksums_of_its_files(pearl):
    fitted = fit_model("knn", participant=1, tasks=["H", "RL"])
    recorded = {d["task"]: d["sha256"] for d in fitted.metadata["training_data"]}
    assert recorded == {task: CHECKSUMS[processed_path(1, task)] for task in ("H", "RL")}
    assert fitted.metadata["dataset"]["name"] == "pearl-myopro-2023"
    assert fitted.metadata["n_train"] == 2 * 250


def test_predict_names_the_columns_a_frame_lacks(saved):
    frame = small_frame("E").drop(columns=["biceps_effort", "block"])
    with pytest.raises(DataError, match=r"missing column\(s\) \['biceps_effort', 'block'\]"):
        load_model(saved).predict(frame)


@pytest.mark.parametrize(
    ("column", "value", "words"),
    [
        ("elbow_angle", 1e9, "absurd value 1e\\+09"),
        ("elbow_angle", 5000.0, "5000 degrees: beyond 3600 degrees"),
        ("biceps_threshold", 500.0, "threshold 500 outside the device's range"),
    ],
)
def test_predict_checks_a_frame_against_the_device_as_a_loader_does(saved, column, value, words):
    frame = small_frame("E")
    frame.loc[frame.index[7], column] = value
    with pytest.raises(DataError, match=words) as refused:
        load_model(saved).predict(frame)
    assert (refused.value.column, refused.value.row) == (column, 7)
    assert "\n" not in str(refused.value)


def test_on_one_task_the_tuning_is_the_studys(tmp_path):
    """A model fitted on one home task is tuned on the samples the study tunes on: every
    candidate scores the study's inner R^2, and the same one is chosen."""
    from exogen.config.run_options import RunOptions
    from exogen.experiments.study import run_study

    config = small_config(algorithms=["ridge"], tasks=["V"], participants=[1])
    outcome = run_study(config, RunOptions(out=tmp_path / "study", n_jobs=1))
    study = {row.params: row.inner_r2 for row in outcome.tuning.itertuples()}
    fitted = fit_model("ridge", participant=1, tasks=["V"], config=config)
    mine = {
        json.dumps(c["params"], sort_keys=True): c["inner_r2"] for c in fitted.metadata["tuning"]
    }
    assert mine == study
    assert len(set(study.values())) == 6  # six alphas, six different scores
    (chosen,) = outcome.tuning.loc[outcome.tuning["chosen"], "params"]
    assert fitted.metadata["tuned"] == json.loads(chosen)


@pytest.mark.parametrize(("algorithm", "reference"), [("knn", "same_step"), ("xgboost", "ridge")])
def test_a_saved_residual_model_keeps_its_reference_and_predicts_the_sum(
    tmp_path, algorithm, reference
):
    """The file holds the reference with the correction (skops builds only trusted
    types), says ``residual_of``, and predicts what the fitted model did, which is the
    reference's prediction plus the correction's."""
    config = small_config(selection={"kind": "all"}, history=1, residual_of=reference)
    fitted = fit_model(algorithm, participant=1, tasks=["H", "V"], config=config)
    loaded = load_model(fitted.save(tmp_path / "residual.skops"))
    test = small_frame("E")
    expected = fitted.predict(test)
    pd.testing.assert_frame_equal(loaded.predict(test), expected, check_exact=True)
    meta = loaded.metadata
    assert meta["residual_of"] == reference and meta["algorithm"] == algorithm
    assert meta["reads"] == ("last_step+inputs" if reference == "same_step" else "inputs")
    assert meta["rows_before"] == 1
    samples = build_samples(test, history=1)  # the rows with one before and one after
    inner = loaded.estimator
    X = samples.X if reference == "ridge" else np.hstack([samples.last_step, samples.X])
    parts = (X, X) if reference == "ridge" else (samples.last_step, samples.X)
    summed = inner.reference_.predict(parts[0]) + inner.estimator_.predict(parts[1])
    predicted = expected.set_index("row").loc[samples.row, list(STATE_DELTAS)]
    np.testing.assert_allclose(predicted, summed, rtol=0, atol=1e-12)
