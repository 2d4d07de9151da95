"""``exogen-dataset.yaml``: how a user's folder of recordings describes itself.

Every field is optional; a folder without the file is read by its layout alone
(``exogen.data.folder.discovery``). The model is strict: a misspelt field or a value that
cannot be is a one-line ``ConfigError`` naming the field, never a silently ignored line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from exogen.errors import ConfigError

DESCRIPTION_FILE = "exogen-dataset.yaml"
#: the study's time step: every model and horizon is counted in 50 ms rows
SAMPLING_RATE_HZ = 20.0
#: a task code: letters, digits and dashes (it names files, table rows and figure labels)
TASK_CODE_PATTERN = r"^[A-Za-z0-9-]+$"
Delimiter = Literal[",", ";", "\t", "|", "whitespace"]
FileFormat = Literal["processed", "model"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TaskEntry(_Strict):
    """A task: its short code (used everywhere) and the name people read."""

    code: str = Field(pattern=TASK_CODE_PATTERN)
    name: str | None = None


class ColumnEntry(_Strict):
    """Where a file's column goes: a canonical column, and the unit the file records."""

    column: str
    unit: str | None = None


class FileEntry(_Strict):
    """One task of one participant: a Processed file, or the Model files of its recordings."""

    participant: int = Field(ge=0)
    task: str = Field(pattern=TASK_CODE_PATTERN)
    path: str | list[str]
    format: FileFormat = "processed"

    @property
    def paths(self) -> tuple[str, ...]:
        return (self.path,) if isinstance(self.path, str) else tuple(self.path)

    @field_validator("path")
    @classmethod
    def _not_empty(cls, value: str | list[str]) -> str | list[str]:
        if not value:
            raise ValueError("name at least one file")
        return value


class DatasetDescription(_Strict):
    """The whole file; see docs/datasets.md for every field with an example."""

    name: str = "folder"
    sampling_rate: float = SAMPLING_RATE_HZ
    delimiter: Delimiter = ","
    tasks: list[TaskEntry] | None = None
    participants: list[int] | None = None
    files: list[FileEntry] | None = None
    columns: dict[str, str | ColumnEntry] = Field(default_factory=dict)
    time_column: str | None = None

    @field_validator("sampling_rate")
    @classmethod
    def _study_rate(cls, value: float) -> float:
        if value != SAMPLING_RATE_HZ:
            raise ValueError(
                f"{value:g} Hz; exogen's study runs at {SAMPLING_RATE_HZ:g} Hz (50 ms rows): "
                "resample the recordings first"
            )
        return value

    def column_entries(self) -> dict[str, ColumnEntry]:
        """The mapping with every shorthand (``file name: canonical name``) spelt out."""
        return {
            name: entry if isinstance(entry, ColumnEntry) else ColumnEntry(column=entry)
            for name, entry in self.columns.items()
        }


#: the model of each list or mapping field's entries (to list their valid fields)
_NESTED: dict[str, type[BaseModel]] = {
    "tasks": TaskEntry,
    "files": FileEntry,
    "columns": ColumnEntry,
}


def read_description(path: Path) -> DatasetDescription:
    """The validated description in ``path``; every problem is one ``ConfigError`` line."""
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8-sig"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"{path}: not well-formed YAML: {first}") from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: the top level must be a mapping of fields")
    try:
        return DatasetDescription(**raw)
    except ValidationError as exc:
        raise ConfigError(f"{path}: " + "; ".join(_phrases(exc))) from None


def _phrases(exc: ValidationError) -> list[str]:
    """One phrase per error: the field, what was wrong (and the valid fields if unknown)."""
    phrases = []
    for error in exc.errors():
        field = ".".join(str(part) for part in error["loc"]) or "description"
        if error["type"] == "extra_forbidden":
            model = _NESTED.get(str(error["loc"][0]), DatasetDescription)
            where = "at the top level" if len(error["loc"]) == 1 else f"in {error['loc'][0]}"
            valid = ", ".join(model.model_fields)
            phrases.append(f"field {field!r} is not a field; valid {where}: {valid}")
            continue
        reason = error["msg"].removeprefix("Value error, ")
        phrases.append(f"field {field!r}: {reason} (got {error.get('input')!r})")
    return phrases
