"""Writing a file so that a reader sees the old file or all of the new one, never half.

Every file exogen writes into a user's folder goes through here: a study killed at any
moment leaves complete files (and perhaps a stray ``.*.tmp`` file that readers ignore).
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable
from pathlib import Path

from exogen.errors import OutputError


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
    is recomputed. A write the system refuses (``ENOSPC``: the disk is full) is an
    ``OutputError`` naming ``target``, and ``target`` is as it was."""
    # a fresh name per writer (uuid), created with the user's umask like any other file
    temporary = target.parent / f".{target.name}.{uuid.uuid4().hex}.tmp"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        write(temporary)
        if durable:
            with open(temporary, "rb") as handle:
                os.fsync(handle.fileno())
        os.replace(temporary, target)
    except BaseException as exc:
        temporary.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            reason = exc.strerror or " ".join(str(exc).split())
            raise OutputError(f"cannot write {target}: {reason}") from exc
        raise
