"""Guarding a study folder: only a study that will finish writing it changes it.

Before any work, ``check_writable`` refuses an ``out`` (or unit store) that is a file or
cannot be written. For the whole run, ``locked`` keeps a lock on the folder
(``<out>/.exogen.lock``, the holder's pid beside it in ``.exogen.lock.pid``), so a second
study into the same folder waits a few seconds and is then refused. ``other_study`` says
whether the folder already holds a study of another config (compared as ``StudyConfig``,
never the run options): the study refuses it unless ``force`` is set, in which case
``clear`` removes the old tables, the old report and the old sensitivity grid just before
the new ones are written. A folder that holds files but no study is refused even with
``force`` (``foreign_entries``): a study writes only into an empty folder or its own.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from filelock import FileLock, Timeout

from exogen.atomic import write_atomic
from exogen.config.run_options import RUN_FIELDS
from exogen.config.study import StudyConfig, build_config
from exogen.data.outputs import check_folder_writable, check_output_folder
from exogen.errors import ConfigError, ExogenError
from exogen.layout import StudyDir

LOCK_NAME = ".exogen.lock"
#: seconds a second study into a locked folder waits before it is refused
LOCK_TIMEOUT = 5.0


class FolderInUseError(ExogenError):
    """Another study holds the lock of the study folder."""


def check_writable(path: Path, field: str) -> None:
    """Refuse (``ConfigError``) a folder that is an existing file, that lies in a folder a
    dataset reads from (``exogen.data.outputs``), or that could not be created or
    written, without creating anything."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"field {field!r}: {path} is an existing file, not a folder")
    check_output_folder(path, flag=f"field {field!r}")
    check_folder_writable(path, path, f"field {field!r}")


@contextmanager
def locked(folder: StudyDir) -> Iterator[None]:
    """The study folder, created and locked for as long as the block runs."""
    lock_path = folder.path / LOCK_NAME
    holder = lock_path.with_name(LOCK_NAME + ".pid")
    try:
        folder.path.mkdir(parents=True, exist_ok=True)
        lock = FileLock(lock_path, timeout=LOCK_TIMEOUT)
        lock.acquire()
    except Timeout:
        pid = _holder(holder)
        raise FolderInUseError(
            f"{folder.path} is in use by another study (lock {lock_path}"
            + (f", held by pid {pid}" if pid else "")
            + "); wait for it to finish or use another --out"
        ) from None
    except OSError as exc:
        raise ConfigError(f"field 'out': cannot write in {folder.path}: {exc.strerror}") from None
    try:
        write_atomic(holder, f"{os.getpid()}\n".encode(), durable=False)
        yield
    finally:
        holder.unlink(missing_ok=True)
        lock.release()


def _holder(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8").strip() or None
    except OSError:
        return None


def other_study(folder: StudyDir, config: StudyConfig) -> str | None:
    """Why ``folder`` holds another study than ``config`` (resolved as it is written to
    ``config.yaml``), or ``None`` if it holds this one or none."""
    if not folder.config.is_file():
        return "it has results.parquet but no config.yaml" if folder.results.is_file() else None
    try:
        _, parsed = folder.read_config() or ("", {})
        science = {k: v for k, v in parsed.items() if k not in RUN_FIELDS}
        stored = build_config(science, source=str(folder.config))
    except ExogenError:
        return "its config.yaml is not a study config"
    old, new = stored.model_dump(mode="json"), config.model_dump(mode="json")
    changed = [name for name in new if old.get(name) != new[name]]
    return f"its config.yaml differs in field {changed[0]!r}" if changed else None


def replaces_other_study(folder: StudyDir, config: StudyConfig, force: bool, store: Path) -> bool:
    """Whether a study of ``config`` replaces another study in ``folder`` (with
    ``force``); without ``force`` such a folder is a ``ConfigError``, and so is, even
    with it, a folder that holds files but no study (``store``, the unit store, may be
    in it). Run before the lock too, so that a refused study does not even create the
    lock file."""
    foreign = foreign_entries(folder, store)
    if foreign:
        more = f" and {len(foreign) - 1} more" if len(foreign) > 1 else ""
        raise ConfigError(
            f"field 'out': {folder.path} is not empty and holds no study (it has "
            f"{foreign[0]!r}{more}, but no config.yaml); use an empty or new folder"
        )
    reason = other_study(folder, config)
    if reason is not None and not force:
        raise ConfigError(
            f"{folder.path} holds another study ({reason}); use another --out, or force "
            "(--force) to replace its tables and report"
        )
    return reason is not None


def foreign_entries(folder: StudyDir, store: Path) -> list[str]:
    """The names in a folder without a study (no ``config.yaml``, no results table) that
    exogen did not put there: what a study must not write beside. Exogen's own are the
    unit store, the lock and its pid file, an atomic write's stray ``.*.tmp`` file, and
    the ``sensitivity`` folder a grid creates before its default variant has run."""
    if not folder.path.is_dir() or folder.config.is_file() or folder.results.is_file():
        return []
    own = {LOCK_NAME, LOCK_NAME + ".pid", folder.sensitivity.path.name}
    return sorted(
        entry.name
        for entry in folder.path.iterdir()
        if entry.name not in own
        and not (entry.name.startswith(".") and entry.name.endswith(".tmp"))
        and not entry.resolve().is_relative_to(store.resolve())  # the store, or in it
    )


def clear(folder: StudyDir) -> None:
    """Remove the tables, the report and the sensitivity grid (variants of the old study,
    their tables) of the study a forced run replaces."""
    for path in folder.derived():
        path.unlink(missing_ok=True)
    shutil.rmtree(folder.report, ignore_errors=True)
    shutil.rmtree(folder.sensitivity.path, ignore_errors=True)
