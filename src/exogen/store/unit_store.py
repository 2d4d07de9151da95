"""Finished work units on disk, one JSON file each, keyed by what decides their numbers.

A unit's key is a hash of everything that determines its results (see
``exogen.evaluation.units``), never of the output directory, so several studies (or
the variants of a sensitivity analysis) can share one store and nothing is computed
twice. Each file is written to a temporary name and moved into place with ``os.replace``,
which is atomic: a study killed at any moment leaves only complete unit files (and
perhaps a stray ``*.tmp`` file that is ignored), and a rerun skips what is there.

The key also covers the code that computes the numbers (``exogen.store.identity``).
So that a rerun after an upgrade can say why it recomputes, the store keeps per unit an
index entry under its *identity* (the hash of its description without the code):
``by-identity/<identity[:2]>/<identity>.json``, one small atomic file per unit, so two
writers never share a file and a lookup is one read however large the store.

Every unit file carries the schema version it was written with and a checksum of its own
content (``checksum``), and ``load`` verifies both and the record's shape
(``exogen.store.shape``): a file that fails (damaged, edited, written by a
buggy or older writer) reads as missing, so the study recomputes the unit, and the store
keeps the file's path and the reason in ``rejected``. Writes take a lock on the store
(``<dir>/.exogen.lock``), so that two studies sharing a store never both write a unit:
the second finds the first one's valid file, keeps it and counts the unit as computed
twice (``computed_twice``): by another study, or by the same one (each writer logs the
units it wrote), which happens when a dask worker dies with the results it held and the
cluster computes them again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
from filelock import FileLock, Timeout

from exogen.atomic import write_atomic
from exogen.errors import ConfigError, ExogenError
from exogen.store.shape import shape_problem

#: the description's entry that names the code and library versions
CODE = "code"
#: the layout of a unit file; a file of another version is recomputed
SCHEMA = 1
#: a unit file's fields that describe the file, not the unit (``load`` drops them)
FILE_FIELDS = ("checksum", "schema")
#: seconds a unit write waits for another writer of the store (one write takes ms)
WRITE_LOCK_TIMEOUT = 60.0


class Rejected(NamedTuple):
    """A unit file that ``load`` or ``verify`` refused, and why."""

    path: Path
    reason: str


#: the types ``canonical`` returns as they are
_PLAIN = (bool, int, float, str, type(None))


def canonical(value: Any, where: str = "value") -> Any:
    """``value`` as plain JSON types that describe it exactly: sorted mappings (and
    dataclasses as the mapping of their fields), tuples as lists, numpy values as Python
    numbers (exact), objects with ``get_params``
    (scikit-learn estimators and kernels) as their class and parameters, module-level
    functions and classes by qualified name. Anything else (a lambda, a local function, an
    arbitrary object) is a ``ConfigError`` naming ``where``: its ``repr`` could round
    numbers or hold a memory address, and a unit key built on it would be wrong.

    A study describes thousands of units that share their parts (the data a training set
    reads, the forecast of an algorithm at a horizon), so the walk is kept lean: the
    place in ``where`` is spelled out only for an error, and a frozen dataclass is
    described once per object (``_frozen_canonical``)."""
    return _canonical(value, (where,))


def _canonical(value: Any, path: tuple[Any, ...]) -> Any:
    kind = type(value)
    if kind in _PLAIN:
        return value
    if kind is dict or isinstance(value, Mapping):
        return {
            str(k): _canonical(v, (*path, k))
            for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))
        }
    if kind is tuple or kind is list:
        return [_canonical(v, (*path, i)) for i, v in enumerate(value)]
    if isinstance(value, _PLAIN):  # subclasses (numpy's float64 is a float)
        return value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _frozen_canonical(value, path)
    return _other(value, path)


#: frozen dataclass -> (the object, its description, the description's JSON text); the
#: object is held, so that its id is not reused while the entry lives
_FROZEN: dict[int, tuple[Any, Any, str]] = {}
_FROZEN_LIMIT = 4096


def _frozen_canonical(value: Any, path: tuple[Any, ...]) -> Any:
    """The description of a dataclass instance, once per frozen instance (its fields
    cannot be rebound; the ones exogen describes hold no mutable value that changes)."""
    return _described_dataclass(value, path)[0]


def _described_dataclass(value: Any, path: tuple[Any, ...]) -> tuple[Any, str]:
    frozen = type(value).__dataclass_params__.frozen
    known = _FROZEN.get(id(value)) if frozen else None
    if known is not None and known[0] is value:
        return known[1], known[2]
    fields = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    described = _canonical(fields, path)
    text = canonical_text(described)
    if frozen:
        if len(_FROZEN) >= _FROZEN_LIMIT:
            _FROZEN.clear()
        _FROZEN[id(value)] = (value, described, text)
    return described, text


def described(value: Any, where: str = "value") -> tuple[Any, str]:
    """``canonical(value)`` and its JSON text (``canonical_text``), each computed once
    per frozen dataclass instance."""
    plain = _plain_key(value)
    if plain is not None:
        known = _PLAIN_DESCRIBED.get(plain)
        if known is None:
            found = _canonical(value, (where,))
            known = _PLAIN_DESCRIBED[plain] = (found, canonical_text(found))
            if len(_PLAIN_DESCRIBED) > _FROZEN_LIMIT:
                _PLAIN_DESCRIBED.clear()
        return known
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _described_dataclass(value, (where,))
    if type(value) is MappingProxyType:
        return _described_read_only(value, where)
    found = _canonical(value, (where,))
    return found, canonical_text(found)


#: read-only mapping -> (the mapping, its description, its text), as for dataclasses
_READ_ONLY: dict[int, tuple[Any, Any, str]] = {}


def _described_read_only(value: MappingProxyType, where: str) -> tuple[Any, str]:
    """A read-only mapping (the parameters a study resolved once for every unit of an
    algorithm, ``MappingProxyType`` over a dict of its own) described once per object."""
    known = _READ_ONLY.get(id(value))
    if known is not None and known[0] is value:
        return known[1], known[2]
    found = _canonical(value, (where,))
    if len(_READ_ONLY) >= _FROZEN_LIMIT:
        _READ_ONLY.clear()
    _READ_ONLY[id(value)] = (value, found, canonical_text(found))
    return found, _READ_ONLY[id(value)][2]


#: (type, repr) of a plain value -> its description and text (``described``)
_PLAIN_DESCRIBED: dict[tuple[type, str], tuple[Any, str]] = {}


def _plain_key(value: Any) -> tuple[type, str] | None:
    """A key that tells plain values apart exactly (``repr`` of ints, strings, bools,
    None and tuples of them, with the type: 1, 1.0 and True differ), or None for any
    other value (whose ``repr`` need not be exact)."""
    if type(value) in (int, str, bool, type(None)):
        return type(value), repr(value)
    if type(value) is tuple and all(
        type(v) in (int, str, bool) or (type(v) is tuple and _plain_key(v)) for v in value
    ):
        return tuple, repr(value)
    return None


_encode_text = json.encoder.encode_basestring_ascii


def canonical_text(value: Any) -> str:
    """The JSON text a unit key hashes, of a canonical value: sorted keys, no spaces,
    exactly ``json.dumps(value, sort_keys=True, separators=(",", ":"))`` (strings,
    integers, lists and mappings are written here, at a fraction of ``json.dumps``'s cost
    per call; floats by ``json.dumps`` itself)."""
    kind = type(value)
    if kind is str:
        return _encode_text(value)
    if kind is bool:
        return "true" if value else "false"
    if kind is int:
        return int.__repr__(value)
    if value is None:
        return "null"
    if kind is list:
        return "[" + ",".join([canonical_text(v) for v in value]) + "]"
    if kind is dict:
        items = [_encode_text(k) + ":" + canonical_text(value[k]) for k in sorted(value)]
        return "{" + ",".join(items) + "}"
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def key_of_parts(parts: Mapping[str, str]) -> str:
    """``key_of_canonical`` of a description given as the JSON text of each of its
    entries: the same text, so the same key, without encoding the parts again."""
    body = ",".join([_encode_text(name) + ":" + parts[name] for name in sorted(parts)])
    return hashlib.sha256(("{" + body + "}").encode("utf-8")).hexdigest()


def _other(value: Any, path: tuple[Any, ...]) -> Any:
    """numpy values, functions and classes, estimators; else the error."""
    where = _spelled(path)
    if isinstance(value, np.ndarray | np.generic):
        return _canonical(value.tolist(), path)
    if isinstance(value, type) or inspect.isroutine(value) or isinstance(value, np.ufunc):
        return {"callable": _qualified_name(value, where)}
    if callable(getattr(value, "get_params", None)):
        return {
            "class": _qualified_name(type(value), where),
            "params": _canonical(value.get_params(deep=False), path),
        }
    raise ConfigError(
        f"field {where!r}: {_short(value)} cannot be described exactly in a unit key (no "
        "get_params, not a module-level function or class); use numbers, strings, lists, "
        "scikit-learn estimators or kernels, or a module-level function"
    )


def _spelled(path: tuple[Any, ...]) -> str:
    """``where.key[0]``: the place of a value, as the errors name it."""
    text = str(path[0])
    for part in path[1:]:
        text += f"[{part}]" if isinstance(part, int) else f".{part}"
    return text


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
    return key_of_canonical(canonical(description))


def key_of_canonical(description: Mapping[str, Any]) -> str:
    """``unit_key`` of a description that is canonical already."""
    return hashlib.sha256(canonical_text(description).encode("utf-8")).hexdigest()


def identity_key(description: Mapping[str, Any]) -> str:
    """The key of a unit's description without its code entry: the same for a unit
    before and after an upgrade of exogen or a library."""
    return unit_key({name: value for name, value in description.items() if name != CODE})


#: the folders of a store's per-writer logs: the units found already stored when
#: saved, and the units each writer stored
TWICE, WRITTEN = ".twice", ".written"


class Twice(NamedTuple):
    """Units a writer computed that were already stored when it saved them: by another
    study sharing the store, or by itself (a lost dask worker's results computed again)."""

    by_others: int
    by_itself: int


class UnitStore:
    """A directory of finished units, ``<dir>/<key[:2]>/<key>.json``, and their identity
    index, ``<dir>/by-identity/<identity[:2]>/<identity>.json``.

    ``writer`` names one study's run (any unique text): the units it computed that
    another study had stored meanwhile are counted under it (``computed_twice``)."""

    def __init__(self, directory: str | Path, writer: str | None = None) -> None:
        self.directory = Path(directory)
        self.writer = writer
        #: the unit files ``load`` refused in this process, in order
        self.rejected: list[Rejected] = []

    def path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def identity_path(self, identity: str) -> Path:
        return self.directory / "by-identity" / identity[:2] / f"{identity}.json"

    @property
    def lock_path(self) -> Path:
        return self.directory / ".exogen.lock"

    def load(self, key: str) -> dict[str, Any] | None:
        """The stored record of ``key`` (without its file fields), or ``None`` if there is
        none or it fails verification (then its path and the reason join ``rejected``)."""
        path = self.path(key)
        record, reason = _verified(path, key)
        if reason is not None:
            self.rejected.append(Rejected(path, reason))
        return record

    def verify(self) -> list[Rejected]:
        """Every unit file of the store that ``load`` would refuse."""
        if not self.directory.is_dir():
            return []
        bad = []
        for path in sorted(self.directory.glob("*/*.json")):
            _, reason = _verified(path, path.stem)
            if reason is not None:
                bad.append(Rejected(path, reason))
        return bad

    def save(self, record: Mapping[str, Any]) -> Path:
        """Write ``record`` (which carries its ``key``) atomically with its schema version
        and checksum, then its identity entry if it has a description; return the
        record's path. A valid file already there (another study computed the same unit
        meanwhile: the same numbers) is kept, and counted for ``writer``."""
        target = self.path(record["key"])
        body = {**canonical(record), "schema": SCHEMA}
        body["checksum"] = checksum(body)
        with self._write_lock():
            if target.is_file() and _verified(target, record["key"])[1] is None:
                self._count_twice(record["key"])
                return target
            write_atomic(target, json.dumps(body, indent=1).encode("utf-8"), durable=False)
            self._log_key(WRITTEN, record["key"])
            description = record.get("description")
            if isinstance(description, Mapping) and CODE in description:
                entry = {"key": record["key"], CODE: canonical(description[CODE])}
                entry_path = self.identity_path(identity_key(description))
                write_atomic(entry_path, json.dumps(entry).encode("utf-8"), durable=False)
        return target

    @contextmanager
    def _write_lock(self) -> Iterator[None]:
        """Held while one unit and its index entry are written (milliseconds)."""
        self.directory.mkdir(parents=True, exist_ok=True)
        lock = FileLock(self.lock_path, timeout=WRITE_LOCK_TIMEOUT)
        try:
            lock.acquire()
        except Timeout:
            raise ExogenError(
                f"unit store {self.directory}: another process has held the write lock "
                f"{self.lock_path} for over {WRITE_LOCK_TIMEOUT:.0f} s; is a study stuck?"
            ) from None
        try:
            yield
        finally:
            lock.release()

    def _count_twice(self, key: str) -> None:
        self._log_key(TWICE, key)

    def _log_key(self, log: str, key: str) -> None:
        """Add ``key`` to the writer's ``log`` (``TWICE``: found already stored;
        ``WRITTEN``: stored by this writer)."""
        if self.writer is not None:
            path = self._log(log)
            path.parent.mkdir(exist_ok=True)
            with open(path, "a", encoding="utf-8") as handle:
                handle.write(key + "\n")

    def _log(self, log: str) -> Path:
        return self.directory / log / f"{self.writer}.txt"

    def computed_twice(self) -> Twice:
        """How many units ``writer`` computed that were stored meanwhile, by another
        study or by this writer itself (read once: the logs are removed from the store)."""
        if self.writer is None:
            return Twice(0, 0)
        twice, written = (self._log(log) for log in (TWICE, WRITTEN))
        keys = twice.read_text(encoding="utf-8").split() if twice.is_file() else []
        own = set(written.read_text(encoding="utf-8").split()) if written.is_file() else set()
        twice.unlink(missing_ok=True)
        written.unlink(missing_ok=True)
        again = sum(key in own for key in keys)
        return Twice(by_others=len(keys) - again, by_itself=again)

    def previous_code(self, key: str, description: Mapping[str, Any]) -> dict[str, Any] | None:
        """The code entry of the last unit stored with the identity of ``description``
        under another key than ``key`` (computed by other code or libraries), or ``None``."""
        entry = _read(self.identity_path(identity_key(description)))
        if not isinstance(entry, dict) or entry.get("key") == key:
            return None
        return entry.get(CODE)

    def finished(self) -> set[str]:
        """Every key with a file in the store."""
        if not self.directory.is_dir():
            return set()
        return {path.stem for path in self.directory.glob("*/*.json")}


def checksum(body: Mapping[str, Any]) -> str:
    """The sha256 of the canonical JSON of a unit file's content without its checksum.

    ``body`` holds plain JSON values already (``canonical`` of a record, or a unit file
    as ``json.loads`` read it, which ``canonical`` would return unchanged), so it is not
    walked again: a rerun verifies thousands of unit files."""
    content = {name: value for name, value in body.items() if name != "checksum"}
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _verified(path: Path, key: str) -> tuple[dict[str, Any] | None, str | None]:
    """The record of a unit file without its file fields, or ``None`` and why it was
    refused (no reason for a file that is simply not there)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None, None
    except (OSError, UnicodeDecodeError) as exc:
        return None, f"unreadable ({exc})"
    try:
        body = json.loads(text)
    except json.JSONDecodeError as exc:
        return None, f"not valid JSON ({exc.msg}, line {exc.lineno})"
    reason = _file_problem(body, key)
    if reason is None:
        reason = shape_problem(body)
    if reason is not None:
        return None, reason
    return {name: value for name, value in body.items() if name not in FILE_FIELDS}, None


def _file_problem(body: Any, key: str) -> str | None:
    """Faults of a unit file as a file: not an object, another schema, a checksum that
    does not hold, another unit's key."""
    if not isinstance(body, dict):
        return f"not a JSON object (a {type(body).__name__})"
    if body.get("schema") != SCHEMA:
        return f"schema version {body.get('schema')!r}, expected {SCHEMA}"
    if body.get("checksum") != checksum(body):
        return "checksum does not match the content (changed after it was written)"
    if body.get("key") != key:
        return f"holds key {body.get('key')!r}, not its file name's"
    return None


def _read(path: Path) -> Any:
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (FileNotFoundError, json.JSONDecodeError):
        return None
