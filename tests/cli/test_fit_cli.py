"""``exogen fit``, ``exogen predict`` and ``exogen models show``: the files they write and
the one-line errors (exit 2 for usage, 3 for an unusable file) that leave every file as
it was."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config
from exogen.datasets import resolve_dataset
from exogen.experiments.fitted import fit_model, load_model
from tests.cli.fit_helpers import SMALL, digest, fit, one_error_line

runner = CliRunner()


@pytest.fixture
def recording(tmp_path) -> Path:
    """Task E of the same synthetic wearer, as a Processed-format CSV."""
    path = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(path)
    return path


def test_a_residual_model_fitted_from_a_config_predicts_as_fitted_in_memory(
    tmp_path, config, recording
):
    """``residual_of`` in the config: the file says so, and ``exogen predict`` writes
    what ``fit_model`` with the same config predicts (reference + correction)."""
    raw = {**yaml.safe_load(config.read_text()), "residual_of": "same_step"}
    config.write_text(yaml.safe_dump(raw))
    model = tmp_path / "knn.skops"
    assert fit(config, model).exit_code == 0
    shown = runner.invoke(app, ["models", "show", str(model), "--json"])
    meta = json.loads(shown.stdout)
    assert (meta["residual_of"], meta["reads"]) == ("same_step", "last_step+inputs")
    out = tmp_path / "predictions.csv"
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(out)])
    assert result.exit_code == 0, result.output
    written = pd.read_csv(out, keep_default_na=False, na_values=[""])
    in_memory = fit_model("knn", participant=1, tasks=["H", "V"], config=build_config(raw))
    expected = in_memory.predict_file(recording)
    outputs = [c for c in expected.columns if c.endswith("_delta")]
    np.testing.assert_allclose(written[outputs].to_numpy(), expected[outputs].to_numpy())


def test_fit_show_and_predict(tmp_path, config, recording):
    model = tmp_path / "knn.skops"
    result = fit(config, model, "--params", "n_neighbors=3", "--params", '{"weight_power": 2}')
    assert result.exit_code == 0, result.output
    shown = runner.invoke(app, ["models", "show", str(model), "--json"])
    assert shown.exit_code == 0, shown.output
    meta = json.loads(shown.stdout)
    assert meta["params"] == {"n_neighbors": 3, "weight_power": 2}
    assert (meta["algorithm"], meta["tasks"], meta["history"]) == ("knn", ["H", "V"], 1)
    table = runner.invoke(app, ["models", "show", str(model)], env={"COLUMNS": "200"})
    assert table.exit_code == 0 and "forward_delta" in table.stdout

    out = tmp_path / "predictions.csv"
    before = digest(recording)
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert digest(recording) == before
    written = pd.read_csv(out, keep_default_na=False, na_values=[""])
    expected = load_model(model).predict_file(recording)
    assert len(written) == len(pd.read_csv(recording)) == 120
    assert written["row"].tolist() == list(range(120))
    outputs = [c for c in expected.columns if c.endswith("_delta")]
    np.testing.assert_allclose(written[outputs].to_numpy(), expected[outputs].to_numpy())
    # one step of history: the first row of each threshold block (rows 0 and 60) has none
    missing = np.flatnonzero(written[outputs].isna().all(axis=1).to_numpy())
    assert missing.tolist() == [0, 60]
    reasons = written["reason"].fillna("")
    assert np.flatnonzero(reasons != "").tolist() == [0, 60]


def test_models_without_a_subcommand_still_lists_the_registry():
    result = runner.invoke(app, ["models"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "lwpr (LWPR)" in result.stdout and "ridge (Ridge)" in result.stdout


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--params", "n_neighbors"], "--params"),
        (["--params", "{not json"], "--params"),
        (["--params", "n_neighbours=3"], "unknown parameter"),
        (["--data", "somewhere", "--dataset", "synthetic"], "--dataset and --data"),
        (["--horizon", "3"], "field 'horizon'"),
    ],
)
def test_a_bad_fit_request_is_one_line_exit_2_and_writes_nothing(tmp_path, config, extra, message):
    model = tmp_path / "knn.skops"
    result = fit(config, model, *extra)
    assert result.exit_code == 2
    assert message in one_error_line(result)
    assert not model.exists()


def test_more_neighbours_than_samples_is_one_error_line_before_any_fit(tmp_path, config):
    """Issue 37: a ``ValueError`` from ``models/knn.py`` after loading everything."""
    model = tmp_path / "knn.skops"
    result = fit(config, model, "--params", "n_neighbors=1000000000")
    assert result.exit_code == 2 and "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines[:-1] == ["loading participant 1, tasks H, V"]  # the progress, then
    n = 2 * SMALL["blocks"] * (SMALL["block_rows"] - 2)  # a row before, one after, a block
    assert lines[-1] == (
        "error: field 'algorithms.knn.n_neighbors': n_neighbors=1000000000 needs at least "
        f"1000000000 training samples, but the training set of participant 1 (H+V) has {n}; "
        f"valid: at most {n} (or more data)"
    )
    assert not model.exists()


def test_an_unknown_algorithm_names_the_flag(tmp_path, config):
    model = tmp_path / "nope.skops"
    arguments = ["fit", "-a", "nope", "-p", "1", "-t", "H", "-c", str(config), "-o", str(model)]
    result = runner.invoke(app, arguments)
    assert result.exit_code == 2
    line = one_error_line(result)
    assert "--algorithm: unknown algorithm 'nope'; valid: lwpr, knn," in line
    assert "field 'algorithms'" not in line  # the config's field, which no one typed
    assert not model.exists()


@pytest.fixture
def model(tmp_path, config) -> Path:
    path = tmp_path / "model.skops"
    assert fit(config, path).exit_code == 0
    return path


def test_an_input_without_a_column_is_one_line_exit_3(tmp_path, model, recording):
    broken = tmp_path / "broken.csv"
    pd.read_csv(recording, index_col=0).drop(columns=["Bi_cl_effort"]).to_csv(broken)
    before = digest(broken)
    out = tmp_path / "predictions.csv"
    result = runner.invoke(app, ["predict", str(model), str(broken), "--out", str(out)])
    assert result.exit_code == 3
    line = one_error_line(result)
    assert "broken.csv" in line and "Bi_cl_effort" in line
    assert not out.exists()
    assert digest(broken) == before


def test_a_model_file_as_input_is_one_line_exit_3(tmp_path, model):
    out = tmp_path / "predictions.csv"
    result = runner.invoke(app, ["predict", str(model), str(model), "--out", str(out)])
    assert result.exit_code == 3
    assert "not UTF-8 text" in one_error_line(result)
    assert not out.exists()


def test_a_csv_as_model_is_one_line_exit_3(tmp_path, recording):
    out = tmp_path / "predictions.csv"
    result = runner.invoke(app, ["predict", str(recording), str(recording), "--out", str(out)])
    assert result.exit_code == 3
    assert "not an exogen model file" in one_error_line(result)
    assert not out.exists()


def test_predictions_never_replace_the_input(model, recording):
    before = digest(recording)
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(recording)])
    assert result.exit_code == 2
    assert "is an input of the command" in one_error_line(result)
    assert digest(recording) == before


def test_models_show_refuses_a_file_that_is_not_a_model(recording):
    result = runner.invoke(app, ["models", "show", str(recording)])
    assert result.exit_code == 3
    assert "not an exogen model file" in one_error_line(result)


def test_fit_never_replaces_a_file_that_is_not_a_model(tmp_path, config, recording):
    before = digest(recording)
    result = fit(config, recording)
    assert result.exit_code == 2
    assert "is not an exogen model file" in one_error_line(result)
    assert digest(recording) == before


def test_fit_replaces_its_own_model_file(tmp_path, config, model):
    result = fit(config, model, "--params", "n_neighbors=2")
    assert result.exit_code == 0, result.output
    assert load_model(model).metadata["params"] == {"n_neighbors": 2}


def test_a_model_of_a_folder_dataset_with_its_own_task_codes_predicts_its_files(
    tmp_path, monkeypatch
):
    # the synthetic wearer's H and E written as a user's folder with tasks REACH and CUP
    monkeypatch.setenv("EXOGEN_CACHE_DIR", str(tmp_path / "cache"))
    source = resolve_dataset("synthetic", SMALL)
    lab = tmp_path / "lab"
    for task, code in (("H", "REACH"), ("E", "CUP")):
        path = lab / "participant1" / f"Processed_data_{code}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        source.processed_frame(1, task).to_csv(path)
    model, out = tmp_path / "reach.skops", tmp_path / "cup.csv"
    arguments = ["fit", "-a", "ridge", "--data", str(lab), "-p", "1", "-t", "REACH", "-o"]
    fitted = runner.invoke(app, [*arguments, str(model)])
    assert fitted.exit_code == 0, fitted.output
    recording = lab / "participant1" / "Processed_data_CUP.csv"
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(out)])
    assert result.exit_code == 0, result.output
    predictions = pd.read_csv(out)
    expected = load_model(model).predict_file(recording)
    assert len(predictions) == len(pd.read_csv(recording))
    np.testing.assert_allclose(
        predictions.drop(columns=["row", "reason"]).to_numpy(),
        expected.drop(columns=["row", "reason"], errors="ignore").to_numpy(),
        equal_nan=True,
    )


@pytest.mark.parametrize(
    ("preset", "kind"), [(None, "all"), ("full", "all"), ("paper", "averaged_trials")]
)
def test_fit_without_a_config_learns_from_every_valid_sample_and_says_so(tmp_path, preset, kind):
    """The model a lab deploys: without ``--config`` every sample whose step ahead is in
    its threshold block (every row but a block's last: tests/samples/test_build.py) of
    both tasks; ``--preset paper`` the paper's averaged trials, far fewer. The line
    printed names the count against the files' rows."""
    out = tmp_path / "knn.skops"
    data = ["--dataset", "synthetic", "-p", "1", "-t", "H,V", "-a", "knn", "-o", str(out)]
    flags = [] if preset is None else ["--preset", preset]
    result = runner.invoke(app, ["fit", *data, *flags])
    assert result.exit_code == 0, result.output
    meta = load_model(out).metadata
    frames = [resolve_dataset("synthetic").load_task(1, task) for task in ("H", "V")]
    rows = sum(len(frame) for frame in frames)
    every = rows - sum(frame["block"].nunique() for frame in frames)
    assert meta["config"]["selection"]["kind"] == kind
    assert meta["n_train"] == every if kind == "all" else meta["n_train"] < every / 4
    expected = f"({meta['n_train']:,} samples of the recordings' {rows:,} rows: preset "
    assert expected + f"{preset or 'full'}, selection {kind})" in " ".join(result.stdout.split())
