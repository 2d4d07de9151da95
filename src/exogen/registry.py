"""Entries by name, the built-in ones and a user's in one place: the one pattern of the
model, dataset and training-kind registries.

Each registry is a ``Registry`` in its own layer (``exogen.models.registry.REGISTRY``,
``exogen.datasets.REGISTRY``, ``exogen.training.registry.REGISTRY``) over that layer's table
of built-in entries, and each has its ``register_*`` and ``unregister_*`` function, public as
``exogen.register_model``, ``exogen.register_dataset`` and ``exogen.register_training_kind``.
A user's entry lives in the process that registered it; a user's name that is a built-in
entry's is refused, so that a config naming a built-in always gets the built-in.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import TypeVar

from exogen.errors import ConfigError

T = TypeVar("T")


class Registry(Mapping[str, T]):
    """The built-in entries (a table that is never changed) and a user's, by name: the
    built-in ones first, in their table's order, then the user's in the order registered.

    ``what`` names an entry in errors (``"model"``, ``"dataset"``, ``"training kind"``)."""

    def __init__(self, what: str, builtin: Mapping[str, T]) -> None:
        self.what = what
        self.builtin = builtin
        self._own: dict[str, T] = {}

    def __getitem__(self, name: str) -> T:
        return self.builtin[name] if name in self.builtin else self._own[name]

    def __iter__(self) -> Iterator[str]:
        return iter((*self.builtin, *self._own))

    def __len__(self) -> int:
        return len(self.builtin) + len(self._own)

    def own(self) -> dict[str, T]:
        """The user's entries, by name."""
        return dict(self._own)

    def check_new(self, name: str) -> None:
        """A ``ConfigError`` naming ``name`` if it is empty or a built-in entry's."""
        if not isinstance(name, str) or not name:
            raise ConfigError(f"{self.what} name {name!r}: a name is a non-empty string")
        if name in self.builtin:
            raise ConfigError(
                f"{self.what} name {name!r} is a built-in {self.what}'s; choose another "
                f"(built-in: {', '.join(self.builtin)})"
            )

    def register(self, name: str, entry: T) -> T:
        """Add the user's ``entry`` under ``name`` (replacing the user's earlier entry of
        that name); a built-in name is refused (``check_new``)."""
        self.check_new(name)
        self._own[name] = entry
        return entry

    def unregister(self, name: str) -> None:
        """Remove the user's entry ``name`` (a built-in one stays; an unknown name is
        ignored)."""
        self._own.pop(name, None)
