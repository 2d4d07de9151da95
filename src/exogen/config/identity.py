"""The identity of a study folder, and the check that its files are of one study.

The identity is the sha256 of the study fields of ``config.yaml`` as written (its run
options, such as ``n_jobs`` or ``out``, left out: a rerun with other options, or a moved
folder, is the same study), taken from the YAML itself rather than through
``StudyConfig``, so that a field added to a later exogen does not change the identity of
a folder written before. A study records it in ``results.parquet`` (key-value metadata),
``summary.json`` and ``summary.md``, and a plan or a sensitivity grid in its record, so
that files of two studies (one copied in, the config edited, a forced study stopped
while it wrote its files, a plan left from the study a forced run replaced) are told
apart before a report shows them side by side.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from exogen.config.run_options import RUN_FIELDS
from exogen.errors import DataError
from exogen.layout import MARKDOWN_IDENTITY, StudyDir, read_text
from exogen.parquet import parquet_metadata
from exogen.results import STUDY_KEY


def study_identity(folder: StudyDir) -> str | None:
    """The folder's study identity, None without a ``config.yaml``."""
    config = folder.read_config()
    if config is None:
        return None
    science = {k: v for k, v in config[1].items() if k not in RUN_FIELDS}
    canonical = json.dumps(science, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def check_identity(folder: StudyDir) -> None:
    """Refuse (``DataError`` naming the files) a folder whose results table or summary
    records another study than its config. A file that records none (written before
    studies had an identity) is not compared."""
    identity = study_identity(folder)
    if identity is None:
        return
    recorded = {
        folder.results: parquet_metadata(folder.results).get(STUDY_KEY),
        folder.summary_json: (folder.read_summary() or {}).get("study"),
        folder.summary_md: _markdown_identity(folder.summary_md),
    }
    for path, found in recorded.items():
        if found is not None and found != identity:
            raise DataError(
                f"{path.name} records study {str(found)[:12]}, but {folder.config.name} "
                f"is study {identity[:12]}: the files are not of one study (one copied from "
                "another study, the config edited, or a study stopped while it wrote them); "
                "run the study again",
                file=folder.path,
            )


def check_derived(folder: StudyDir, record_path: Path, recorded: object) -> None:
    """Refuse a plan or grid record computed from another study than the folder's
    (``recorded``: its ``study_id``; None: written before records had one)."""
    identity = study_identity(folder)
    if recorded is not None and identity is not None and recorded != identity:
        raise DataError(
            f"{record_path.relative_to(folder.path).as_posix()} was computed from study "
            f"{str(recorded)[:12]}, but {folder.config.name} is study {identity[:12]}: run "
            f"`exogen {record_path.parent.name}` again for this study",
            file=folder.path,
        )


def _markdown_identity(path: Path) -> str | None:
    """The identity ``summary.md`` names, None without it (or without the file)."""
    if not path.is_file():
        return None
    for line in read_text(path).splitlines():
        if line.startswith(MARKDOWN_IDENTITY):
            return line[len(MARKDOWN_IDENTITY) :].strip()
    return None
