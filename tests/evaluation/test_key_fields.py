"""One source for a unit's key: the description is built from the unit's typed fields,
every unit field and every study config field is declared in the key or out of it (with
the reason), and changing any field declared in the key changes the keys of the units it
shapes, so a stale unit can never be reused for a config it does not describe."""

from __future__ import annotations

import dataclasses

import pytest
from sklearn.model_selection import GroupKFold, KFold, TimeSeriesSplit

from exogen.config.study import StudyConfig, build_config
from exogen.evaluation.cross_task import CrossTask
from exogen.evaluation.resolved import resolve_study
from exogen.evaluation.units import (
    CONFIG_IN_KEY,
    CONFIG_NOT_IN_KEY,
    FitUnit,
    TuneUnit,
    fit_units,
    tuning_units,
)

BASE = {
    "dataset": {"name": "synthetic", "params": {"participants": 2, "blocks": 2}},
    "participants": [1],
    "tasks": ["H", "V", "E"],
    "algorithms": ["ridge", "svr"],
    "selection": {"kind": "all"},
    "history": 1,
}
#: per config field in the key: (overrides of the base, the overrides that change it)
CHANGES: dict[str, tuple[dict, dict]] = {
    "dataset": ({}, {"dataset": {"name": "synthetic", "params": {"participants": 2, "seed": 1}}}),
    "participants": ({}, {"participants": [2]}),
    "tasks": ({}, {"tasks": ["H", "V", "LR"]}),
    "algorithms": ({}, {"algorithms": {"ridge": {"alpha": 0.5}, "svr": {}}}),
    "approximations": ({}, {"approximations": {"svr": "svr_nystroem"}}),
    "selection": ({}, {"selection": {"kind": "subsample", "n": 100}}),
    "target": ({}, {"target": "next_state"}),
    "inputs": ({}, {"inputs": "no_integrated_angles"}),
    "folds": ({}, {"folds": "shuffled"}),
    "n_folds": ({}, {"n_folds": 3}),
    "max_train_samples": ({}, {"max_train_samples": {"ridge": 50}}),
    "max_test_samples": ({}, {"max_test_samples": 50}),
    "tuning": ({}, {"tuning": {"inner_folds": 2}}),
    "seed": ({}, {"seed": 1}),
    "history": ({}, {"history": 2}),
    "history_form": ({}, {"history_form": "lagged"}),
    "horizons": ({}, {"horizons": [5]}),
    "prediction": ({}, {"prediction": ["direct", "rollout"]}),
    "rollout_stride": ({"prediction": ["rollout"]}, {"rollout_stride": 7}),
    "references": ({}, {"references": ["same_step"]}),
    "reference_start": ({}, {"reference_start": "skip"}),
    "residual_of": ({}, {"residual_of": "same_step"}),
    "training": ({}, {"training": {"kind": "leave_one_task_out"}}),
    "intervals": ({}, {"intervals": [0.9]}),
    "interval_calibration": (
        {"intervals": [0.9], "training": {"kind": "leave_one_task_out"}},
        {"interval_calibration": "within_task"},
    ),
}
#: a splitter as ``folds`` (``exogen.config.folds``): pairs of folds whose keys must differ
#: (another class, another parameter, another form) and pairs that describe one splitter
SPLITTER_CHANGES: list[tuple[object, object]] = [
    (GroupKFold(2), KFold(2)),
    (GroupKFold(2), GroupKFold(3)),
    (KFold(3), KFold(3, shuffle=True, random_state=0)),
    (KFold(3, shuffle=True, random_state=0), KFold(3, shuffle=True, random_state=1)),
    (TimeSeriesSplit(3), TimeSeriesSplit(3, gap=2)),
    (KFold(5), "contiguous"),
]
SPLITTER_SAME: list[tuple[object, object]] = [
    (GroupKFold(3), GroupKFold(3)),
    (GroupKFold(3), {"splitter": "sklearn.model_selection.GroupKFold", "params": {"n_splits": 3}}),
    (
        KFold(4),
        {
            "splitter": "sklearn.model_selection.KFold",
            "params": {"n_splits": 4},
            "groups": "segment",
        },
    ),
]
#: fields out of the key, and a change of each that must leave every key as it was
UNCHANGED: dict[str, dict] = {
    "r2_averaging": {"r2_averaging": "variance_weighted"},
    "statistics": {"statistics": {"bootstrap": 10, "confidence": 0.5}},
    "unseen_answer": {"unseen_answer": False},
}


def keys(raw: dict) -> set[str]:
    plan = resolve_study(build_config({**BASE, **raw}))
    tuned = {u.key for u in tuning_units(plan)}
    return tuned | {u.key for u in fit_units(plan, {})}


def test_every_config_field_is_declared_in_the_key_or_out_of_it_once():
    fields = set(StudyConfig.model_fields)
    assert set(CONFIG_IN_KEY) | set(CONFIG_NOT_IN_KEY) == fields
    assert not set(CONFIG_IN_KEY) & set(CONFIG_NOT_IN_KEY)


def test_every_field_in_the_key_has_a_change_tested_here():
    assert set(CHANGES) == set(CONFIG_IN_KEY) - {"preset"}
    assert set(UNCHANGED) == set(CONFIG_NOT_IN_KEY) - {"preset"}


@pytest.mark.parametrize("unit_class", [TuneUnit, FitUnit])
def test_every_unit_field_is_in_its_description_or_declared_out_of_it(unit_class):
    names = {f.name for f in dataclasses.fields(unit_class)}
    assert set(unit_class.KEY_FIELDS) | set(unit_class.NOT_IN_KEY) == names
    assert not set(unit_class.KEY_FIELDS) & set(unit_class.NOT_IN_KEY)


@pytest.mark.parametrize("field", sorted(CHANGES))
def test_a_change_of_a_field_in_the_key_gives_units_the_base_does_not_have(field):
    base, changed = CHANGES[field]
    before, after = keys(base), keys({**base, **changed})
    assert after and not after <= before


@pytest.mark.parametrize(("one", "other"), SPLITTER_CHANGES, ids=repr)
def test_another_splitter_gives_other_keys(one, other):
    """Every fit unit's (the tuning units' inner folds are contiguous whatever the folds)."""

    def fit_keys(folds: object) -> set[str]:
        return {u.key for u in fit_units(resolve_study(build_config({**BASE, "folds": folds})), {})}

    assert not fit_keys(one) & fit_keys(other)


@pytest.mark.parametrize(("one", "other"), SPLITTER_SAME, ids=repr)
def test_equal_splitters_give_the_same_keys(one, other):
    assert keys({"folds": one}) == keys({"folds": other})


@pytest.mark.parametrize("field", sorted(UNCHANGED))
def test_a_change_of_a_field_out_of_the_key_keeps_every_key(field):
    assert keys(UNCHANGED[field]) == keys({})


def test_the_description_holds_the_typed_fields_as_plain_values():
    plan = resolve_study(build_config(BASE))
    unit = fit_units(plan, {})[0]
    description = unit.description
    assert description["kind"] == "fit" and description["fold"] == unit.fold
    assert description["members"] == [[1, "H"]]
    assert description["data"]["inputs"] == list(plan.config.input_columns)
    assert description["forecast"]["history"] == 1


def test_intervals_change_the_fit_units_and_leave_the_tuning_units_as_they_were():
    """A tuning unit chooses parameters by inner CV; the intervals do not enter it, so a
    study that adds them reuses its tuning."""
    raw = {**BASE, "tuning": {"grids": {"ridge": {"alpha": [0.1, 1.0]}}}}
    plain = resolve_study(build_config(raw))
    both = resolve_study(build_config({**raw, "intervals": [0.9]}))
    assert {u.key for u in tuning_units(plain)} == {u.key for u in tuning_units(both)}
    assert tuning_units(plain)
    assert not {u.key for u in fit_units(plain, {})} & {u.key for u in fit_units(both, {})}


@pytest.mark.parametrize(
    "calibration", ["within_task", "cross_task", {"kind": "cross_task", "scale": "learned"}]
)
def test_one_task_training_keeps_its_interval_keys_whatever_the_calibration(calibration):
    """A one-task training set has no other task to calibrate across: its units (and so
    its numbers) are those of a config without the field."""
    assert keys({"intervals": [0.9], "interval_calibration": calibration}) == keys(
        {"intervals": [0.9]}
    )


def test_cross_task_calibration_changes_only_the_fit_units_with_intervals():
    """Across tasks, with intervals, every fit unit of a several-task set is another
    unit; without intervals the field changes nothing."""
    loto = {"training": {"kind": "leave_one_task_out"}}
    learned = {"kind": "cross_task", "scale": "learned"}
    assert keys({**loto, "interval_calibration": learned}) == keys(loto)
    within = {**loto, "intervals": [0.9], "interval_calibration": "within_task"}
    plan = resolve_study(build_config({**BASE, **within, "interval_calibration": learned}))
    assert not {u.key for u in fit_units(plan, {})} & keys(within)
    assert {u.forecast.cross_task for u in fit_units(plan, {})} == {CrossTask("learned")}
