"""Field ``folds`` as a scikit-learn splitter: the object (Python) and its mapping (a config
file) give one config, whose ``n_folds`` is the splitter's number of splits; the config's
YAML writes the mapping and reads back the same config; the string forms are unchanged;
anything else is refused with one line naming the field and the valid forms."""

from __future__ import annotations

import pytest
from sklearn.model_selection import (
    GroupKFold,
    KFold,
    LeaveOneGroupOut,
    ShuffleSplit,
    TimeSeriesSplit,
    train_test_split,
)

import exogen
from exogen.config.folds import FoldSplitter
from exogen.config.sensitivity import build_sensitivity_config
from exogen.config.study import StudyConfig, config_yaml
from exogen.errors import ConfigError

GROUP_KFOLD = "sklearn.model_selection.GroupKFold"


def test_the_object_and_its_mapping_are_one_config_of_the_splitters_folds():
    by_object = exogen.build_config({"folds": GroupKFold(3)})
    by_mapping = exogen.build_config(
        {"folds": {"splitter": GROUP_KFOLD, "params": {"n_splits": 3}}}
    )
    assert by_object == by_mapping
    assert StudyConfig(folds=GroupKFold(3)).folds == by_object.folds
    assert by_object.folds == FoldSplitter(
        GROUP_KFOLD, {"n_splits": 3, "random_state": None, "shuffle": False}, "segment"
    )
    assert by_object.n_folds == by_object.fold_models == 3
    assert exogen.build_config({"folds": TimeSeriesSplit(4)}).n_folds == 4
    assert exogen.build_config({"folds": GroupKFold(3), "n_folds": 3}).n_folds == 3


def test_the_yaml_writes_the_mapping_and_reads_back_the_same_config(tmp_path):
    config = exogen.build_config({"folds": KFold(4, shuffle=True, random_state=7)})
    path = tmp_path / "config.yaml"
    path.write_text(config_yaml(config, exogen.RunOptions()), encoding="utf-8")
    text = path.read_text(encoding="utf-8")
    assert (
        "folds:\n  splitter: sklearn.model_selection.KFold\n  params:\n    n_splits: 4\n"
        "    random_state: 7\n    shuffle: true\n  groups: segment\nn_folds: 4\n"
    ) in text
    assert exogen.load_config(path) == config


def test_a_toml_config_names_a_splitter_by_its_mapping(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(
        f'[folds]\nsplitter = "{GROUP_KFOLD}"\nparams = {{n_splits = 2}}\n', encoding="utf-8"
    )
    assert exogen.load_config(path) == exogen.build_config({"folds": GroupKFold(2)})


@pytest.mark.parametrize("mode", ["contiguous", "shuffled", "whole"])
def test_the_string_forms_are_as_they_were(mode):
    config = exogen.build_config({"folds": mode, "n_folds": 4})
    assert config.folds == mode and config.n_folds == 4
    assert config.model_dump(mode="json")["folds"] == mode


VALID = (
    "valid: 'contiguous', 'shuffled', 'whole', a splitter of sklearn.model_selection (e.g. "
    "GroupKFold(3), KFold(4), TimeSeriesSplit(3)) or, in a config file, its mapping "
    "{splitter: sklearn.model_selection.GroupKFold, params: {n_splits: 3}}"
)


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        (
            {"folds": GroupKFold(3), "n_folds": 4},
            "field 'n_folds': 4 differs from the 3 splits of folds GroupKFold(n_splits=3, "
            "random_state=None, shuffle=False); valid: leave n_folds out (the splitter sets "
            "it) or 3",
        ),
        (
            {"folds": {"splitter": "os.system"}},
            "field 'folds': os.system is not a cross-validation splitter",
        ),
        (
            {"folds": {"splitter": "sklearn.model_selection.train_test_split"}},
            "field 'folds': sklearn.model_selection.train_test_split is not a cross-validation "
            f"splitter of sklearn.model_selection; {VALID}",
        ),
        (
            {"folds": train_test_split},
            "field 'folds': train_test_split is not a fold mode or a splitter",
        ),
        (
            {"folds": GroupKFold},
            "field 'folds': the class GroupKFold is given, not a splitter; valid: an instance, "
            "e.g. GroupKFold(3)",
        ),
        (
            {"folds": {"splitter": GROUP_KFOLD, "params": {"k": 3}}},
            "field 'folds.params': sklearn.model_selection.GroupKFold refuses {'k': 3} ("
            "GroupKFold.__init__() got an unexpected keyword argument 'k'); its parameters: "
            "n_splits, shuffle, random_state",
        ),
        (
            {"folds": {"splitter": GROUP_KFOLD, "params": {"n_splits": 1}}},
            "field 'folds.params': sklearn.model_selection.GroupKFold refuses {'n_splits': 1}",
        ),
        (
            {"folds": {"splitter": GROUP_KFOLD, "groups": "task"}},
            "field 'folds.groups': unknown grouping 'task'; valid: segment (each sample's "
            "recording and threshold block)",
        ),
        (
            {"folds": {"splitter": GROUP_KFOLD, "n_splits": 3}},
            "field 'folds': a splitter mapping holds 'splitter' (a class path) and optionally "
            "'params' and 'groups', got",
        ),
        (
            {"folds": LeaveOneGroupOut()},
            "field 'folds': LeaveOneGroupOut() cannot tell how many folds it cuts before it "
            "sees the data",
        ),
        (
            {"folds": ShuffleSplit(3)},
            "field 'folds': ShuffleSplit(n_splits=3, random_state=None, test_size=None, "
            "train_size=None) draws different folds on every run",
        ),
        (
            {"folds": KFold(3, shuffle=True, random_state=0), "preset": "forecast"},
            "field 'prediction': 'rollout' scores whole stretches of a held-out block: folds "
            "must be 'contiguous', 'whole' or a splitter that keeps the samples' order (got "
            "'KFold(n_splits=3, random_state=0, shuffle=True)')",
        ),
        ({"folds": "random"}, f"field 'folds': unknown fold mode 'random'; {VALID}"),
        ({"folds": 3}, f"field 'folds': 3 is not a fold mode or a splitter; {VALID}"),
    ],
    ids=[
        "n_folds conflicts",
        "not sklearn",
        "not a splitter",
        "a function",
        "a class",
        "unknown parameter",
        "bad parameter",
        "unknown grouping",
        "params at the top",
        "splits need the data",
        "unseeded draw",
        "shuffled rollout",
        "unknown mode",
        "a number",
    ],
)
def test_a_bad_splitter_is_refused_with_one_line_naming_the_field(raw, expected):
    with pytest.raises(ConfigError) as caught:
        exogen.build_config(raw)
    message = str(caught.value)
    assert message.startswith(f"config: {expected}") and "\n" not in message


def test_a_sensitivity_grid_refuses_a_splitter_as_its_base_folds():
    """The grid names its variants by fold mode (``contiguous-forward_delta-...``)."""
    with pytest.raises(ConfigError) as caught:
        build_sensitivity_config({"folds": GroupKFold(3)})
    assert str(caught.value) == (
        "sensitivity config: field 'folds': the grid names its variants by fold mode, and "
        "GroupKFold(n_splits=3, random_state=None, shuffle=False) has no name among them; "
        "valid for a grid's base: contiguous, shuffled, whole"
    )
