"""Training sets beyond one home task, on the dataset of known structure (``study_fakes``).

``PairsSource``: tasks A and B cover the same input region, C a distant one; f is linear
and shared. So nearest neighbours trained on A+B score well on A and B and badly on C,
and shots of C rescue them on C. Every expected value is computed here with scikit-learn
from the raw samples (``true_samples``), folds cut by hand with ``KFold``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.linear_model import SGDRegressor
from sklearn.metrics import r2_score
from sklearn.model_selection import KFold
from sklearn.multioutput import MultiOutputRegressor
from sklearn.neighbors import KNeighborsRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.units import UnitData, fit_units
from exogen.evaluation.work import fold_sets
from exogen.experiments.study import run_study
from exogen.models.registry import build_model
from tests.evaluation.study_fakes import SPECS, FakeRegistry, FakeSpec, PairsSource, true_samples

SOURCE = PairsSource(n_pairs=200)
TWO = PairsSource(n_pairs=200, participants=(1, 2))


def online_sgd() -> MultiOutputRegressor:
    """A multi-output linear model that can be updated online, deterministic."""
    return MultiOutputRegressor(SGDRegressor(random_state=0, shuffle=False, max_iter=50, tol=None))


class OnlineRegistry(FakeRegistry):
    """The fake registry and a model with ``partial_fit``."""

    def get_spec(self, name):
        if name == "sgd":
            return FakeSpec("sgd", "online linear model", {}, online_sgd)
        return super().get_spec(name)

    def model_names(self):
        return (*SPECS, "sgd")


REGISTRY = OnlineRegistry()


def config(**fields):
    return build_config({"selection": {"kind": "all"}, "n_folds": 4, **fields})


def study(tmp_path, source=SOURCE, **fields):
    raw = {"selection": {"kind": "all"}, "n_folds": 4, "n_jobs": 1, "out": tmp_path, **fields}
    return run_study(build_config(raw), build_run_options(raw), dataset=source, registry=REGISTRY)


def r2_rows(results: pd.DataFrame) -> pd.DataFrame:
    return results[(results["metric"] == "r2") & (results["output"] == "all")]


def units_and_data(cfg, source=SOURCE):
    plan = resolve_study(cfg, dataset=source, registry=REGISTRY)
    frames = {(p, t): source.load_task(p, t) for p in plan.participants for t in plan.tasks}
    samples = study_samples(plan, frames)
    data = {
        p: UnitData(
            samples={t: samples[(p, t, 1)] for t in plan.tasks},
            others={(q, t): samples[(q, t, 1)] for q, t, _ in samples if q != p},
        )
        for p in plan.participants
    }
    return fit_units(plan, {}), data


# ---- which training sets, which units -------------------------------------------------


def test_subsets_and_leave_one_task_out_enumerate_the_sets():
    units, _ = units_and_data(
        config(algorithms=["knn"], training={"kind": "subsets", "sizes": [1, 2]})
    )
    names = list(dict.fromkeys(u.home_task for u in units))
    assert names == ["A", "B", "C", "A+B", "A+C", "B+C"]  # the study's task order
    assert len(units) == 6 * 4
    loto, _ = units_and_data(config(algorithms=["knn"], training={"kind": "leave_one_task_out"}))
    assert list(dict.fromkeys(u.home_task for u in loto)) == ["A+B", "A+C", "B+C"]


def test_a_one_task_subset_is_the_single_unit_and_shares_its_key():
    single, _ = units_and_data(config(algorithms=["knn"]))
    subsets, _ = units_and_data(
        config(algorithms=["knn"], training={"kind": "subsets", "sizes": [1, 2]})
    )
    loto, _ = units_and_data(config(algorithms=["knn"], training={"kind": "leave_one_task_out"}))
    assert [u.key for u in single] == [u.key for u in subsets[:12]]
    # a pair of a subsets study is the same training set as in leave-one-task-out
    assert {u.key for u in subsets[12:]} == {u.key for u in loto}
    assert not {u.key for u in single} & {u.key for u in loto}


def test_pooled_training_set_is_the_union_of_its_tasks_training_folds():
    units, data = units_and_data(
        config(algorithms=["knn"], training={"kind": "leave_one_task_out"})
    )
    pooled = [u for u in units if u.home_task == "A+C"]
    assert len(pooled) == 4
    raw = {task: data[1].samples[task] for task in "AC"}
    for unit in pooled:
        training, tests, available = fold_sets(unit, data[1])
        expected_rows, expected_X = [], []
        for task in "AC":
            train, test = list(KFold(4).split(raw[task].X))[unit.fold]
            expected_rows.append(raw[task].row[train])
            expected_X.append(raw[task].X[train])
            np.testing.assert_array_equal(tests[task].row, raw[task].row[test])
        np.testing.assert_array_equal(training.row, np.concatenate(expected_rows))
        np.testing.assert_array_equal(training.X, np.concatenate(expected_X))
        assert available == len(training)
        assert tests["B"] is data[1].samples["B"]  # outside the set: scored whole
        # no segment spans the two tasks
        a_segments = set(training.segment[: len(expected_rows[0])])
        assert not a_segments & set(training.segment[len(expected_rows[0]) :])


def test_cross_participant_trains_on_the_others_only():
    cfg = config(algorithms=["knn"], training={"kind": "cross_participant", "tasks": "all"})
    units, data = units_and_data(cfg, TWO)
    unit = next(u for u in units if u.participant == 1 and u.fold == 2)
    assert unit.train_participants == (2,) and unit.home_task == "A+B+C"
    training, tests, _ = fold_sets(unit, data[1])
    rows = [
        data[1].others[(2, t)].row[list(KFold(4).split(data[1].others[(2, t)].X))[2][0]]
        for t in "ABC"
    ]
    np.testing.assert_array_equal(training.row, np.concatenate(rows))
    assert all(tests[t] is data[1].samples[t] for t in "ABC")  # the new participant, whole


class EditedSource(PairsSource):
    """Two participants whose files are identified one by one (like a folder dataset):
    ``edited`` changes the identity of participant 2's data only."""

    def __init__(self, edited: bool):
        super().__init__(n_pairs=200, participants=(1, 2))
        self.edited = edited

    def participant_provenance(self, participant: int) -> dict:
        return {"participant": participant, "edited": self.edited and participant == 2}


def test_a_unit_trained_on_another_participant_is_keyed_by_that_participants_data():
    cfg = config(algorithms=["knn"], training={"kind": "cross_participant"})
    before, _ = units_and_data(cfg, EditedSource(False))
    after, _ = units_and_data(cfg, EditedSource(True))
    scoring_1 = [(b.key, a.key) for b, a in zip(before, after, strict=True) if b.participant == 1]
    assert all(b != a for b, a in scoring_1)  # trained on participant 2's edited data
    single_before, _ = units_and_data(config(algorithms=["knn"]), EditedSource(False))
    single_after, _ = units_and_data(config(algorithms=["knn"]), EditedSource(True))
    same = [b.key == a.key for b, a in zip(single_before, single_after, strict=True)]
    assert same == [u.participant == 1 for u in single_before]


# ---- the study's numbers ----------------------------------------------------------------


def test_pooled_study_scores_equal_a_hand_run_kfold(tmp_path):
    outcome = study(tmp_path, algorithms=["knn"], training={"kind": "leave_one_task_out"})
    rows = r2_rows(outcome.results)
    assert set(rows["train_tasks"]) == {"A+B", "A+C", "B+C"}
    assert (rows["train_tasks"] == rows["home_task"]).all()
    assert set(rows["train_participants"]) == {"1"}
    (XA, YA), (XC, YC), (XB, YB) = (true_samples(SOURCE, 1, t) for t in "ACB")
    for fold, ((a_train, a_test), (c_train, c_test)) in enumerate(
        zip(KFold(4).split(XA), KFold(4).split(XC), strict=True)
    ):
        X = np.concatenate([XA[a_train], XC[c_train]])
        Y = np.concatenate([YA[a_train], YC[c_train]])
        model = Pipeline([("s", StandardScaler()), ("m", KNeighborsRegressor(5))]).fit(X, Y)
        cell = rows[(rows["home_task"] == "A+C") & (rows["fold"] == fold)].set_index("test_task")
        assert cell.loc["A", "value"] == pytest.approx(
            100 * r2_score(YA[a_test], model.predict(XA[a_test]))
        )
        assert cell.loc["C", "value"] == pytest.approx(
            100 * r2_score(YC[c_test], model.predict(XC[c_test]))
        )
        assert cell.loc["B", "value"] == pytest.approx(100 * r2_score(YB, model.predict(XB)))


def test_cross_participant_study_scores_the_new_participant_with_the_others_models(tmp_path):
    training = {"kind": "cross_participant", "tasks": "same"}
    outcome = study(tmp_path, source=TWO, algorithms=["knn", "tuned_knn"], training=training)
    rows = r2_rows(outcome.results)
    assert set(zip(rows["participant"], rows["train_participants"], strict=True)) == {
        (1, "2"),
        (2, "1"),
    }
    assert outcome.summary["choices"]["training"] == {
        "kind": "cross_participant",
        "tasks": "same",
        "own_tasks": [],
        "shots": [0],
        "adapt": ["lwpr"],
    }
    (XA2, YA2), (XA1, YA1) = true_samples(TWO, 2, "A"), true_samples(TWO, 1, "A")
    for fold, (train, _) in enumerate(KFold(4).split(XA2)):
        model = Pipeline([("s", StandardScaler()), ("m", KNeighborsRegressor(5))])
        model.fit(XA2[train], YA2[train])
        cell = rows[
            (rows["participant"] == 1)
            & (rows["algorithm"] == "knn")
            & (rows["home_task"] == "A")
            & (rows["fold"] == fold)
            & (rows["test_task"] == "A")
        ]
        # participant 1's A is not in the training set: scored whole
        assert cell["value"].item() == pytest.approx(100 * r2_score(YA1, model.predict(XA1)))


def test_cross_participant_with_shots_of_the_new_participant(tmp_path):
    training = {"kind": "cross_participant", "shots": [30]}
    rows = r2_rows(study(tmp_path, source=TWO, algorithms=["knn"], training=training).results)
    shot = rows[rows["shots"] == 30]
    assert set(shot["train_participants"]) == {"1", "2"} and len(shot) == 2 * 3 * 3 * 4
    (XA2, YA2), (XC1, YC1) = true_samples(TWO, 2, "A"), true_samples(TWO, 1, "C")
    train, _ = list(KFold(4).split(XA2))[3]
    X, Y = np.concatenate([XA2[train], XC1[:30]]), np.concatenate([YA2[train], YC1[:30]])
    model = Pipeline([("s", StandardScaler()), ("m", KNeighborsRegressor(5))]).fit(X, Y)
    cell = shot[
        (shot["participant"] == 1)
        & (shot["home_task"] == "A")
        & (shot["fold"] == 3)
        & (shot["test_task"] == "C")
    ]
    assert cell["train_participants"].item() == "2"
    assert cell["value"].item() == pytest.approx(100 * r2_score(YC1[30:], model.predict(XC1[30:])))


def test_pooling_a_distant_task_rescues_nearest_neighbours_on_it(tmp_path):
    single = r2_rows(study(tmp_path / "s", algorithms=["knn"]).results)
    pooled = r2_rows(
        study(
            tmp_path / "p",
            algorithms=["knn", "tuned_knn"],
            training={"kind": "subsets", "sizes": [2]},
        ).results
    )
    on_c = pooled[(pooled["home_task"] == "A+C") & (pooled["test_task"] == "C")]["value"].mean()
    from_a = single[(single["home_task"] == "A") & (single["test_task"] == "C")]["value"].mean()
    assert from_a < 0 < 95 < on_c


def test_few_shot_refits_on_the_first_shots_and_scores_the_rest(tmp_path):
    training = {"kind": "few_shot", "shots": [0, 30], "adapt": ["sgd"]}
    outcome = study(tmp_path, algorithms=["knn", "sgd"], training=training)
    rows = r2_rows(outcome.results)
    shot = rows[(rows["shots"] == 30) & (rows["algorithm"] == "knn")]
    assert set(zip(shot["home_task"], shot["test_task"], strict=True)) == {
        (h, d) for h in "ABC" for d in "ABC" if h != d
    }
    assert set(shot["prediction"]) == {"direct"}
    (XA, YA), (XC, YC) = true_samples(SOURCE, 1, "A"), true_samples(SOURCE, 1, "C")
    train, _ = list(KFold(4).split(XA))[1]
    X, Y = np.concatenate([XA[train], XC[:30]]), np.concatenate([YA[train], YC[:30]])
    model = Pipeline([("s", StandardScaler()), ("m", KNeighborsRegressor(5))]).fit(X, Y)
    cell = shot[(shot["home_task"] == "A") & (shot["test_task"] == "C") & (shot["fold"] == 1)]
    assert cell["value"].item() == pytest.approx(100 * r2_score(YC[30:], model.predict(XC[30:])))
    # the zero-shot rows are the one-task study's, the diagonal included
    zero = rows[rows["shots"] == 0]
    plain = r2_rows(study(tmp_path / "plain", algorithms=["knn", "sgd"]).results)
    pd.testing.assert_frame_equal(zero.reset_index(drop=True), plain.reset_index(drop=True))
    assert (
        cell["value"].item()
        > 90
        > 0
        > plain[
            (plain["home_task"] == "A")
            & (plain["test_task"] == "C")
            & (plain["algorithm"] == "knn")
        ]["value"].mean()
    )


def test_few_shot_adapts_online_beside_refitting(tmp_path):
    training = {"kind": "few_shot", "shots": [30], "adapt": ["sgd"]}
    rows = r2_rows(study(tmp_path, algorithms=["knn", "sgd"], training=training).results)
    adapted = rows[rows["prediction"] == "adapted"]
    assert set(adapted["algorithm"]) == {"sgd"} and set(adapted["shots"]) == {30}
    (XA, YA), (XC, YC) = true_samples(SOURCE, 1, "A"), true_samples(SOURCE, 1, "C")
    train, _ = next(iter(KFold(4).split(XA)))
    model = Pipeline([("s", StandardScaler()), ("m", online_sgd())]).fit(XA[train], YA[train])
    model[-1].partial_fit(model[0].transform(XC[:30]), YC[:30])
    cell = adapted[
        (adapted["home_task"] == "A") & (adapted["test_task"] == "C") & (adapted["fold"] == 0)
    ]
    assert cell["value"].item() == pytest.approx(100 * r2_score(YC[30:], model.predict(XC[30:])))


# ---- bad input ------------------------------------------------------------------------


def test_pooling_needs_two_tasks(tmp_path):
    with pytest.raises(ConfigError, match=r"'leave_one_task_out' needs at least 2 tasks"):
        study(
            tmp_path / "out",
            algorithms=["knn"],
            tasks=["A"],
            training={"kind": "leave_one_task_out"},
        )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("training", "source", "words"),
    [
        ({"kind": "subsets", "sizes": [3]}, SOURCE, ["training.sizes", "valid: 1 to 2"]),
        ({"kind": "subsets", "sizes": [0]}, SOURCE, ["training", "sizes"]),
        (
            {"kind": "cross_participant"},
            SOURCE,
            ["cross_participant", "at least 2", "participants"],
        ),
        (
            {"kind": "cross_participant", "own_tasks": ["Z"]},
            TWO,
            ["training.own_tasks", "valid: A, B, C"],
        ),
        ({"kind": "few_shot", "shots": [-1]}, SOURCE, ["training", "shots"]),
        ({"kind": "few_shot", "shots": [199]}, SOURCE, ["training.shots", "valid: 0 to 198"]),
        ({"kind": "cross_participant", "shots": [500]}, TWO, ["training.shots", "valid: 0 to 198"]),
        (
            {"kind": "few_shot", "adapt": ["knn"]},
            SOURCE,
            ["training.adapt", "partial_fit", "valid: sgd"],
        ),
        ({"kind": "single", "sizes": [1]}, SOURCE, ["training.sizes", "not read by kind 'single'"]),
        (
            {"kind": "few_shot", "adapt": ["lwrp"]},
            SOURCE,
            ["training.adapt", "lwrp", "valid: ridge"],
        ),
        ({"kind": "pooled"}, SOURCE, ["training", "kind"]),
    ],
)
def test_bad_training_config_is_one_line_naming_the_field(tmp_path, training, source, words):
    with pytest.raises(ConfigError) as caught:
        study(tmp_path / "out", source=source, algorithms=["knn", "sgd"], training=training)
    message = str(caught.value)
    assert "\n" not in message
    for word in words:
        assert word in message
    assert not (tmp_path / "out").exists()  # nothing written


def test_lwpr_adapts_online_like_a_hand_run_partial_fit(tmp_path):
    """The registry's LWPR (init_D given, so not tuned): trained on A's fold, updated
    online on C's first 20 samples through its fitted scaling, scored on the rest of C."""
    source = PairsSource(n_pairs=80)
    training = {"kind": "few_shot", "shots": [20], "adapt": ["lwpr"]}
    raw = {"selection": {"kind": "all"}, "n_folds": 2, "n_jobs": 1, "out": tmp_path}
    raw |= {"algorithms": {"lwpr": {"init_D": 25.0}}, "training": training}
    results = run_study(build_config(raw), build_run_options(raw), dataset=source).results
    rows = r2_rows(results)
    cell = rows[
        (rows["prediction"] == "adapted")
        & (rows["home_task"] == "A")
        & (rows["test_task"] == "C")
        & (rows["fold"] == 1)
    ]
    (XA, YA), (XC, YC) = true_samples(source, 1, "A"), true_samples(source, 1, "C")
    train, _ = list(KFold(2).split(XA))[1]
    model = build_model("lwpr", {"init_D": 25.0}, n_threads=1, random_state=0)
    model.fit(XA[train], YA[train])
    model[-1].partial_fit(model[:-1].transform(XC[:20]), YC[:20])
    assert cell["value"].item() == pytest.approx(100 * r2_score(YC[20:], model.predict(XC[20:])))
