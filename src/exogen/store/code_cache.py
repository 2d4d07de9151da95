"""The code hash and imports of each exogen module, computed once per content of its file
and kept on disk, so that a process finds the code of its units (``exogen.store.identity``)
in milliseconds instead of parsing its 40 to 60 modules (about a second).

The cache is one JSON file, ``code-hashes.json`` in exogen's cache directory
(``EXOGEN_CACHE_DIR``, else the per-user cache, e.g. ``~/.cache/exogen``). An entry is
keyed by the module's name, the sha256 of its file's bytes, the Python version (whose parser
read it) and ``SCHEME`` (how the code hash is made), so an edited file, another Python or
another scheme is parsed again; an entry of another shape is ignored. Writers merge under a
file lock and replace the file atomically, keeping the newest ``MAX_ENTRIES``; a damaged or
unwritable cache only costs the parsing again.
"""

from __future__ import annotations

import hashlib
import json
import logging
import sys
from pathlib import Path

from filelock import FileLock, Timeout

from exogen.atomic import write_atomic
from exogen.errors import OutputError

CACHE_FILE = "code-hashes.json"
#: how ``exogen.store.identity`` hashes a module's code; a change of it makes new entries
SCHEME = "ast-without-docstrings-1"
MAX_ENTRIES = 1000
LOCK_TIMEOUT = 10.0
#: a module's code hash and the exogen modules its imports may name
Entry = tuple[str, frozenset[str]]
_log = logging.getLogger(__name__)


def code_cache_path() -> Path:
    """Where the cache lives: exogen's cache directory, beside the folder datasets'
    checksums (``exogen.data.folder.checksums``)."""
    from exogen.data.folder.checksums import checksum_cache_path  # the data layer: pandas

    return checksum_cache_path().with_name(CACHE_FILE)


def entry_key(module: str, source: bytes) -> str:
    """The key of a module's entry (see the module docstring)."""
    python = f"{sys.version_info.major}.{sys.version_info.minor}"
    return f"{python}:{SCHEME}:{module}:{hashlib.sha256(source).hexdigest()}"


def read_entries(path: Path) -> dict[str, Entry]:
    """The well-formed entries of the cache at ``path`` (none if it is absent or damaged)."""
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(raw, dict):
        return {}
    return {
        key: (value[0], frozenset(value[1].split()))
        for key, value in raw.items()
        if isinstance(value, list)
        and len(value) == 2
        and all(isinstance(part, str) for part in value)
    }


def add_entries(path: Path, fresh: dict[str, Entry]) -> None:
    """Merge ``fresh`` into the entries on disk now (another process may have added some),
    keeping the newest ``MAX_ENTRIES``."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with FileLock(f"{path}.lock", timeout=LOCK_TIMEOUT):
            merged = {**read_entries(path), **fresh}
            kept = list(merged.items())[-MAX_ENTRIES:]
            text = {key: [code, " ".join(sorted(named))] for key, (code, named) in kept}
            write_atomic(path, json.dumps(text, indent=0).encode("utf-8"), durable=False)
    except (OSError, OutputError, Timeout) as exc:
        _log.warning("code-hash cache %s not updated (%s); modules are parsed again", path, exc)
