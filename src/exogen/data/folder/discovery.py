"""Which file holds which participant and task: from ``exogen-dataset.yaml`` if the folder
has one, else from the layout ``participant<N>/Processed_data_<TASK>.csv``.

Discovery reads no recording: it only lists files, so that a folder is described (and
its mistakes named) before anything is loaded.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from exogen.data.folder.description import (
    DESCRIPTION_FILE,
    DatasetDescription,
    FileEntry,
    read_description,
)
from exogen.data.schema import TASK_CODES
from exogen.data.schema import task as pearl_task
from exogen.errors import ConfigError, DataError, not_a_folder

_PARTICIPANT_FOLDER = re.compile(r"participant(\d+)")
#: a Processed file's name, its task code (letters, digits, dashes) as group ``task``
PROCESSED_FILE = re.compile(r"Processed_data_(?P<task>[A-Za-z0-9-]+)\.csv")


@dataclass(frozen=True)
class FolderLayout:
    """A folder's files by (participant, task), its task names, and its description."""

    root: Path
    description: DatasetDescription
    files: dict[tuple[int, str], FileEntry]
    task_names: dict[str, str]
    #: the description file, if the folder has one (its bytes are part of the provenance)
    description_file: Path | None

    @property
    def participants(self) -> tuple[int, ...]:
        listed = self.description.participants
        return tuple(listed) if listed else tuple(sorted({p for p, _ in self.files}))

    @property
    def tasks(self) -> tuple[str, ...]:
        return tuple(self.task_names)

    def entry(self, participant: int, task: str) -> FileEntry:
        """The file(s) of one participant and task; a ``DataError`` naming what exists."""
        try:
            return self.files[(participant, task)]
        except KeyError:
            have = sorted(t for p, t in self.files if p == participant)
            raise DataError(
                f"no file for participant {participant}, task {task!r}; this participant "
                f"has {have}",
                file=self.root,
            ) from None


def discover(root: str | Path) -> FolderLayout:
    """The layout of ``root``: described by its ``exogen-dataset.yaml``, else by its paths."""
    root = Path(root)
    if not root.is_dir():
        raise ConfigError(f"dataset folder {root}: {not_a_folder(root)}")
    described = root / DESCRIPTION_FILE
    if described.is_file():
        description = read_description(described)
        files = description.files or _files_by_layout(root)
        return _layout(root, description, files, described)
    return _layout(root, DatasetDescription(), _files_by_layout(root), None)


def _files_by_layout(root: Path) -> list[FileEntry]:
    files = [
        FileEntry(
            participant=int(folder[1]), task=name["task"], path=path.relative_to(root).as_posix()
        )
        for path in sorted(root.glob("participant*/Processed_data_*.csv"))
        if (folder := _PARTICIPANT_FOLDER.fullmatch(path.parent.name))
        and (name := PROCESSED_FILE.fullmatch(path.name))
    ]
    if not files:
        raise DataError(
            f"no participant<N>/Processed_data_<TASK>.csv file and no {DESCRIPTION_FILE}",
            file=root,
        )
    return files


def _layout(
    root: Path, description: DatasetDescription, files: list[FileEntry], described: Path | None
) -> FolderLayout:
    where = (
        f"{described}: field 'files'"
        if described is not None and description.files is not None
        else f"{root} (files found by their paths, participant<N>/Processed_data_<TASK>.csv)"
    )
    by_key: dict[tuple[int, str], FileEntry] = {}
    for entry in files:
        key = (entry.participant, entry.task)
        if key in by_key:
            raise ConfigError(
                f"{where}: participant {entry.participant}, task {entry.task!r} is listed twice"
            )
        by_key[key] = entry
    _check_mapped_once(root, files, where)
    names = _task_names(description, {t for _, t in by_key}, described or root, where)
    layout = FolderLayout(root, description, by_key, names, described)
    _check_participants(layout, described or root, where)
    return layout


def _check_mapped_once(root: Path, files: list[FileEntry], where: str) -> None:
    """One recording read as two tasks (or two participants) would measure "transfer" on
    the same data: each file (after links) is mapped once."""
    seen: dict[Path, FileEntry] = {}
    for entry in files:
        for relative in entry.paths:
            real = (root / relative).resolve()
            first = seen.setdefault(real, entry)
            if first is not entry:
                raise ConfigError(
                    f"{where}: {relative} is mapped to participant {first.participant}, task "
                    f"{first.task!r} and to participant {entry.participant}, task "
                    f"{entry.task!r}: one recording read twice measures transfer on the same "
                    "data; map each file once"
                )


def _task_names(
    description: DatasetDescription, used: set[str], where: Path, files: str
) -> dict[str, str]:
    """Code -> name: as described, else PeARL's name for PeARL's codes, else the code.
    ``files`` names where the files came from (the field, or the folder's paths)."""
    if description.tasks is None:
        ordered = [c for c in TASK_CODES if c in used] + sorted(used - set(TASK_CODES))
        return {code: pearl_task(code).name if code in TASK_CODES else code for code in ordered}
    names = {entry.code: entry.name or entry.code for entry in description.tasks}
    if len(names) != len(description.tasks):
        raise ConfigError(f"{where}: field 'tasks': a task code is listed twice")
    unknown = sorted(used - set(names))
    if unknown:
        raise ConfigError(
            f"{files}: task {unknown[0]!r} is not in field 'tasks' of {where} ({list(names)})"
        )
    return names


def _check_participants(layout: FolderLayout, where: Path, files: str) -> None:
    listed = layout.description.participants
    if listed is None:
        return
    if len(set(listed)) != len(listed):
        raise ConfigError(f"{where}: field 'participants': a participant is listed twice")
    have = {p for p, _ in layout.files}
    stray = sorted(have - set(listed))
    if stray:
        raise ConfigError(
            f"{files}: participant {stray[0]} is not in field 'participants' of {where} ({listed})"
        )
