"""Training-set kinds as strategies: a kind a user registers runs end to end, the built-in
kinds yield the sets their rule says (by hand), and a config written before the kinds
existed (every kind's field at its default) still reads."""

from __future__ import annotations

from typing import Literal

import pytest

from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.experiments.study import run_study
from exogen.training.kind import StudyScope, TrainingKind
from exogen.training.registry import (
    register_training_kind,
    training_kinds,
    unregister_training_kind,
)
from exogen.training.sets import TrainingSet


class FirstAndLast(TrainingKind):
    """A toy kind: the participant's first and last task, pooled."""

    kind: Literal["first_and_last"] = "first_and_last"

    def training_sets(self, participant, study):
        first, last = study.tasks[0], study.tasks[-1]
        return [TrainingSet(participant, ((participant, first), (participant, last)))]


@pytest.fixture
def toy_kind():
    register_training_kind("first_and_last", FirstAndLast)
    yield FirstAndLast
    unregister_training_kind("first_and_last")


def test_a_kind_registered_in_a_test_runs_a_study_end_to_end(toy_kind, tmp_path):
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
        "selection": {"kind": "subsample", "n": 120},
        "tasks": ["H", "V", "E"],
        "algorithms": ["ridge"],
        "n_folds": 2,
        "training": {"kind": "first_and_last"},
        "n_jobs": 1,
        "out": tmp_path / "out",
    }
    config = build_config(raw)
    assert isinstance(config.training, toy_kind)
    results = run_study(config, build_run_options(raw)).results
    scored = results[results["metric"] == "r2"]
    assert set(scored["train_tasks"]) == {"H+E"}
    # the members are scored on their held-out folds, V (never trained on) whole
    assert set(scored["test_task"]) == {"H", "V", "E"}
    assert set(scored.loc[scored["test_task"] == "V", "fold"]) == {0, 1}


def test_an_unregistered_kind_is_refused_with_the_valid_names():
    with pytest.raises(
        ConfigError, match=r"'first_and_last' is not a training kind; valid: single"
    ):
        build_config({"training": {"kind": "first_and_last"}})


def test_a_builtin_name_cannot_be_taken():
    class Fake(TrainingKind):
        kind: Literal["single"] = "single"

    with pytest.raises(ConfigError, match="training kind name 'single' is a built-in training"):
        register_training_kind("single", Fake)
    assert training_kinds()["single"].__name__ == "Single"


def test_the_builtin_kinds_are_the_documented_five():
    assert list(training_kinds()) == [
        "single",
        "subsets",
        "leave_one_task_out",
        "cross_participant",
        "few_shot",
    ]


@pytest.mark.parametrize(
    ("training", "expected"),
    [
        ({"kind": "single"}, [["A"], ["B"], ["C"]]),
        ({"kind": "subsets", "sizes": [2]}, [["A", "B"], ["A", "C"], ["B", "C"]]),
        ({"kind": "leave_one_task_out"}, [["A", "B"], ["A", "C"], ["B", "C"]]),
    ],
)
def test_each_kind_yields_the_sets_of_its_rule(training, expected):
    kind = build_config({"training": training}).training
    sets = kind.training_sets(1, StudyScope((1, 2), ("A", "B", "C")))
    assert [list(s.tasks) for s in sets] == expected
    assert all(s.participants == (1,) for s in sets)


def test_few_shot_adds_each_other_task_per_shot_count():
    kind = build_config({"training": {"kind": "few_shot", "shots": [0, 10]}}).training
    sets = kind.training_sets(1, StudyScope((1,), ("A", "B", "C")))
    shots = [(s.tasks, s.destination, s.shots) for s in sets if s.shots]
    assert shots == [
        (("A",), "B", 10),
        (("A",), "C", 10),
        (("B",), "A", 10),
        (("B",), "C", 10),
        (("C",), "A", 10),
        (("C",), "B", 10),
    ]


def test_cross_participant_trains_on_the_others_and_the_own_tasks():
    training = {"kind": "cross_participant", "tasks": "all", "own_tasks": ["B"]}
    (only,) = build_config({"training": training}).training.training_sets(
        2, StudyScope((1, 2, 3), ("A", "B"))
    )
    assert only.members == ((1, "A"), (3, "A"), (1, "B"), (2, "B"), (3, "B"))


def test_a_config_written_before_the_kinds_still_reads():
    """Earlier versions wrote every field of the one training model back to config.yaml."""
    legacy = {
        "kind": "leave_one_task_out",
        "sizes": [1, 2, 3, 4, 5],
        "tasks": "same",
        "own_tasks": [],
        "shots": None,
        "adapt": ["lwpr"],
        "target": 50.0,
    }
    config = build_config({"training": legacy})
    assert config.training == build_config({"training": {"kind": "leave_one_task_out"}}).training
    assert config.model_dump(mode="json")["training"] == {"kind": "leave_one_task_out"}


def test_a_field_of_another_kind_names_the_kinds_fields():
    with pytest.raises(ConfigError, match=r"field 'training.sizes' is not read by kind 'few_shot'"):
        build_config({"training": {"kind": "few_shot", "sizes": [2]}})
    with pytest.raises(ConfigError, match=r"field 'training.sise' is not a config field; valid:"):
        build_config({"training": {"kind": "subsets", "sise": [2]}})
