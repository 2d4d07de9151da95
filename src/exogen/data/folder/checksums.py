"""The sha256 of each file a folder dataset reads, computed once and cached.

The cache is one JSON file, ``folder-checksums.json`` in exogen's cache directory
(``EXOGEN_CACHE_DIR``, else the per-user cache, e.g. ``~/.cache/exogen``), never in the
user's data folder. An entry is used only while the file's resolved path, size and
modification time (nanoseconds) are those it was hashed at, so an edited file is hashed
again. Writers merge under a file lock and replace the file atomically, so concurrent
studies neither lose entries nor read half a file; a damaged or unwritable cache only
costs the hashing again.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Sequence
from pathlib import Path

from filelock import FileLock, Timeout

from exogen.atomic import write_atomic
from exogen.data.pearl import CACHE_DIR_ENV, sha256_of
from exogen.errors import DataError

CACHE_FILE = "folder-checksums.json"
LOCK_TIMEOUT = 30.0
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
    cache_path = checksum_cache_path()
    cached = _read(cache_path)
    checksums: dict[Path, str] = {}
    fresh: dict[str, dict[str, object]] = {}
    for path in paths:
        key, size, mtime_ns = _identity(path)
        entry = cached.get(key)
        if entry is not None and (entry.get("size"), entry.get("mtime_ns")) == (size, mtime_ns):
            checksums[path] = str(entry["sha256"])
            continue
        checksums[path] = sha256_of(path)
        fresh[key] = {"size": size, "mtime_ns": mtime_ns, "sha256": checksums[path]}
    if fresh:
        _merge(cache_path, fresh)
    return checksums


def _identity(path: Path) -> tuple[str, int, int]:
    try:
        stat = path.stat()
    except OSError:
        raise DataError("no such file", file=path) from None
    if not path.is_file():
        raise DataError("not a file", file=path)
    return str(path.resolve()), stat.st_size, stat.st_mtime_ns


def _read(cache_path: Path) -> dict[str, dict[str, object]]:
    try:
        entries = json.loads(cache_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return entries if isinstance(entries, dict) else {}


def _merge(cache_path: Path, fresh: dict[str, dict[str, object]]) -> None:
    """Add ``fresh`` to the entries on disk now (another process may have added some)."""
    try:
        cache_path.parent.mkdir(parents=True, exist_ok=True)
        with FileLock(f"{cache_path}.lock", timeout=LOCK_TIMEOUT):
            entries = {**_read(cache_path), **fresh}
            write_atomic(cache_path, json.dumps(entries, indent=1).encode("utf-8"))
    except (OSError, Timeout) as exc:
        _log.warning("checksum cache %s not updated (%s); files are hashed again", cache_path, exc)
