"""Finished work units on disk, one JSON file each, keyed by what decides their numbers.

A unit's key is a hash of everything that determines its results (see
``exogen.evaluation.units``), never of the output directory, so several studies (or
the variants of a sensitivity analysis) can share one store and nothing is computed
twice. Each file is written to a temporary name and moved into place with ``os.replace``,
which is atomic: a study killed at any moment leaves only complete unit files (and
perhaps a stray ``*.tmp`` file that is ignored), and a rerun skips what is there.

The key also covers the code that computes the numbers (``exogen.evaluation.identity``).
So that a rerun after an upgrade can say why it recomputes, the store keeps per unit an
index entry under its *identity* (the hash of its description without the code):
``by-identity/<identity[:2]>/<identity>.json``, one small atomic file per unit, so two
writers never share a file and a lookup is one read however large the store.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from exogen.atomic import write_atomic
from exogen.errors import ConfigError

#: the description's entry that names the code and library versions
CODE = "code"


def canonical(value: Any, where: str = "value") -> Any:
    """``value`` as plain JSON types that describe it exactly: sorted mappings, tuples
    as lists, numpy values as Python numbers (exact), objects with ``get_params``
    (scikit-learn estimators and kernels) as their class and parameters, module-level
    functions and classes by qualified name. Anything else (a lambda, a local function, an
    arbitrary object) is a ``ConfigError`` naming ``where``: its ``repr`` could round
    numbers or hold a memory address, and a unit key built on it would be wrong."""
    if isinstance(value, Mapping):
        return {
            str(k): canonical(v, f"{where}.{k}")
            for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))
        }
    if isinstance(value, list | tuple):
        return [canonical(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    if isinstance(value, np.ndarray | np.generic):
        return canonical(value.tolist(), where)
    if isinstance(value, type) or inspect.isroutine(value) or isinstance(value, np.ufunc):
        return {"callable": _qualified_name(value, where)}
    if callable(getattr(value, "get_params", None)):
        return {
            "class": _qualified_name(type(value), where),
            "params": canonical(value.get_params(deep=False), where),
        }
    raise ConfigError(
        f"field {where!r}: {_short(value)} cannot be described exactly in a unit key (no "
        "get_params, not a module-level function or class); use numbers, strings, lists, "
        "scikit-learn estimators or kernels, or a module-level function"
    )


def _qualified_name(value: Any, where: str) -> str:
    """``module.qualname`` of a function or class that can be found again by that name."""
    module = getattr(value, "__module__", None)
    qualname = getattr(value, "__qualname__", None) or getattr(value, "__name__", None)
    if module and qualname and "<" not in qualname and _resolves(value, module, qualname):
        return f"{module}.{qualname}"
    raise ConfigError(
        f"field {where!r}: {_short(value)} has no importable name (a lambda, a local "
        "function or a bound method), so a unit key cannot name it; define it at module "
        "level and pass that function"
    )


def _resolves(value: Any, module: str, qualname: str) -> bool:
    """Whether ``module.qualname`` is ``value`` (a bound method or a shadowed name is not)."""
    found: Any = sys.modules.get(module)
    for part in qualname.split("."):
        found = getattr(found, part, None)
    return found is value


def _short(value: Any) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 80 else text[:77] + "..."


def unit_key(description: Mapping[str, Any]) -> str:
    """The sha256 of a unit's canonical description."""
    text = json.dumps(canonical(description), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def identity_key(description: Mapping[str, Any]) -> str:
    """The key of a unit's description without its code entry: the same for a unit
    before and after an upgrade of exogen or a library."""
    return unit_key({name: value for name, value in description.items() if name != CODE})


class UnitStore:
    """A directory of finished units, ``<dir>/<key[:2]>/<key>.json``, and their identity
    index, ``<dir>/by-identity/<identity[:2]>/<identity>.json``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def identity_path(self, identity: str) -> Path:
        return self.directory / "by-identity" / identity[:2] / f"{identity}.json"

    def load(self, key: str) -> dict[str, Any] | None:
        """The stored record of ``key``, or ``None`` if it is not (completely) there."""
        record = _read(self.path(key))
        return record if record is not None and record.get("key") == key else None

    def save(self, record: Mapping[str, Any]) -> Path:
        """Write ``record`` (which carries its ``key``) atomically, then its identity
        entry if it has a description; return the record's path."""
        target = self.path(record["key"])
        data = json.dumps(canonical(record), indent=1).encode("utf-8")
        write_atomic(target, data, durable=False)
        description = record.get("description")
        if isinstance(description, Mapping) and CODE in description:
            entry = {"key": record["key"], CODE: canonical(description[CODE])}
            entry_path = self.identity_path(identity_key(description))
            write_atomic(entry_path, json.dumps(entry).encode("utf-8"), durable=False)
        return target

    def previous_code(self, key: str, description: Mapping[str, Any]) -> dict[str, Any] | None:
        """The code entry of the last unit stored with the identity of ``description``
        under another key than ``key`` (computed by other code or libraries), or ``None``."""
        entry = _read(self.identity_path(identity_key(description)))
        if entry is None or entry.get("key") == key:
            return None
        return entry.get(CODE)

    def finished(self) -> set[str]:
        """Every key with a file in the store."""
        if not self.directory.is_dir():
            return set()
        return {path.stem for path in self.directory.glob("*/*.json")}


def _read(path: Path) -> dict[str, Any] | None:
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (FileNotFoundError, json.JSONDecodeError):
        return None
