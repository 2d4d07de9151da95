"""Datasets by name: the one check of a dataset name, and building a dataset from params."""

from __future__ import annotations

import re

import pandas as pd
import pytest

from exogen.data.registry import ReadOnce
from exogen.data.synthetic import SyntheticDataset
from exogen.datasets import get_dataset, resolve_dataset
from exogen.errors import ConfigError

BUILT_IN = ("folder", "pearl-myopro-2023", "synthetic")


def test_unknown_name_names_the_field_and_every_valid_name():
    with pytest.raises(ConfigError) as raised:
        resolve_dataset("nope")
    message = str(raised.value)
    assert message.startswith("field 'dataset.name': unknown dataset 'nope'; valid: ")
    valid = message.split("valid: ")[1].split(", ")
    assert sorted(valid) == sorted(BUILT_IN)


def test_the_field_is_the_callers():
    with pytest.raises(ConfigError, match=re.escape("field 'base.dataset.name': unknown")):
        resolve_dataset("nope", field="base.dataset.name")
    with pytest.raises(ConfigError, match=re.escape("field 'dataset.name': unknown")):
        get_dataset("nope", seed=1)


def test_params_build_the_dataset():
    source = resolve_dataset("synthetic", {"participants": 2, "tasks": ["V"]})
    assert isinstance(source, SyntheticDataset)
    assert (source.participants(), source.tasks()) == ((1, 2), ("V",))
    assert resolve_dataset("synthetic").participants() == (1, 2, 3)


def test_a_parameter_the_dataset_does_not_take_names_the_dataset():
    with pytest.raises(ConfigError, match=r"dataset 'synthetic': bad parameters \{'colour'"):
        resolve_dataset("synthetic", {"colour": "red"})


def test_read_once_loads_each_task_once_and_hands_out_copies():
    source = get_dataset("synthetic", participants=1, blocks=2)
    calls = []
    original = source.load_task

    def counted(participant, task):
        calls.append((participant, task))
        return original(participant, task)

    source.load_task = counted
    shared = ReadOnce(source)
    first = shared.load_task(1, "H")
    first.loc[:, "elbow_angle"] = 0.0  # a study changing its frame
    second = shared.load_task(1, "H")
    assert calls == [(1, "H")]
    pd.testing.assert_frame_equal(second, original(1, "H"))
    assert second.attrs == first.attrs
    assert shared.provenance() == source.provenance() and shared.name == source.name
    assert shared.participants() == source.participants()
