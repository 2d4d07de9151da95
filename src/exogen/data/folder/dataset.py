"""``FolderDataset``: a user's own recordings, read from a folder, as a ``DatasetSource``.

The folder is laid out as ``participant<N>/Processed_data_<TASK>.csv`` or described by its
``exogen-dataset.yaml`` (``discovery``, ``description``). A task's file is read with its own
delimiter and encoding rules (``reading``), its columns mapped and converted to degrees
(``columns``), then validated like every Processed file (``exogen.data.processed``) and
beyond (``checks``). Model files (raw device logs) need the preprocessing pipeline, which
lives in a layer above this one: it is given as ``model_converter`` (``exogen.datasets``
gives it to every folder dataset it opens).

The dataset is identified by the sha256 of every file it reads (``checksums``), and each
participant by its own files, so that editing one file recomputes only the units of its
participant. A file that changes after its checksum was taken is refused when read.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exogen.data.continuity import check_time_steps
from exogen.data.folder.checks import check_recorded_values, check_time_column
from exogen.data.folder.checksums import cached_checksums, rebuild_entry
from exogen.data.folder.columns import check_mapping, to_processed_columns
from exogen.data.folder.description import FileEntry
from exogen.data.folder.discovery import discover
from exogen.data.folder.reading import read_table
from exogen.data.processed import canonical_from_processed
from exogen.data.schema import CANONICAL_TO_PROCESSED, PROCESSED_TO_CANONICAL
from exogen.errors import ConfigError, DataError

NAME = "folder"
#: Model files of one task (in any order) and its code -> a frame of the Processed columns
ModelConverter = Callable[[Sequence[Path], str], pd.DataFrame]


class FolderDataset:
    """The recordings in ``path`` (see the module docstring and docs/datasets.md)."""

    #: the checksums identify the data: a moved or copied folder reuses its units
    identified_by_content = True

    def __init__(self, path: str | Path, *, model_converter: ModelConverter | None = None):
        self.root = Path(os.path.abspath(Path(path).expanduser()))
        self.layout = discover(self.root)
        self.name = self.layout.description.name
        self._columns = self.layout.description.column_entries()
        check_mapping(self._columns, self.layout.description_file or self.root)
        self._model_converter = model_converter
        self._checksums: dict[str, str] | None = None
        #: the files whose checksum the cache gave (not hashed by this instance)
        self._from_cache: set[str] = set()

    def participants(self) -> tuple[int, ...]:
        return self.layout.participants

    def tasks(self) -> tuple[str, ...]:
        return self.layout.tasks

    def task_names(self) -> dict[str, str]:
        return dict(self.layout.task_names)

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        entry = self.layout.entry(participant, task)
        file_names: dict[str, str]
        times = None
        if entry.format == "model":
            raw, file_names = self._processed_from_model_files(entry), {}
        else:
            raw, file_names, times = self._processed_from_file(entry)
        source = self.root / entry.paths[0]
        published = {CANONICAL_TO_PROCESSED[c]: name for c, name in file_names.items()}
        try:
            frame = canonical_from_processed(
                raw, source=source, participant=participant, task=task, task_codes=self.tasks()
            )
        except DataError as error:
            raise _in_file_terms(error, published) from None
        check_recorded_values(frame, source, file_names)
        if times is not None:
            description = self.layout.description
            column = str(description.time_column)
            check_time_steps(times, frame, description.sampling_rate, source, column)
        return frame

    def checksums(self) -> dict[str, str]:
        """Folder-relative path -> sha256 of every file the dataset reads (its description
        file included), taken once per instance."""
        if self._checksums is None:
            relatives = [p for entry in self.layout.files.values() for p in entry.paths]
            if self.layout.description_file is not None:
                relatives.append(self.layout.description_file.name)
            found, from_cache = cached_checksums([self.root / r for r in relatives])
            self._checksums = {r: found[self.root / r] for r in sorted(relatives)}
            self._from_cache = {p.relative_to(self.root).as_posix() for p in from_cache}
            self._check_distinct(self._checksums)
        return self._checksums

    def _check_distinct(self, checksums: Mapping[str, str]) -> None:
        """Two files of one content are one recording copied: read as two tasks or two
        participants, they would score a model on its own training data."""
        owners, seen = self.file_owners(), dict[str, str]()
        for relative, digest in checksums.items():
            first = seen.setdefault(digest, relative)
            if first != relative and relative in owners and first in owners:
                (p, t), (q, u) = owners[first], owners[relative]
                raise DataError(
                    f"the same content as {first} (sha256 {digest[:12]}): participant {p}, "
                    f"task {t!r} and participant {q}, task {u!r} would read one recording "
                    "twice (a copied file?)",
                    file=self.root / relative,
                )

    def provenance(self) -> dict[str, Any]:
        return {
            "dataset": NAME,
            "name": self.name,
            "path": str(self.root),
            "tasks": self.task_names(),
            "sha256": self.checksums(),
        }

    def participant_provenance(self, participant: int) -> dict[str, Any]:
        """What identifies one participant's data: its files and the description."""
        checksums = self.checksums()
        mine = [
            p for (who, _), e in self.layout.files.items() if who == participant for p in e.paths
        ]
        if self.layout.description_file is not None:
            mine.append(self.layout.description_file.name)
        return {"dataset": NAME, "sha256": {r: checksums[r] for r in sorted(mine)}}

    def file_owners(self) -> dict[str, tuple[int, str]]:
        """The (participant, task) each data file of the folder is read for."""
        return {
            path: (participant, task)
            for (participant, task), entry in self.layout.files.items()
            for path in entry.paths
        }

    def _processed_from_file(
        self, entry: FileEntry
    ) -> tuple[pd.DataFrame, dict[str, str], np.ndarray | None]:
        """The file's table in the Processed columns, the file's names of them, and its
        time stamps (None without a time column)."""
        relative = entry.paths[0]
        if len(entry.paths) != 1:
            raise ConfigError(
                f"{self.layout.description_file}: field 'files': participant "
                f"{entry.participant}, task {entry.task!r}: a Processed task is one file"
            )
        path = self.root / relative
        description = self.layout.description
        table = read_table(path, self._verified_bytes(relative), description.delimiter)
        ignored: tuple[str, ...] = ()
        times = None
        if description.time_column is not None:
            times = check_time_column(
                table, description.time_column, path, description.sampling_rate
            )
            ignored = (description.time_column,)
        raw = to_processed_columns(table, self._columns, source=path, ignored=ignored)
        file_names = {
            self._canonical(column): column for column in table.columns if column not in ignored
        }
        return raw, file_names, times

    def _processed_from_model_files(self, entry: FileEntry) -> pd.DataFrame:
        converter = self._model_converter
        if converter is None:
            raise ConfigError(
                f"participant {entry.participant}, task {entry.task!r}: Model files need the "
                "preprocessing pipeline; open the folder with exogen.datasets.open_dataset"
            )
        for relative in entry.paths:
            self._verified_bytes(relative)
        return converter([self.root / r for r in entry.paths], entry.task)

    def _canonical(self, column: str) -> str:
        if column in self._columns:
            return self._columns[column].column
        return PROCESSED_TO_CANONICAL.get(column, column)

    def _verified_bytes(self, relative: str) -> bytes:
        """The file's bytes, if they are still those its checksum was taken of."""
        path = self.root / relative
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise DataError(f"cannot read: {exc.strerror or exc}", file=path) from None
        digest = hashlib.sha256(data).hexdigest()
        checksums = self.checksums()
        if digest == checksums[relative]:
            return data
        if relative not in self._from_cache:
            raise DataError(
                "the file changed after its checksum was taken (edited during the run?); run again",
                file=path,
            )
        # the cache's checksum, not this instance's: the cache was wrong, and nothing
        # has used the file's checksum yet (units are keyed after their data is read)
        rebuild_entry(path, digest)
        self._from_cache.discard(relative)
        checksums[relative] = digest  # in place: the provenance holds this mapping
        self._check_distinct(checksums)
        return data


def _in_file_terms(error: DataError, published_to_file: Mapping[str, str]) -> DataError:
    """``error`` with its column named as the file names it."""
    column = published_to_file.get(error.column or "", error.column)
    return DataError(error.reason, file=error.file, column=column, row=error.row)
