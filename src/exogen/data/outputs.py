"""The one guard of every file and folder exogen writes for a user: never over what it
did not write itself.

A writer asks ``check_output_file`` (a single file: predictions, a Processed file, a
model file) or ``check_output_folder`` (a study's ``--out``, a unit store, a report) before
it computes anything. Refused, with a ``ConfigError`` of one line naming the flag: an
input of the command, a recording or any file in a folder a dataset reads from, a file of
a study folder, a model file, and any other existing file that is not the same kind of
exogen output (another program's file). Symbolic links are followed and hard links
recognized, so a second name of a file is that file. exogen marks the files it writes
(``mark_output``: a hidden sidecar ``.NAME.exogen.json`` holding the kind and the sha256
of the content), so that a later run recognizes its own output, and a file edited since
it was written is the user's file, no longer exogen's.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections.abc import Callable, Iterable
from pathlib import Path

from exogen.atomic import write_atomic
from exogen.data.folder.description import DESCRIPTION_FILE
from exogen.data.pearl import DATA_DIR_ENV, NAME
from exogen.errors import ConfigError, DataError, not_a_file
from exogen.layout import StudyDir

PREDICTIONS = "predictions"
PROCESSED = "processed"
MODEL = "model"
FIGURE = "figure"
#: what each kind is called in a message
KIND_NAMES = {
    PREDICTIONS: "an exogen predictions CSV",
    PROCESSED: "an exogen Processed file",
    MODEL: "an exogen model file",
    FIGURE: "an exogen figure",
}
#: the folder layout of a dataset without a description (``participant<N>/...``)
_PARTICIPANT_FOLDER = re.compile(r"participant\d+")
_MODEL_SUFFIX = ".skops"


def check_output_file(
    path: str | Path,
    kind: str,
    *,
    flag: str = "--out",
    inputs: Iterable[str | Path] = (),
    same_kind: Callable[[Path], bool] | None = None,
    new_in_dataset: bool = False,
) -> Path:
    """The file to write for ``path`` (symbolic links followed), or a ``ConfigError``.

    An existing file is replaced only when it is ``kind`` written by exogen (its sidecar
    matches, or ``same_kind`` says so). A file in a dataset's folder is refused, unless
    ``new_in_dataset`` (a Processed file made for the dataset: new, or exogen's own)."""
    given = Path(path)
    if str(path) == "":
        raise ConfigError(f"{flag}: an empty path; name the file to write")
    target = _resolved(given, flag)
    if target.is_dir():
        raise ConfigError(f"{flag}: {given} is a folder; name the file to write")
    for source in inputs:
        if _same(target, Path(source)):
            same = "" if Path(source) == given else f" (the same file as {source})"
            raise ConfigError(
                f"{flag}: {given} is an input of the command{same}; name another file"
            )
    if not new_in_dataset:
        _refuse_dataset_folder(target.parent, given, flag)
    check_folder_writable(target.parent, given, flag)
    if not target.exists():
        return target
    ours = is_output(target, kind) or (same_kind is not None and same_kind(target))
    if not ours:
        raise ConfigError(f"{flag}: {given} {_what(target, kind)}; not replaced")
    return target


def check_output_folder(path: str | Path, *, flag: str = "--out") -> None:
    """Refuse (``ConfigError``) a folder to write in (a study's ``--out``, a unit store)
    that is, or lies in, a folder a dataset reads from, or that is an existing file."""
    given = Path(path)
    target = _resolved(given, flag)
    _refuse_dataset_folder(target, given, flag)
    if target.exists() and not target.is_dir():
        raise ConfigError(f"{flag}: {given} is an existing file, not a folder; not replaced")


def check_folder_writable(folder: Path, given: Path, flag: str) -> None:
    """Refuse (``ConfigError``) to write ``given`` in ``folder`` (made if missing) when
    the folder, or the nearest one that exists, is a file or may not be written (no
    write permission, a read-only file system), before anything is computed: the write
    at the end would fail after all the work."""
    folder = folder.absolute()
    existing = next(p for p in (folder, *folder.parents) if p.exists())
    if not existing.is_dir():
        raise ConfigError(f"{flag}: {given} cannot be created: {existing} is a file")
    if os.access(existing, os.W_OK | os.X_OK):
        return
    why = "is on a read-only file system" if _read_only(existing) else "does not allow writing"
    raise ConfigError(f"{flag}: {given} is not writable ({existing} {why})")


def _read_only(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # no statvfs (Windows)
        return False


def check_replaced_folder(path: Path, own: Iterable[str]) -> None:
    """Refuse a folder of outputs that a writer replaces whole (a report, a plan) when it
    is a file or a link (``DataError``) or holds an entry not in ``own``, what exogen
    writes there (``ConfigError``): a user's notes would go with the old folder."""
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise DataError(
            f"is not a folder of exogen's outputs (a file or a link); move it away to write "
            f"the {path.name}",
            file=path,
        )
    entries = sorted(p.name for p in path.iterdir()) if path.is_dir() else []
    foreign = [name for name in entries if name not in set(own)]
    if foreign:
        raise ConfigError(
            f"{path} holds {foreign[0]!r}, which exogen did not write; move it out of the "
            f"{path.name} folder (a new {path.name} replaces the folder whole)"
        )


def mark_output(path: Path, kind: str) -> None:
    """Record that exogen wrote ``path`` as ``kind``, with the sha256 of its content."""
    body = {"kind": kind, "sha256": _sha256(path)}
    write_atomic(_sidecar(path), json.dumps(body).encode("utf-8"), durable=False)


def is_output(path: Path, kind: str) -> bool:
    """Whether exogen wrote ``path`` as ``kind`` and nobody changed it since."""
    try:
        body = json.loads(_sidecar(path).read_text(encoding="utf-8"))
        return bool(body["kind"] == kind and body["sha256"] == _sha256(path))
    except (OSError, ValueError, KeyError, TypeError):
        return False


def remove_output(path: Path, kind: str) -> None:
    """Remove ``path`` and its mark when exogen wrote it as ``kind`` and nobody changed it
    since (an output of an earlier run that this one does not write); else nothing."""
    if is_output(path, kind):
        path.unlink()
        _sidecar(path).unlink(missing_ok=True)


def dataset_folder(folder: Path) -> Path | None:
    """The folder of a dataset that ``folder`` is or lies in (resolved), if any: a folder
    with an ``exogen-dataset.yaml`` or with ``participant<N>/`` folders of CSV files (a
    folder dataset's two layouts), or the PeARL folder (``EXOGEN_DATA_DIR``'s included)."""
    data_dir = os.environ.get(DATA_DIR_ENV)
    roots = {(Path(data_dir) / NAME).resolve()} if data_dir else set()
    for candidate in (folder, *folder.parents):
        if candidate in roots or candidate.name == NAME:
            return candidate
        if (candidate / DESCRIPTION_FILE).is_file() or _has_participant_folders(candidate):
            return candidate
    return None


def _has_participant_folders(folder: Path) -> bool:
    try:
        return any(
            _PARTICIPANT_FOLDER.fullmatch(entry.name) and any(entry.glob("*.csv"))
            for entry in folder.iterdir()
            if entry.is_dir()
        )
    except OSError:  # a folder not there yet, or one we may not list
        return False


def _refuse_dataset_folder(folder: Path, given: Path, flag: str) -> None:
    root = dataset_folder(folder)
    if root is not None:
        raise ConfigError(
            f"{flag}: {given} lies in the dataset folder {root} (a dataset reads its "
            "files); choose a path outside it"
        )


def _what(path: Path, kind: str) -> str:
    """What an existing file that is not ``kind`` of exogen's is, for the message."""
    study = StudyDir(path.parent)
    if study.config.is_file() or study.results.is_file():
        return f"is a file of the study in {path.parent}"
    if kind != MODEL and path.suffix == _MODEL_SUFFIX:
        return "is a model file"
    return f"exists and is not {KIND_NAMES[kind]} (another program's file)"


def _resolved(path: Path, flag: str) -> Path:
    """``path`` with every symbolic link followed; a loop of them is a ``ConfigError``."""
    try:
        return path.resolve()
    except (RuntimeError, OSError):  # Python 3.11 raises RuntimeError on a loop
        raise ConfigError(f"{flag}: {path} {not_a_file(path)}") from None


def _same(target: Path, source: Path) -> bool:
    """Whether two names are one file: the same path once resolved, or a hard link (a
    loop of links is no file)."""
    try:
        return target == source.resolve() or (target.exists() and os.path.samefile(target, source))
    except (RuntimeError, OSError):
        return False


def _sidecar(path: Path) -> Path:
    return path.with_name(f".{path.name}.exogen.json")


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
