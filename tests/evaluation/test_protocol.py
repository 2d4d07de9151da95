"""The protocol on a dataset with known structure, checked against hand-run scikit-learn.

``PairsSource`` (see ``study_fakes``): all tasks share a linear dynamics f; A and B cover
the same input region, C a distant one. So a linear model transfers everywhere and a
nearest-neighbour model only between A and B, and within-task scores are near 100%.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import mean_absolute_error, r2_score, root_mean_squared_error
from sklearn.model_selection import KFold

from exogen.config.study import build_config, build_run_options
from exogen.data.schema import BACKWARD_DELTAS, INPUTS, INTEGRATED_ANGLES
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.units import fit_units
from exogen.evaluation.work import derived_seed
from exogen.experiments.study import run_study
from exogen.results import RESULT_COLUMNS, read_results
from exogen.samples import averaged_trials, build_samples, subsample
from tests.evaluation.study_fakes import FakeRegistry, PairsSource, true_samples

SOURCE = PairsSource(n_pairs=300)
REGISTRY = FakeRegistry()


def study(tmp_path, name="out", **fields):
    raw = {"selection": {"kind": "all"}, "n_jobs": 1, "out": tmp_path / name, **fields}
    return run_study(build_config(raw), build_run_options(raw), dataset=SOURCE, registry=REGISTRY)


def r2_cells(results: pd.DataFrame) -> pd.Series:
    """(algorithm, home, test) -> mean over folds of the averaged R^2."""
    r2 = results[(results["metric"] == "r2") & (results["output"] == "all")]
    return r2.groupby(["algorithm", "home_task", "test_task"])["value"].mean()


@pytest.fixture(scope="module")
def transfer(tmp_path_factory):
    return study(tmp_path_factory.mktemp("transfer"), algorithms=["ridge", "knn", "tuned_knn"])


def test_cross_task_matrix_shows_the_known_structure(transfer):
    cells = r2_cells(transfer.results)
    tasks = ("A", "B", "C")
    for home in tasks:
        for test in tasks:
            assert cells["ridge", home, test] > 99  # linear f: transfers everywhere
    for home, test in [("A", "A"), ("B", "B"), ("C", "C"), ("A", "B"), ("B", "A")]:
        assert cells["knn", home, test] > 95  # same region
    for home, test in [("A", "C"), ("B", "C"), ("C", "A"), ("C", "B")]:
        assert cells["knn", home, test] < 0  # a distant region: far below the mean predictor
    assert transfer.summary["not_requested"] == ["sleepy"]
    scores = {row["algorithm"]: row for row in transfer.summary["algorithms"]}
    off = [cells["knn", h, t] for h in tasks for t in tasks if h != t]
    assert scores["knn"]["cross_task_r2"] == pytest.approx(np.mean(off))
    assert scores["knn"]["cross_task_cells"] == 6
    diagonal = [cells["knn", t, t] for t in tasks]
    assert scores["knn"]["within_task_r2"] == pytest.approx(np.mean(diagonal))


def test_diagonal_and_transfer_equal_a_hand_run_kfold(transfer):
    table = transfer.results
    X, Y = true_samples(SOURCE, 1, "A")
    X_other, Y_other = true_samples(SOURCE, 1, "C")
    for fold, (train, test) in enumerate(KFold(5, shuffle=False).split(X)):
        model = REGISTRY.build_model("knn").fit(X[train], Y[train])
        predicted = model.predict(X[test])

        def value(test_task, output, metric, fold=fold):
            rows = table[
                (table["algorithm"] == "knn")
                & (table["home_task"] == "A")
                & (table["fold"] == fold)
                & (table["test_task"] == test_task)
                & (table["output"] == output)
                & (table["metric"] == metric)
            ]
            assert len(rows) == 1
            return rows["value"].iloc[0]

        assert value("A", "all", "r2") == pytest.approx(100 * r2_score(Y[test], predicted))
        per_output = 100 * r2_score(Y[test], predicted, multioutput="raw_values")
        assert value("A", "elbow_velocity_delta", "r2") == pytest.approx(per_output[1])
        rmse = root_mean_squared_error(Y[test], predicted, multioutput="raw_values")
        assert value("A", "wrist_angle_delta", "rmse") == pytest.approx(rmse[2])
        transferred = model.predict(X_other)
        assert value("C", "all", "r2") == pytest.approx(100 * r2_score(Y_other, transferred))
        mae = mean_absolute_error(Y_other, transferred)
        assert value("C", "all", "mae") == pytest.approx(mae)
        assert value("A", "all", "fit_seconds") > 0


def test_table_is_tidy_complete_and_written(transfer):
    table = transfer.results
    assert tuple(table.columns) == RESULT_COLUMNS
    keys = ["algorithm", "home_task", "fold", "test_task", "output", "metric"]
    assert not table.duplicated(keys).any()
    fits = table[table["metric"] == "fit_seconds"]
    assert len(fits) == 3 * 3 * 5 and (fits["test_task"] == fits["home_task"]).all()
    predictions = table[table["metric"] == "predict_seconds"]
    assert len(predictions) == 3 * 3 * 5 * 3
    on_disk = read_results(transfer.out / "results.parquet")
    pd.testing.assert_frame_equal(on_disk, table)


def test_tuning_chooses_on_the_home_task_only_and_is_used_for_every_fold(transfer):
    grid = [1, 8, 40]
    for home in ("A", "B", "C"):
        X, Y = true_samples(SOURCE, 1, home)
        inner = list(KFold(3, shuffle=False).split(X))
        means = []
        for k in grid:
            scores = []
            for train, test in inner:
                model = REGISTRY.build_model("knn", {"n_neighbors": k}).fit(X[train], Y[train])
                scores.append(100 * r2_score(Y[test], model.predict(X[test])))
            means.append(np.mean(scores))
        best = grid[int(np.argmax(means))]
        chosen = [t for t in transfer.summary["tuned"] if t["home_task"] == home]
        assert chosen == [
            {
                "participant": 1,
                "algorithm": "tuned_knn",
                "home_task": home,
                "params": {"n_neighbors": best},
                "inner_r2": pytest.approx(max(means)),
            }
        ]
        train, test = next(KFold(5, shuffle=False).split(X))
        model = REGISTRY.build_model("knn", {"n_neighbors": best}).fit(X[train], Y[train])
        table = transfer.results
        row = table[
            (table["algorithm"] == "tuned_knn")
            & (table["home_task"] == home)
            & (table["fold"] == 0)
            & (table["test_task"] == home)
            & (table["output"] == "all")
            & (table["metric"] == "r2")
        ]
        expected = 100 * r2_score(Y[test], model.predict(X[test]))
        assert row["value"].iloc[0] == pytest.approx(expected)
    tuning = pd.read_csv(transfer.out / "tuning.csv")
    assert len(tuning) == 3 * len(grid) and tuning["chosen"].sum() == 3


def test_an_explicit_parameter_is_not_tuned(tmp_path):
    plan = resolve_study(
        build_config({"algorithms": {"tuned_knn": {"n_neighbors": 3}}}),
        dataset=SOURCE,
        registry=REGISTRY,
    )
    assert plan.grids == {"tuned_knn": {}}


def test_every_registered_algorithm_is_run_by_default():
    plan = resolve_study(build_config({}), dataset=SOURCE, registry=REGISTRY)
    assert plan.algorithms == ("ridge", "knn", "tuned_knn", "sleepy")


def test_averaging_changes_only_the_averaged_r2_and_needs_no_refit(tmp_path):
    store = tmp_path / "units"
    uniform = study(tmp_path, "u", algorithms=["knn"], unit_store=store)
    weighted = study(
        tmp_path, "w", algorithms=["knn"], unit_store=store, r2_averaging="variance_weighted"
    )
    assert weighted.summary["units"] == {
        "computed": 0,
        "reused": 15,
        "recomputed": 0,
        "recomputed_because": {},
    }
    a, b = uniform.results, weighted.results
    averaged = (a["metric"] == "r2") & (a["output"] == "all")
    pd.testing.assert_frame_equal(a[~averaged], b[~averaged])
    assert (a.loc[averaged, "value"] != b.loc[averaged, "value"]).all()
    X, Y = true_samples(SOURCE, 1, "B")
    train, test = next(KFold(5, shuffle=False).split(X))
    model = REGISTRY.build_model("knn").fit(X[train], Y[train])
    expected = 100 * r2_score(Y[test], model.predict(X[test]), multioutput="variance_weighted")
    cell = b[averaged & (b["home_task"] == "B") & (b["test_task"] == "B") & (b["fold"] == 0)]
    assert cell["value"].iloc[0] == pytest.approx(expected)


def test_the_output_directory_is_not_part_of_a_unit(tmp_path):
    store = tmp_path / "shared"
    first = study(tmp_path, "one", algorithms=["ridge"], unit_store=store)
    second = study(tmp_path, "two", algorithms=["ridge"], unit_store=store, csv=True)
    assert first.summary["units"]["computed"] == 15
    assert second.summary["units"] == {
        "computed": 0,
        "reused": 15,
        "recomputed": 0,
        "recomputed_because": {},
    }
    pd.testing.assert_frame_equal(first.results, second.results)
    assert (tmp_path / "two" / "results.csv").is_file()


def keys_of(**fields) -> set[str]:
    config = build_config({"algorithms": ["ridge"], **fields})
    return {u.key for u in fit_units(resolve_study(config, dataset=SOURCE, registry=REGISTRY), {})}


def test_unit_keys_change_with_what_decides_the_numbers_only():
    base = keys_of()
    for fields in (
        {"target": "next_state"},
        {"inputs": "no_integrated_angles"},
        {"selection": {"kind": "all"}},
        {"folds": "shuffled"},
        {"n_folds": 4},
        {"seed": 1},
        {"max_train_samples": {"ridge": 10}},
        {"algorithms": {"ridge": {"alpha": 2.0}}},
        {"tasks": ["A", "B"]},
    ):
        assert keys_of(**fields).isdisjoint(base), fields
    for fields in (
        {"r2_averaging": "variance_weighted"},
        {"n_jobs": 2},
        {"out": "elsewhere"},
        {"csv": True},
        {"max_train_samples": {"knn": 10}},  # another algorithm's restriction
    ):
        assert keys_of(**fields) == base, fields


def samples_of(**fields):
    config = build_config({"algorithms": ["ridge"], **fields})
    plan = resolve_study(config, dataset=SOURCE, registry=REGISTRY)
    frames = {(1, "A"): SOURCE.load_task(1, "A")}
    return study_samples(plan, frames)[(1, "A", 1)]


def test_target_changes_the_outputs_and_nothing_else():
    delta = samples_of(selection={"kind": "all"})
    following = samples_of(selection={"kind": "all"}, target="next_state")
    np.testing.assert_array_equal(following.X, delta.X)
    np.testing.assert_allclose(following.Y, delta.Y + delta.X[:, :4])
    backward = samples_of(selection={"kind": "all"}, target="backward_delta")
    assert backward.output_names == BACKWARD_DELTAS
    everything = samples_of(selection={"kind": "all"}, target="next_all")
    assert everything.Y.shape[1] == len(INPUTS)
    np.testing.assert_array_equal(everything.X, delta.X)


def test_inputs_change_the_input_columns_and_nothing_else():
    paper = samples_of(selection={"kind": "all"})
    reduced = samples_of(selection={"kind": "all"}, inputs="no_integrated_angles")
    kept = [i for i, name in enumerate(INPUTS) if name not in INTEGRATED_ANGLES]
    assert reduced.input_names == tuple(INPUTS[i] for i in kept)
    np.testing.assert_array_equal(reduced.X, paper.X[:, kept])
    np.testing.assert_array_equal(reduced.Y, paper.Y)
    listed = samples_of(selection={"kind": "all"}, inputs=["biceps_effort", "elbow_angle"])
    np.testing.assert_array_equal(listed.X, paper.X[:, [8, 0]])


def test_selection_changes_which_samples_and_nothing_else():
    every = build_samples(SOURCE.load_task(1, "A"))
    assert len(samples_of(selection={"kind": "all"})) == 300
    chosen = samples_of(selection={"kind": "subsample", "n": 50}, seed=4)
    expected = subsample(every, 50, 4)
    np.testing.assert_array_equal(chosen.row, expected.row)
    np.testing.assert_array_equal(chosen.X, expected.X)
    averaged = samples_of(selection={"kind": "averaged_trials", "n_trials": 3, "length": 40})
    reference = averaged_trials(every, 3, 40)
    np.testing.assert_array_equal(averaged.X, reference.X)
    np.testing.assert_array_equal(averaged.Y, reference.Y)


def test_training_restriction_is_a_seeded_subsample_and_the_summary_says_so(tmp_path):
    outcome = study(tmp_path, algorithms=["ridge"], tasks=["A"], max_train_samples={"ridge": 50})
    (note,) = outcome.summary["restricted"]
    assert note.startswith("ridge: max_train_samples 50")
    assert "5 of 5 fits were restricted (from 240-240 samples to 50)" in note
    every = build_samples(SOURCE.load_task(1, "A"))
    train, test = next(KFold(5, shuffle=False).split(every.X))
    training = subsample(every.take(train), 50, derived_seed(0, 1, "A", 0))
    model = REGISTRY.build_model("ridge").fit(training.X, training.Y)
    table = outcome.results
    cell = table[(table["fold"] == 0) & (table["output"] == "all") & (table["metric"] == "r2")]
    expected = 100 * r2_score(every.Y[test], model.predict(every.X[test]))
    assert cell["value"].iloc[0] == pytest.approx(expected)


def test_tuning_cap_compares_the_candidates_on_seeded_subsamples_of_the_inner_folds(tmp_path):
    """``tuning.max_train_samples``: each inner training fold is cut to a seeded
    subsample in time order, the inner test fold stays whole, and the chosen parameter is
    then fitted on the whole outer training fold."""
    grid, cap = [1, 8, 40], 60
    outcome = study(
        tmp_path, algorithms=["tuned_knn"], tasks=["A"], tuning={"max_train_samples": cap}
    )
    every = build_samples(SOURCE.load_task(1, "A"))
    means = []
    for k in grid:
        scores = []
        for index, (train, test) in enumerate(KFold(3, shuffle=False).split(every.X)):
            inner = subsample(every.take(train), cap, derived_seed(0, 1, "A", "inner", index))
            model = REGISTRY.build_model("knn", {"n_neighbors": k}).fit(inner.X, inner.Y)
            scores.append(100 * r2_score(every.Y[test], model.predict(every.X[test])))
        means.append(np.mean(scores))
    (tuned,) = outcome.summary["tuned"]
    assert tuned["params"] == {"n_neighbors": grid[int(np.argmax(means))]}
    assert tuned["inner_r2"] == pytest.approx(max(means))
    assert "at most 60 training samples per inner fold" in outcome.summary["choices"]["tuning"]
    # the outer folds' fits are whole
    assert outcome.summary["restricted"] == ["nothing: every fit used its whole training fold"]
