"""Datasets by name: the one check of a dataset name, and building a dataset from params."""

from __future__ import annotations

import re

import pytest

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
