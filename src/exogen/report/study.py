"""A study output directory, read once: the only input of the report.

Only the results table is required (``exogen.layout.StudyDir`` names every file): the
report says which of the others are absent instead of failing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.config.identity import check_identity
from exogen.errors import ConfigError, DataError, not_a_file
from exogen.layout import StudyDir


@dataclass(frozen=True)
class StudyOutputs:
    """Everything a report can show, as read from the study directory."""

    directory: Path
    results: pd.DataFrame
    trials: pd.DataFrame | None = None
    config_text: str | None = None
    config: dict[str, Any] | None = None
    provenance: dict[str, Any] | None = None
    summary: dict[str, Any] | None = None
    quality: list[dict[str, Any]] | None = None
    absent: list[str] = field(default_factory=list)


def load_study(directory: str | Path) -> StudyOutputs:
    """Read a study directory. A folder that is not a study's (missing, a file, no
    results table) is a usage error, ``ConfigError`` (exit 2, as ``exogen --help`` says);
    a study's damaged file is a ``DataError`` (exit 3)."""
    folder = StudyDir(Path(directory))
    if not folder.path.is_dir():
        raise ConfigError(
            f"{folder.path}: not a directory; pass the --out directory of `exogen study`"
        )
    if not folder.results.is_file():
        if folder.results.is_symlink() or folder.results.exists():  # "no results.parquet"
            raise DataError(not_a_file(folder.results), file=folder.results)
        raise ConfigError(
            f"{folder.path}: no {folder.results.name} here; is this the --out directory of "
            "`exogen study`?"
        )
    check_identity(folder)
    config = folder.read_config()
    values: dict[str, Any] = {
        "trials": folder.read_trials(),
        "config_text": config[0] if config else None,
        "config": config[1] if config else None,
        "provenance": folder.read_provenance(),
        "summary": folder.read_summary(),
        "quality": folder.read_quality(),
    }
    optional = {
        "trials": folder.trials,
        "config": folder.config,
        "provenance": folder.provenance,
        "summary": folder.summary_json,
    }
    absent = [path.name for key, path in optional.items() if values[key] is None]
    return StudyOutputs(folder.path, folder.read_results(), absent=absent, **values)
