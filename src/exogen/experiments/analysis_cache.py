"""A study's summary analyses, kept in its unit store for the next run of the study.

The summary's analyses (``exogen.analysis.summary.summary_analyses``: the headline
scores, the skill tables and the unseen-task skill with their bootstrap intervals, the
rank test, the trust tables) are a function of the results table's rows averaged over
the outputs, the resampling, the analysis code and the numerical libraries alone. A
rerun whose every unit is reused builds the same table, so they are kept under the
sha256 of all four (``<unit store>/analyses/<key[:2]>/<key>.json``, one file per key,
written atomically) and read back rather than computed again. A changed table (a unit
recomputed, or another unit), another resampling, an edited module of the analyses'
imports (``exogen.store.identity``) or another version of exogen or of a numerical
library gives another key. A file that does not hold its key and the checksum of its
content (damaged, edited) is ignored, and the analyses computed and written again.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.analysis.summary import summary_analyses, summary_rows
from exogen.analysis.uncertainty import Resampling
from exogen.atomic import write_atomic
from exogen.data.digest import frame_digest
from exogen.store.identity import code_entry
from exogen.store.unit_store import checksum, key_of_canonical

#: the module whose imports compute the analyses (their code is in the key)
ROOTS = ("exogen.analysis.summary",)
#: the store's folder of analyses
FOLDER = "analyses"


def cached_analyses(
    store: Path, results: pd.DataFrame, resampling: Resampling | None
) -> dict[str, Any]:
    """``summary_analyses(results, resampling)``, read from ``store`` when a run before
    computed them from the same rows, code and libraries, else computed and kept there."""
    rows = summary_rows(results)
    key = analyses_key(rows, resampling)
    path = store / FOLDER / key[:2] / f"{key}.json"
    kept = _read(path, key)
    if kept is not None:
        return kept
    # as JSON gives them back, so that a run that computes them and one that reads them
    # hold the same values
    analyses = json.loads(json.dumps(summary_analyses(rows, resampling)))
    body: dict[str, Any] = {"key": key, "analyses": analyses}
    body["checksum"] = checksum(body)
    write_atomic(path, json.dumps(body).encode("utf-8"), durable=False)
    return analyses


def analyses_key(rows: pd.DataFrame, resampling: Resampling | None) -> str:
    """The sha256 of what the analyses of ``rows`` (``summary_rows``) follow from."""
    return key_of_canonical(
        {
            "rows": frame_digest(rows),
            "resampling": None if resampling is None else dataclasses.asdict(resampling),
            "code": code_entry(ROOTS),
        }
    )


def _read(path: Path, key: str) -> dict[str, Any] | None:
    """The analyses kept at ``path``, or None (no file, or one that fails its checks)."""
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(body, dict) or body.get("key") != key:
        return None
    if body.get("checksum") != checksum(body) or not isinstance(body.get("analyses"), dict):
        return None
    return body["analyses"]
