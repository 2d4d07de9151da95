"""A scikit-learn splitter as a study's folds: a study with ``GroupKFold`` holds out the
index sets scikit-learn's ``GroupKFold`` gives on the threshold blocks, computed here from
the loaded frame's recording and block columns; its held-out R^2 is Ridge's fitted by hand
on those folds; a ``KFold(5)`` object gives the numbers of ``folds: contiguous`` (both are
unshuffled ``KFold``); a splitter that cannot cut the samples is refused with one line."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.linear_model import Ridge
from sklearn.metrics import r2_score
from sklearn.model_selection import GroupKFold, KFold, TimeSeriesSplit
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import exogen
from exogen.data.schema import BLOCK, RECORDING, ROW
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.units import UnitData, fit_units
from exogen.evaluation.work import fold_sets

FIELDS = {
    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 4}},
    "tasks": ["H", "V"],
    "algorithms": {"ridge": {"alpha": 1.0}},
    "selection": {"kind": "all"},
    "unseen_answer": False,
}


def _blocks(frame: pd.DataFrame, rows: np.ndarray) -> np.ndarray:
    """The (recording, block) of each sample's row, as one id per pair."""
    at = frame.set_index(ROW).loc[rows]
    return at[RECORDING].to_numpy() * 1000 + at[BLOCK].to_numpy()


def _unit_data(config: exogen.StudyConfig) -> tuple[list, UnitData, dict]:
    plan = resolve_study(config)
    frames = {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}
    samples = study_samples(plan, frames)
    data = UnitData(samples={t: samples[(1, t, 1)] for t in plan.tasks})
    return fit_units(plan, {}), data, {t: frames[(1, t)] for t in plan.tasks}


def test_group_kfold_holds_out_scikit_learns_folds_of_the_threshold_blocks():
    units, data, frames = _unit_data(exogen.build_config({**FIELDS, "folds": GroupKFold(2)}))
    assert {u.n_folds for u in units} == {2}
    for unit in units:
        samples = data.samples[unit.home_task]
        groups = _blocks(frames[unit.home_task], samples.row)
        assert len(set(groups)) == 4
        _, test = list(GroupKFold(2).split(samples.X, groups=groups))[unit.fold]
        sets = fold_sets(unit, data)
        held_out = sets.tests[unit.home_task]
        assert np.array_equal(held_out.row, samples.row[test])
        trained_on = _blocks(frames[unit.home_task], sets.training.row)
        assert not set(trained_on) & set(groups[test])  # whole blocks held out


def test_a_training_set_of_two_tasks_is_cut_by_the_splitter_in_each_task():
    fields = {**FIELDS, "tasks": ["H", "V", "E"], "training": {"kind": "leave_one_task_out"}}
    units, data, frames = _unit_data(exogen.build_config({**fields, "folds": GroupKFold(2)}))
    assert {u.home_task for u in units} == {"H+V", "H+E", "V+E"}
    for unit in units:
        sets = fold_sets(unit, data)
        expected_train = 0
        for task in unit.train_tasks:
            samples = data.samples[task]
            groups = _blocks(frames[task], samples.row)
            train, test = list(GroupKFold(2).split(samples.X, groups=groups))[unit.fold]
            assert np.array_equal(sets.tests[task].row, samples.row[test])
            expected_train += len(train)
        assert len(sets.training) == expected_train


def test_a_group_kfold_study_scores_ridge_as_fitted_by_hand_on_those_folds(tmp_path):
    config = exogen.build_config({**FIELDS, "tasks": ["H"], "folds": GroupKFold(2)})
    outcome = exogen.run_study(config, exogen.RunOptions(out=tmp_path / "groups", n_jobs=1))
    rows = outcome.results
    r2 = rows[(rows["metric"] == "r2") & (rows["output"] == "all")].set_index("fold")["value"]
    _, data, frames = _unit_data(config)
    samples = data.samples["H"]
    groups = _blocks(frames["H"], samples.row)
    for fold, (train, test) in enumerate(GroupKFold(2).split(samples.X, groups=groups)):
        model = make_pipeline(StandardScaler(), Ridge(alpha=1.0))
        model.fit(samples.X[train], samples.Y[train])
        by_hand = r2_score(samples.Y[test], model.predict(samples.X[test]))
        assert r2[fold] == pytest.approx(100 * by_hand, rel=1e-9)  # R^2 in percent


def test_a_kfold_object_gives_the_numbers_of_contiguous_folds(tmp_path):
    def values(folds, name):
        config = exogen.build_config({**FIELDS, "folds": folds})
        rows = exogen.run_study(config, exogen.RunOptions(out=tmp_path / name, n_jobs=1)).results
        rows = rows[~rows["metric"].isin(["fit_seconds", "predict_seconds"])]
        keys = ["home_task", "fold", "test_task", "output", "metric"]
        return rows.sort_values(keys).set_index(keys)["value"]

    by_name, by_object = values("contiguous", "named"), values(KFold(5), "object")
    assert len(by_name) > 0 and by_name.index.equals(by_object.index)
    assert np.array_equal(by_name.to_numpy(), by_object.to_numpy(), equal_nan=True)


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        (
            {"selection": {"kind": "averaged_trials"}, "folds": GroupKFold(2)},
            "field 'folds': GroupKFold(n_splits=2, random_state=None, shuffle=False) cannot "
            "cut participant 1, task H, 250 samples in 1 segment(s) (recording, threshold "
            "block): Cannot have number of splits n_splits=2 greater than the number of "
            "groups: 1.; valid: a splitter that fits them",
        ),
        (
            {"folds": TimeSeriesSplit(3, test_size=1)},
            "field 'folds': fold 0 of TimeSeriesSplit(gap=0, max_train_size=None, n_splits=3, "
            "test_size=1) on participant 1, task H (",
        ),
    ],
    ids=["one segment", "a fold too small"],
)
def test_a_splitter_that_cannot_cut_a_task_is_refused_when_the_study_is_resolved(fields, words):
    config = exogen.build_config({**FIELDS, **fields})
    with pytest.raises(ConfigError) as caught:
        _unit_data(config)
    assert str(caught.value).startswith(words) and "\n" not in str(caught.value)
