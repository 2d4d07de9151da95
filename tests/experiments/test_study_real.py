"""The study on the real PeARL recordings: one participant, two tasks, fast algorithms."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import r2_score
from sklearn.model_selection import KFold
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config, build_run_options, load_config
from exogen.evaluation.trials import TRIAL_COLUMNS
from exogen.experiments.study import run_study
from exogen.models.registry import build_model
from exogen.parquet import read_parquet
from exogen.results import RESULT_COLUMNS, read_results
from exogen.samples import averaged_trials, build_samples, trial_curves
from exogen.store.unit_store import UnitStore


@pytest.fixture(scope="module")
def outcome(pearl, tmp_path_factory):
    out = tmp_path_factory.mktemp("pearl") / "paper"
    raw = {
        "participants": [1],
        "tasks": ["H", "V"],
        "algorithms": ["knn", "xgboost"],
        "n_jobs": 1,
        "out": str(out),
    }
    return run_study(build_config(raw), build_run_options(raw), dataset=pearl)


def test_paper_preset_on_real_data_writes_a_complete_labelled_study(outcome, pearl):
    table = outcome.results
    assert tuple(table.columns) == RESULT_COLUMNS
    assert set(table["algorithm"]) == {"knn", "xgboost"}
    cells = table.groupby(["algorithm", "home_task", "fold", "test_task"]).size()
    assert len(cells) == 2 * 2 * 5 * 2
    r2 = table[table["metric"] == "r2"]["value"]
    assert np.isfinite(r2).all()
    pd.testing.assert_frame_equal(read_results(outcome.out / "results.parquet"), table)

    assert "OUR INTERPRETATION" in outcome.summary["label"]
    summary_file = json.loads((outcome.out / "summary.json").read_text())
    assert summary_file["label"] == outcome.summary["label"]
    assert [a["algorithm"] for a in summary_file["algorithms"]] == ["knn", "xgboost"]
    assert "OUR INTERPRETATION" in (outcome.out / "summary.md").read_text()
    provenance = json.loads((outcome.out / "provenance.json").read_text())
    assert "OUR INTERPRETATION" in provenance["label"]
    assert provenance["dataset"] == pearl.provenance()
    assert provenance["packages"]["scikit-learn"]
    written = load_config(outcome.out / "config.yaml")
    assert written.participants == [1] and written.tasks == ["H", "V"]
    assert written.algorithms == {"knn": {}, "xgboost": {}}


def test_diagonal_fold_equals_a_hand_fit_on_averaged_trials(outcome, pearl):
    home = averaged_trials(build_samples(pearl.load_task(1, "V")), 4, 250)
    other = averaged_trials(build_samples(pearl.load_task(1, "H")), 4, 250)
    train, test = list(KFold(5, shuffle=False).split(home.X))[2]
    assert len(train) == 200  # the paper's training set size under our interpretation
    model = build_model("knn", n_threads=1).fit(home.X[train], home.Y[train])
    table = outcome.results
    r2 = table[
        (table["algorithm"] == "knn")
        & (table["home_task"] == "V")
        & (table["fold"] == 2)
        & (table["output"] == "all")
        & (table["metric"] == "r2")
    ].set_index("test_task")["value"]
    assert r2["V"] == pytest.approx(100 * r2_score(home.Y[test], model.predict(home.X[test])))
    assert r2["H"] == pytest.approx(100 * r2_score(other.Y, model.predict(other.X)))
    store = UnitStore(outcome.out / "units")
    records = [store.load(key) for key in store.finished()]
    assert {r["n_train"] for r in records} == {200}


def test_trial_curves_are_written_for_fig_3(outcome, pearl):
    trials = read_parquet(outcome.out / "trials.parquet")
    assert tuple(trials.columns) == TRIAL_COLUMNS
    assert len(trials) == 1 * 2 * 4 * 250 * 2
    curves, _ = trial_curves(build_samples(pearl.load_task(1, "H")), 4, 250)
    angle = trials[(trials["task"] == "H") & (trials["column"] == "elbow_angle")]
    np.testing.assert_array_equal(
        angle.sort_values(["trial", "point"])["value"].to_numpy(), curves[:, :, 0].ravel()
    )


def test_cli_runs_the_study_and_resumes(pearl, tmp_path):
    out = tmp_path / "cli"
    args = ["study", "--out", str(out), "-p", "1", "-t", "H,P", "-a", "knn"]
    args += ["--n-jobs", "1", "--csv", "--no-progress"]
    first = CliRunner().invoke(app, args)
    assert first.exit_code == 0, first.output
    assert "knn" in first.output and "OUR INTERPRETATION" in first.output
    assert "Units: 10 computed, 0 reused" in first.output
    table = read_results(out / "results.parquet")
    pd.testing.assert_frame_equal(read_results(out / "results.csv"), table)
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0, again.output
    assert "Units: 0 computed, 10 reused" in again.output
    pd.testing.assert_frame_equal(read_results(out / "results.parquet"), table)  # timings too


def test_cli_report_flag_writes_the_report(pearl, tmp_path):
    out = tmp_path / "with-report"
    args = ["study", "--out", str(out), "-p", "1", "-t", "H,P", "-a", "knn", "-j", "1"]
    result = CliRunner().invoke(app, [*args, "--no-progress", "--report"])
    assert result.exit_code == 0, result.output
    html = (out / "report" / "index.html").read_text()
    assert "knn" in html and "Data quality" in html
    assert (out / "report" / "report.md").is_file()
