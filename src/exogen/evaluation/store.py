"""Finished work units on disk, one JSON file each, keyed by what decides their numbers.

A unit's key is a hash of everything that determines its results (see
``exogen.evaluation.protocol``), never of the output directory, so several studies (or
the variants of a sensitivity analysis) can share one store and nothing is computed
twice. Each file is written to a temporary name and moved into place with ``os.replace``,
which is atomic: a study killed at any moment leaves only complete unit files (and
perhaps a stray ``*.tmp`` file that is ignored), and a rerun skips what is there.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.atomic import write_atomic


def canonical(value: Any) -> Any:
    """``value`` as plain JSON types with a stable form (tuples as lists, sorted keys,
    other objects by their ``repr``: scikit-learn kernels and estimators print their
    parameters)."""
    if isinstance(value, Mapping):
        return {str(k): canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    if isinstance(value, bool | int | str) or value is None:
        return value
    if isinstance(value, float):
        return value
    if hasattr(value, "item") and callable(value.item):  # numpy scalars
        return canonical(value.item())
    return repr(value)


def unit_key(description: Mapping[str, Any]) -> str:
    """The sha256 of a unit's canonical description."""
    text = json.dumps(canonical(description), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class UnitStore:
    """A directory of finished units, ``<dir>/<key[:2]>/<key>.json``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def load(self, key: str) -> dict[str, Any] | None:
        """The stored record of ``key``, or ``None`` if it is not (completely) there."""
        try:
            with open(self.path(key), encoding="utf-8") as handle:
                record = json.load(handle)
        except (FileNotFoundError, json.JSONDecodeError):
            return None
        return record if record.get("key") == key else None

    def save(self, record: Mapping[str, Any]) -> Path:
        """Write ``record`` (which carries its ``key``) atomically; return its path."""
        target = self.path(record["key"])
        target.parent.mkdir(parents=True, exist_ok=True)
        data = json.dumps(canonical(record), indent=1).encode("utf-8")
        write_atomic(target, data, durable=False)
        return target

    def finished(self) -> set[str]:
        """Every key with a file in the store."""
        if not self.directory.is_dir():
            return set()
        return {path.stem for path in self.directory.glob("*/*.json")}
