"""Writing a file, or a folder of files, so that a reader sees the old one or all of the
new one, never half.

Every file exogen writes into a user's folder goes through here: a study killed at any
moment leaves complete files (and perhaps a stray ``.*.tmp`` file that readers ignore).
A folder of outputs (a report, a plan) is built beside the old one and swapped in at the
end (``replace_folder_atomically``), so an interrupted or failing run leaves the previous
folder whole.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import signal
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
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
        # on a read-only file system even removing a file that is not there fails
        # (EROFS): the error to report is the write's
        with contextlib.suppress(OSError):
            temporary.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {target}: {_reason(exc)}") from exc
        raise


@contextmanager
def replace_folder_atomically(target: Path, *, whole: bool = True) -> Iterator[Path]:
    """Yield a new, empty folder beside ``target`` to fill; when the block ends without an
    error, it takes ``target``'s place (the old folder renamed away, the new one renamed
    in, the old one removed), with SIGINT and SIGTERM held back meanwhile. An error,
    Ctrl-C or a kill before that leaves ``target`` as it was: a reader sees the whole
    previous folder or the whole new one, never a mix. ``whole=False`` replaces only the
    files built (each moved onto its name in ``target``) and keeps the folder's other
    entries (a sensitivity grid's variant folders). A temporary folder left by a killed
    process (its pid is in the name) is removed by the next call."""
    staging = _sibling(target, "tmp")
    with _refused_as_output_error(target):
        _remove_orphans(target)
        target.parent.mkdir(parents=True, exist_ok=True)
        staging.mkdir()
    try:
        try:
            yield staging
        except OutputError as exc:  # a file of the block: named where it was going
            raise OutputError(str(exc).replace(str(staging), str(target))) from None
        with _refused_as_output_error(target):
            _flush(staging)
            with _signals_held():
                _swap(staging, target) if whole else _move_files(staging, target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


@contextmanager
def _refused_as_output_error(target: Path) -> Iterator[None]:
    """A write the system refuses (a full disk, a folder without write access) as an
    ``OutputError`` naming ``target``."""
    try:
        yield
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {_reason(exc)}") from exc


@contextmanager
def _signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (then act as usual); where signals
    cannot be held (Windows), the block runs as it is."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _flush(folder: Path) -> None:
    """Every file under ``folder`` on disk before it is swapped in (against a crash)."""
    for path in folder.rglob("*"):
        if path.is_file() and not path.is_symlink():
            with open(path, "rb") as handle:
                os.fsync(handle.fileno())


def _sibling(target: Path, kind: str) -> Path:
    """A fresh hidden name beside ``target`` that says whose it is: ``.NAME.PID.ID.KIND``."""
    return target.parent / f".{target.name}.{os.getpid()}.{uuid.uuid4().hex}.{kind}"


def _swap(new: Path, target: Path) -> None:
    """Put the folder ``new`` at ``target``; the old ``target`` (if any) is removed."""
    old = _sibling(target, "old")
    if target.exists() or target.is_symlink():
        os.rename(target, old)
    os.rename(new, target)
    shutil.rmtree(old, ignore_errors=True)


def _move_files(new: Path, target: Path) -> None:
    """Move every file of the folder ``new`` onto its name in ``target``, then remove
    ``new``."""
    target.mkdir(exist_ok=True)
    for path in sorted(new.iterdir()):
        os.replace(path, target / path.name)
    new.rmdir()


def _remove_orphans(target: Path) -> None:
    """Clear what a killed process left beside ``target``: its temporary folders are
    removed; its old folder is put back when ``target`` is missing (killed between the
    two renames), else removed (killed while removing it)."""
    if not target.parent.is_dir():
        return
    for entry in sorted(target.parent.glob(f".{glob.escape(target.name)}.*.*.*")):
        parts = entry.name[len(target.name) + 2 :].split(".")
        if len(parts) != 3 or not parts[0].isdigit() or parts[2] not in ("tmp", "old"):
            continue
        if _alive(int(parts[0])):
            continue
        if parts[2] == "old" and not (target.exists() or target.is_symlink()):
            os.rename(entry, target)
        else:
            shutil.rmtree(entry, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def _reason(exc: OSError) -> str:
    return exc.strerror or " ".join(str(exc).split())
