"""Which code computes a unit's numbers: exogen's version and source, and the libraries.

Every unit key includes ``code_entry()``, so that results computed by other code are
never reused: a change to a source file of a layer that computes numbers (``NUMBER_LAYERS``)
or an upgrade of a numerical library gives new keys. The layers that only read, draw or
drive finished units (analysis, report, experiments, cli, layout, atomic) are left out, so
that editing a figure does not recompute a study. ``change_reason`` says in a few words
why a unit was recomputed after such a change.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.version import NUMBER_LIBRARIES, __version__, package_versions

#: modules and packages of ``exogen`` whose source decides the numbers of a unit
NUMBER_LAYERS = (
    "errors.py",
    "results.py",
    "kalman.py",
    "references.py",
    "data",
    "preprocess",
    "samples",
    "models",
    "evaluation",
)


def code_identity(package: Path) -> str:
    """The sha256 over the relative paths and contents of the ``NUMBER_LAYERS`` source
    files under ``package`` (a directory laid out like ``exogen``)."""
    digest = hashlib.sha256()
    for layer in NUMBER_LAYERS:
        root = package / layer
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for path in files:
            if not path.is_file():
                continue
            digest.update(path.relative_to(package).as_posix().encode("utf-8") + b"\0")
            digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


@functools.cache
def installed_code_identity() -> str:
    """``code_identity`` of the imported ``exogen`` package (computed once per process)."""
    return code_identity(Path(__file__).resolve().parents[1])


@functools.cache
def library_versions() -> dict[str, str]:
    """The installed version of each of ``NUMBER_LIBRARIES``."""
    return package_versions(NUMBER_LIBRARIES)


def code_entry() -> dict[str, Any]:
    """The ``code`` entry of every unit description."""
    return {
        "exogen": __version__,
        "source": installed_code_identity(),
        "libraries": dict(library_versions()),
    }


def change_reason(old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    """What differs between two code entries, e.g. ``"scikit-learn 1.9.0 -> 1.9.1"`` or
    ``"exogen code changed"`` (several changes joined by commas)."""
    changes = []
    if old.get("exogen") != new.get("exogen"):
        changes.append(f"exogen {old.get('exogen')} -> {new.get('exogen')}")
    if old.get("source") != new.get("source"):
        changes.append("exogen code changed")
    before, after = old.get("libraries", {}), new.get("libraries", {})
    for name in sorted(set(before) | set(after)):
        if before.get(name) != after.get(name):
            changes.append(f"{name} {before.get(name, 'absent')} -> {after.get(name, 'absent')}")
    return ", ".join(changes) or "unit key changed"
