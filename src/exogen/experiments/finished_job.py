"""A main job that is finished already: the record that lets ``exogen study`` answer a rerun
of the same command from the folder, without loading the data or a unit.

A rerun with every unit reused still read every recording, built every sample set and
checked every unit file (several seconds on PeARL); its outputs were the same bytes.
After a main job, ``OUT/finished.json`` records the *job key* (the sha256 of the resolved
config, the options that change an output, the dataset's provenance, the code of every
exogen module and the numerical libraries' versions) and the sha256 of every file the job
wrote. A later run whose key is the same and whose files all still have those checksums
is that job finished: nothing is computed or written. Anything else (a field, the data's
provenance, a line of exogen's code, a library version, an edited or missing output)
runs the job as before, which reuses what units it can. A job stopped half-way, or one of
another config forced into the folder, changes or removes an output the record lists, so
the record no longer holds (it is rewritten when a job finishes).

The dataset's provenance is what a unit key already trusts: PeARL's published checksums
(each file is verified against them whenever it is read), the synthetic dataset's seed and
parameters; a folder dataset's files are hashed anew (its checksum cache trusts a file's
size and time, and a finished job reads no file that would find an edit out).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.atomic import write_atomic
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig
from exogen.data.registry import DatasetSource
from exogen.store.identity import PACKAGE, installed_code_identity, library_versions, module_files
from exogen.store.unit_store import canonical_text
from exogen.version import __version__

#: the record's name in the study folder
RECORD = "finished.json"
#: the folders of a study folder that are not the job's outputs: the unit store (its
#: files are checked when read), and what other commands add (the report, ...)
NOT_OUTPUTS = frozenset({"units", "report", "sensitivity", "plan"})


def job_key(config: StudyConfig, options: RunOptions, source: DatasetSource) -> str:
    """The sha256 of what decides every output of the main job (see the module)."""
    out = options.output_dir(config).resolve()
    described = {
        "config": config.model_dump(mode="json"),
        "out": str(out),
        "unit_store": str(options.unit_store_dir(config).resolve()),
        "csv": options.csv,
        "dataset": _data_as_they_are(source),
        "exogen": __version__,
        "code": installed_code_identity(tuple(sorted(module_files(PACKAGE)))),
        "libraries": library_versions(),
    }
    return hashlib.sha256(canonical_text(described).encode("utf-8")).hexdigest()


def _data_as_they_are(source: DatasetSource) -> dict[str, Any]:
    """The dataset's provenance, a folder dataset's files hashed now: its checksums come
    from a cache keyed by each file's size and time, which a file edited with its time put
    back deceives (reading the file finds it out; a finished job reads none, so it hashes
    them here)."""
    provenance = source.provenance()
    files, root = provenance.get("sha256"), provenance.get("path")
    if getattr(source, "identified_by_content", False) and isinstance(files, Mapping) and root:
        provenance = {**provenance, "sha256": {name: _sha256(Path(root) / name) for name in files}}
    return provenance


def output_checksums(out: Path) -> dict[str, str]:
    """The sha256 of every file the job wrote under ``out``, by path relative to it
    (hidden files, the lock and temporary names, are not outputs)."""
    found = {}
    for folder, subfolders, names in os.walk(out):
        here = Path(folder)
        if here == out:
            subfolders[:] = [name for name in subfolders if name not in NOT_OUTPUTS]
        subfolders[:] = [name for name in subfolders if name != "units"]
        for name in names:
            if not name.startswith(".") and not (here == out and name == RECORD):
                path = here / name
                found[path.relative_to(out).as_posix()] = _sha256(path)
    return found


def _sha256(path: Path) -> str:
    with open(path, "rb") as handle:
        return hashlib.file_digest(handle, "sha256").hexdigest()


def record_finished(out: Path, key: str) -> None:
    """Write ``OUT/finished.json``: ``key`` and the checksums of the job's outputs."""
    body = {"key": key, "files": output_checksums(out)}
    write_atomic(out / RECORD, json.dumps(body, indent=1, sort_keys=True).encode("utf-8"))


def finished_summary(out: Path, key: str) -> dict[str, Any] | None:
    """The summary of the job finished in ``out`` under ``key``, or None when the record
    is missing, unreadable, of another key, or any output it lists changed."""
    try:
        record = json.loads((out / RECORD).read_text(encoding="utf-8"))
        if not isinstance(record, Mapping) or record.get("key") != key:
            return None
        files = record["files"]
        if any(_sha256(out / name) != digest for name, digest in files.items()):
            return None
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return summary if isinstance(summary, dict) and "summary.json" in files else None


def as_rerun(summary: Mapping[str, Any], wall_seconds: float) -> dict[str, Any]:
    """``summary`` as this rerun states it: every unit reused, none computed, its own
    wall time (the folder's summary.json keeps the run that computed it)."""
    units = summary.get("units", {})
    total = int(units.get("computed", 0)) + int(units.get("reused", 0))
    reused = {"computed": 0, "reused": total, "recomputed": 0, "recomputed_because": {}}
    return {**summary, "units": reused, "wall_seconds": wall_seconds}
