"""Errors a user can cause, with messages that say where and what would be valid.

The CLI prints an ``ExogenError`` as one line without a traceback and exits with status 2
(a config or usage error) or 3 (a ``DataError``: a file or table that is not usable);
anything else is a bug in exogen: one line too, naming the file its traceback was saved
to, and exit status 1 (``exogen.cli.crash``).
"""

from __future__ import annotations

import errno
import os
from pathlib import Path


class ExogenError(Exception):
    """Base class of every error a user can cause (bad file, bad config, bad name)."""


class DataError(ExogenError):
    """A recording is unusable: the message names the file, and the column and row if known.

    ``row`` is the 0-based data row (the header is not counted), so that a user can find it
    with ``pandas.read_csv(file).iloc[row]``.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        column: str | None = None,
        row: int | None = None,
    ) -> None:
        self.file = None if file is None else str(file)
        self.column = column
        self.row = row
        self.reason = message
        where = []
        if self.file is not None:
            where.append(f"file {self.file}")
        if column is not None:
            where.append(f"column {column!r}")
        if row is not None:
            where.append(f"row {row}")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class OutputError(ExogenError):
    """A file could not be written (a full disk, a folder that refuses writing): the
    message names the file and the reason. What was there before is left as it was."""


class ConfigError(ExogenError):
    """A configuration value is invalid: the message names the field and the valid values."""


class UnknownNameError(ExogenError, KeyError):
    """A name (dataset, algorithm, task, ...) is not registered; lists the valid names."""

    def __init__(self, kind: str, name: str, valid: list[str] | tuple[str, ...]) -> None:
        self.kind = kind
        self.name = name
        self.valid = list(valid)
        super().__init__(f"unknown {kind} {name!r}; valid: {', '.join(self.valid)}")

    def __str__(self) -> str:  # KeyError would otherwise quote the whole message
        return self.args[0]


def not_a_file(path: Path, what: str = "file") -> str:
    """Why ``path`` cannot be read as a ``what``, in words that say what is there: a
    folder, a loop of symbolic links, a link to nothing, a device or pipe (``/dev/null``),
    or nothing at all."""
    if path.is_dir():
        return f"is a folder, not a {what}"
    if path.is_symlink():
        try:
            path.resolve(strict=True)
        except RuntimeError:
            return "is a loop of symbolic links"
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                return "is a loop of symbolic links"
            return f"is a symbolic link to {os.readlink(path)}, which does not exist"
    if path.exists():
        return f"is not a regular file (a device, a pipe or a socket); name a {what}"
    return f"no such {what}"


def not_a_folder(path: Path, what: str = "folder") -> str:
    """Why ``path`` cannot be opened as a ``what`` (a folder): a file, a loop of symbolic
    links, a link to nothing, or nothing at all (``not_a_file``'s words)."""
    if path.is_file():
        return f"is a file, not a {what}"
    if path.exists() and not path.is_dir():
        return f"is not a folder (a device, a pipe or a socket); name a {what}"
    return not_a_file(path, what)


class NoPredictionWarning(UserWarning):
    """A model returned a default value, which is no prediction, at most query points
    (LWPR where no receptive field is active). A study's tuning never chooses parameters
    that give it on its inner folds (``exogen.evaluation.work.tune_candidates``)."""
