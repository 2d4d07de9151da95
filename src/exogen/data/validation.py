"""Checks shared by the loaders of every file kind, so that all of them word a bad file
the same way (and name the file and the first offending column)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exogen.errors import DataError


def require_exact_columns(
    present: Sequence[str], expected: Sequence[str], *, kind: str, source: str | Path
) -> None:
    """Raise a ``DataError`` unless ``present`` holds every ``expected`` column and no other.

    ``kind`` names the file kind in the message ("a Processed file has ...")."""
    missing = [name for name in expected if name not in present]
    if missing:
        raise DataError(
            f"missing column(s) {missing}; {kind} has {list(expected)}",
            file=source,
            column=missing[0],
        )
    unexpected = [name for name in present if name not in expected]
    if unexpected:
        raise DataError(
            f"unexpected column(s) {unexpected}; {kind} has exactly {list(expected)}",
            file=source,
            column=unexpected[0],
        )
