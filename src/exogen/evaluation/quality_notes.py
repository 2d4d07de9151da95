"""What a study must say about its data: the quality findings of the files it used, and
which input channels the guarded scaler left unscaled.

A near-constant channel in a home task (participant 3's biceps effort) would, once
standardized, put other tasks' rows thousands of standard deviations away; the scaler
only centres such a channel (``exogen.models.scaling``), and the summary names every
(participant, home task, channel) where that happened, so no number hides it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.atomic import write_atomic
from exogen.data.quality import assess_frames, findings_to_json

QUALITY_FILE = "quality.json"


def record_quality(frames: Mapping[tuple[int, str], pd.DataFrame], out: Path) -> dict[str, Any]:
    """Assess the frames a study uses, write ``OUT/quality.json``, return counts and path."""
    findings = assess_frames(frames)
    path = out / QUALITY_FILE
    write_atomic(path, findings_to_json(findings).encode("utf-8"))
    counts = Counter(str(finding.severity) for finding in findings)
    return {
        "counts": {severity: counts.get(severity, 0) for severity in ("error", "warning", "info")},
        "path": str(path),
    }


def quality_line(quality: Mapping[str, Any]) -> str:
    """One line: how many findings, and where to read them."""
    counts = quality["counts"]
    return (
        f"Data quality of the files used: {counts['error']} error(s), {counts['warning']} "
        f"warning(s), {counts['info']} info ({quality['path']}; `exogen data quality` "
        "explains each)"
    )


def unscaled_notes(fits: Sequence[tuple[int, str, Mapping[str, Any]]]) -> list[str]:
    """Per channel, the (participant: home tasks) where it was only centred.

    ``fits`` are (participant, home task, fit record) triples; a record lists the channels
    its scaler left unscaled under ``unscaled_inputs``."""
    where: dict[str, dict[int, set[str]]] = {}
    for participant, home_task, record in fits:
        for column in record.get("unscaled_inputs", []):
            where.setdefault(column, {}).setdefault(participant, set()).add(home_task)
    return [
        f"{column}: near-constant in the training fold, centred but not divided by its "
        "standard deviation, for "
        + "; ".join(
            f"participant {participant} (home tasks {', '.join(sorted(tasks))})"
            for participant, tasks in sorted(by_participant.items())
        )
        for column, by_participant in sorted(where.items())
    ]
