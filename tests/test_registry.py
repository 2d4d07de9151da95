"""One way to register: models, datasets and training kinds share ``exogen.registry``'s
pattern (built-in and user entries in one registry, a built-in name refused in one line),
each public at the package root with numpydoc Parameters and Examples."""

from __future__ import annotations

import inspect
from typing import Literal

import pytest
from sklearn.linear_model import Lasso

import exogen
from exogen import datasets
from exogen.data.synthetic import SyntheticDataset
from exogen.errors import ConfigError
from exogen.models import registry as models
from exogen.registry import Registry
from exogen.training import registry as training
from exogen.training.kind import TrainingKind


class Sole(TrainingKind):
    """A toy kind, named like a built-in one below."""

    kind: Literal["single"] = "single"


#: (registration, unregistration, the layer's registry, a built-in name, an entry)
REGISTRATIONS = [
    ("register_model", "unregister_model", models.REGISTRY, "knn", Lasso),
    ("register_dataset", "unregister_dataset", datasets.REGISTRY, "synthetic", SyntheticDataset),
    ("register_training_kind", "unregister_training_kind", training.REGISTRY, "single", Sole),
]
IDS = [r[0] for r in REGISTRATIONS]


@pytest.mark.parametrize(
    ("register", "unregister", "registry", "builtin", "entry"), REGISTRATIONS, ids=IDS
)
def test_every_registration_is_at_the_root_with_parameters_and_examples(
    register, unregister, registry, builtin, entry
):
    for name in (register, unregister):
        doc = inspect.getdoc(getattr(exogen, name)) or ""
        assert "Parameters\n----------\nname : str" in doc and "Examples\n--------\n" in doc
    assert isinstance(registry, Registry)
    assert builtin in registry.builtin and not registry.own()


@pytest.mark.parametrize(
    ("register", "unregister", "registry", "builtin", "entry"), REGISTRATIONS, ids=IDS
)
def test_a_built_in_name_is_refused_in_one_line_naming_it(
    register, unregister, registry, builtin, entry
):
    before = registry[builtin]
    with pytest.raises(ConfigError) as raised:
        getattr(exogen, register)(builtin, entry)
    message = str(raised.value)
    assert "\n" not in message
    assert message.startswith(f"{registry.what} name {builtin!r} is a built-in {registry.what}'s")
    assert registry[builtin] is before and not registry.own()
    getattr(exogen, unregister)(builtin)  # a built-in entry cannot be removed
    assert registry[builtin] is before


def test_the_built_in_entries_come_first_then_the_users_in_their_order():
    table = Registry("thing", {"b": 1, "a": 2})
    table.register("z", 3)
    table.register("c", 4)
    assert list(table) == ["b", "a", "z", "c"] and len(table) == 4
    assert table.register("z", 5) == 5  # one's own entry is replaced, keeping its place
    assert dict(table) == {"b": 1, "a": 2, "z": 5, "c": 4}
    assert table.own() == {"z": 5, "c": 4}
    table.unregister("z")
    table.unregister("never")
    assert list(table) == ["b", "a", "c"]


@pytest.mark.parametrize("name", ["", None])
def test_a_name_must_be_a_non_empty_string(name):
    with pytest.raises(ConfigError, match=r"thing name .*: a name is a non-empty string"):
        Registry("thing", {}).register(name, 1)


def test_a_registered_dataset_is_found_by_a_config_and_then_forgotten():
    def two_blocks(seed: int = 0) -> SyntheticDataset:
        return SyntheticDataset(participants=1, blocks=2, seed=seed)

    assert exogen.register_dataset("two_blocks", two_blocks) is two_blocks
    try:
        source = datasets.resolve_dataset("two_blocks", {"seed": 4})
        assert (source.participants(), source.seed) == ((1,), 4)
        assert exogen.dataset_names()[-1] == "two_blocks"
    finally:
        exogen.unregister_dataset("two_blocks")
    with pytest.raises(ConfigError, match="unknown dataset 'two_blocks'"):
        datasets.resolve_dataset("two_blocks")


def test_a_dataset_factory_must_be_callable():
    with pytest.raises(ConfigError, match="dataset 'mine': the factory 3 is not callable"):
        exogen.register_dataset("mine", 3)


def test_a_kind_is_registered_under_the_name_its_config_gives():
    class Other(TrainingKind):
        kind: Literal["other"] = "other"

    with pytest.raises(ConfigError, match=r"field 'kind' defaults to 'other'; give it Literal"):
        exogen.register_training_kind("another", Other)
    with pytest.raises(ConfigError, match="is not a TrainingKind subclass"):
        exogen.register_training_kind("other", SyntheticDataset)
    assert "other" not in training.training_kinds()
