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
import os
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any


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


def write_atomic(target: Path, data: bytes, *, durable: bool = True) -> None:
    """Write ``data`` to ``target`` atomically (see ``replace_atomically``)."""
    replace_atomically(target, lambda path: path.write_bytes(data), durable=durable)


def replace_atomically(
    target: Path, write: Callable[[Path], object], *, durable: bool = True
) -> None:
    """Let ``write`` fill a temporary file beside ``target``, then move it onto ``target``
    with ``os.replace``: a reader sees the old file or all of the new one, whenever the
    writing process is killed. ``durable`` also flushes the file to disk first (against a
    machine crash); unit files skip that, since a damaged unit file reads as missing and
    is recomputed."""
    target.parent.mkdir(parents=True, exist_ok=True)
    # a fresh name per writer (uuid), created with the user's umask like any other file
    temporary = target.parent / f".{target.name}.{uuid.uuid4().hex}.tmp"
    try:
        write(temporary)
        if durable:
            with open(temporary, "rb") as handle:
                os.fsync(handle.fileno())
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
