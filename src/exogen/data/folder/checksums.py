"""The sha256 of each file a folder dataset reads, computed once and cached.

The cache is one JSON file, ``folder-checksums.json`` in exogen's cache directory
(``EXOGEN_CACHE_DIR``, else the per-user cache, e.g. ``~/.cache/exogen``), never in the
user's data folder. An entry is used only while the file's resolved path, size and
modification time (nanoseconds) are those it was hashed at, so an edited file is hashed
again. Writers merge under a file lock and replace the file atomically, so concurrent
studies neither lose entries nor read half a file; an unwritable cache only costs the
hashing again. A damaged cache (not JSON, an entry malformed) is rebuilt, and so is an
entry that is current but whose checksum the bytes read later contradict (the cache
edited, or the file edited and its modification time put back: ``rebuild_entry``), each
named in a warning.
"""

from __future__ import annotations

import json
import logging
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeGuard

from filelock import FileLock, Timeout

from exogen.atomic import write_atomic
from exogen.data.pearl import CACHE_DIR_ENV, sha256_of
from exogen.errors import DataError

CACHE_FILE = "folder-checksums.json"
LOCK_TIMEOUT = 30.0
_SHA256 = re.compile(r"[0-9a-f]{64}")
_log = logging.getLogger(__name__)


def checksum_cache_path() -> Path:
    """Where the cache lives (see the module docstring)."""
    override = os.environ.get(CACHE_DIR_ENV)
    if override:
        return Path(override) / CACHE_FILE
    import pooch

    return Path(pooch.os_cache("exogen")) / CACHE_FILE


def file_checksums(paths: Sequence[Path]) -> dict[Path, str]:
    """``path -> sha256`` of every file, from the cache where its entry is current."""
    return cached_checksums(paths)[0]


def cached_checksums(paths: Sequence[Path]) -> tuple[dict[Path, str], set[Path]]:
    """``file_checksums``, and the paths whose checksum came from the cache (not hashed
    now): what ``rebuild_entry`` heals when the bytes read later disagree."""
    cache_path = checksum_cache_path()
    cached = _read(cache_path)
    checksums: dict[Path, str] = {}
    from_cache: set[Path] = set()
    fresh: dict[str, dict[str, object]] = {}
    for path in paths:
        key, size, mtime_ns = _identity(path)
        entry = cached.get(key)
        if _well_formed(entry) and (entry["size"], entry["mtime_ns"]) == (size, mtime_ns):
            checksums[path] = entry["sha256"]
            from_cache.add(path)
            continue
        if entry is not None and not _well_formed(entry):
            _log.warning("checksum cache %s: damaged entry of %s rebuilt", cache_path, path)
        checksums[path] = sha256_of(path)
        fresh[key] = {"size": size, "mtime_ns": mtime_ns, "sha256": checksums[path]}
    if fresh:
        _merge(cache_path, fresh)
    return checksums, from_cache


def rebuild_entry(path: Path, sha256: str) -> None:
    """The cache's entry of ``path`` was current (path, size and modification time) but
    its checksum is not the file's: the cache was damaged, or the file edited and its
    modification time put back (``touch -r``, a copy that keeps times). Store the
    checksum of the bytes read, and name the entry."""
    cache_path = checksum_cache_path()
    key, size, mtime_ns = _identity(path)
    _log.warning(
        "checksum cache %s: the entry of %s did not match the file (the cache damaged, or "
        "the file edited and its modification time put back): rebuilt",
        cache_path,
        path,
    )
    _merge(cache_path, {key: {"size": size, "mtime_ns": mtime_ns, "sha256": sha256}})


def _well_formed(entry: object) -> TypeGuard[dict[str, Any]]:
    """An entry as ``_merge`` writes it: integer size and time, a sha256 in hex."""
    if not isinstance(entry, dict):
        return False
    digest = entry.get("sha256")
    return (
        all(type(entry.get(name)) is int for name in ("size", "mtime_ns"))
        and isinstance(digest, str)
        and _SHA256.fullmatch(digest) is not None
    )


def _identity(path: Path) -> tuple[str, int, int]:
    try:
        stat = path.stat()
    except OSError:
        raise DataError("no such file", file=path) from None
    if not path.is_file():
        raise DataError("not a file", file=path)
    return str(path.resolve()), stat.st_size, stat.st_mtime_ns


def _read(cache_path: Path) -> dict[str, object]:
    """The cache's entries; none when there is no cache, and none (named) when it is not
    a JSON object: every file is then hashed again and the cache rewritten."""
    entries = _entries(cache_path)
    if entries is None:
        _log.warning("checksum cache %s is damaged (not a JSON object): rebuilt", cache_path)
    return entries or {}


def _entries(cache_path: Path) -> dict[str, object] | None:
    """The cache's entries ({} without a cache), None when it is damaged."""
    try:
        entries = json.loads(cache_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except (OSError, ValueError):
        return None
    return entries if isinstance(entries, dict) else None


def _merge(cache_path: Path, fresh: dict[str, dict[str, object]]) -> None:
    """Add ``fresh`` to the entries on disk now (another process may have added some)."""
    try:
        cache_path.parent.mkdir(parents=True, exist_ok=True)
        with FileLock(f"{cache_path}.lock", timeout=LOCK_TIMEOUT):
            entries = {**(_entries(cache_path) or {}), **fresh}
            write_atomic(cache_path, json.dumps(entries, indent=1).encode("utf-8"))
    except (OSError, Timeout) as exc:
        _log.warning("checksum cache %s not updated (%s); files are hashed again", cache_path, exc)
