"""The repository's root and the hashes of a folder's files, for the tests that check
that a refused or failed command leaves every file as it was."""

from __future__ import annotations

import hashlib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def hashes(folder: Path) -> dict[str, str]:
    """The sha256 of every file under ``folder`` by relative path (none if it does not
    exist)."""
    return {
        str(path.relative_to(folder)): hashlib.sha256(path.read_bytes()).hexdigest()
        for path in sorted(folder.rglob("*"))
        if path.is_file()
    }
