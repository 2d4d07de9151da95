"""A study output directory, read once: the only input of the report.

``exogen study --out DIR`` writes ``results.parquet`` (the results contract),
``trials.parquet`` (Fig. 3 data), ``config.yaml``, ``provenance.json``, ``summary.json``
and, optionally, ``quality.json``. Only the results table is required: the report says
which of the others are absent instead of failing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from exogen.errors import DataError
from exogen.evaluation.results import read_results

RESULTS_FILE = "results.parquet"
TRIALS_FILE = "trials.parquet"
CONFIG_FILE = "config.yaml"
PROVENANCE_FILE = "provenance.json"
SUMMARY_FILE = "summary.json"
QUALITY_FILE = "quality.json"

TRIAL_COLUMNS = ("participant", "task", "trial", "point", "column", "value")
QUALITY_FIELDS = ("severity", "file", "column", "check", "message")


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


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise DataError(f"not valid JSON ({exc.msg}, line {exc.lineno})", file=path) from None


def _mapping(path: Path, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise DataError(
            f"expected a mapping at the top level, found {type(value).__name__}", file=path
        )
    return value


def read_trials(path: Path) -> pd.DataFrame:
    """The Fig. 3 long table, with its columns checked."""
    trials = pd.read_parquet(path)
    missing = [c for c in TRIAL_COLUMNS if c not in trials.columns]
    if missing:
        raise DataError(
            f"missing trial column(s) {missing}; expected {list(TRIAL_COLUMNS)}",
            file=path,
            column=missing[0],
        )
    return trials


def read_quality(path: Path) -> list[dict[str, Any]]:
    """Data-quality findings: a list of objects with the fields of ``QUALITY_FIELDS``."""
    findings = _json(path)
    if not isinstance(findings, list):
        raise DataError("expected a list of findings", file=path)
    for row, finding in enumerate(findings):
        missing = [f for f in QUALITY_FIELDS if not isinstance(finding, dict) or f not in finding]
        if missing:
            raise DataError(
                f"finding lacks field(s) {missing}; each needs {list(QUALITY_FIELDS)}",
                file=path,
                column=missing[0],
                row=row,
            )
    return findings


def load_study(directory: str | Path) -> StudyOutputs:
    """Read a study directory; a missing directory or results table is a ``DataError``."""
    directory = Path(directory)
    if not directory.is_dir():
        raise DataError(
            "not a directory; pass the --out directory of `exogen study`", file=directory
        )
    results_path = directory / RESULTS_FILE
    if not results_path.is_file():
        raise DataError(
            f"no {RESULTS_FILE} here; is this the --out directory of `exogen study`?",
            file=directory,
        )
    absent = []
    values: dict[str, Any] = {}
    trials_path = directory / TRIALS_FILE
    if trials_path.is_file():
        values["trials"] = read_trials(trials_path)
    else:
        absent.append(TRIALS_FILE)
    config_path = directory / CONFIG_FILE
    if config_path.is_file():
        values["config_text"] = config_path.read_text(encoding="utf-8")
        try:
            parsed = yaml.safe_load(values["config_text"]) or {}
        except yaml.YAMLError as exc:
            raise DataError(f"not valid YAML: {exc}", file=config_path) from None
        values["config"] = _mapping(config_path, parsed)
    else:
        absent.append(CONFIG_FILE)
    for name, key in ((PROVENANCE_FILE, "provenance"), (SUMMARY_FILE, "summary")):
        path = directory / name
        if path.is_file():
            values[key] = _mapping(path, _json(path))
        else:
            absent.append(name)
    quality_path = directory / QUALITY_FILE
    if quality_path.is_file():
        values["quality"] = read_quality(quality_path)
    return StudyOutputs(directory, read_results(results_path), absent=absent, **values)
