"""What a data-quality check reports: findings, their severity, the limits that decide
them, and the stable table and JSON forms a study or a CI job reads.

A finding is one fact about one file (or one participant) that changes a study's numbers
if nobody handles it. Severities:

- ``error``: the file is unusable (it fails to load); the CLI exits with status 2;
- ``warning``: the file loads, but a study that ignores this gets wrong or fragile numbers;
- ``info``: worth knowing, harmless once known.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields

import numpy as np
import pandas as pd

from exogen.data.quality_limits import Severity

Value = float | int | str | None


@dataclass(frozen=True)
class Finding:
    """One defect: where it is (participant, task, file, column, row) and what it means.

    ``row`` is the 0-based data row of the file (the loaded frame's ``row`` column);
    ``value`` is the check's measured number (see docs/data-quality.md), or the name of
    the column a duplicate copies; ``message`` is one line saying what it does to a study.
    """

    severity: Severity
    check: str
    participant: int | None
    task: str | None
    file: str | None
    column: str | None
    row: int | None
    value: Value
    message: str


#: the keys of every finding, in JSON and table order (the stable schema)
FINDING_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Finding))


@dataclass(frozen=True)
class Where:
    """The file a check is looking at; makes findings that carry its coordinates."""

    participant: int | None = None
    task: str | None = None
    file: str | None = None

    def finding(
        self,
        severity: Severity,
        check: str,
        message: str,
        *,
        column: str | None = None,
        row: int | None = None,
        value: Value | np.generic = None,
    ) -> Finding:
        return Finding(
            severity=severity,
            check=check,
            participant=self.participant,
            task=self.task,
            file=self.file,
            column=column,
            row=None if row is None else int(row),
            value=_plain(value),
            message=message,
        )


def _plain(value: Value | np.generic) -> Value:
    """A JSON-safe scalar: numpy scalars become Python ones, non-finite floats None.

    A numpy scalar that is no number or text (a date, a complex) would break the JSON
    schema, so it is refused here, where the check that made it is still on the stack."""
    plain = value.item() if isinstance(value, np.generic) else value
    if plain is not None and not isinstance(plain, float | int | str):
        raise TypeError(f"a finding's value must be a number, a text or None, got {plain!r}")
    if isinstance(plain, float) and not math.isfinite(plain):
        return None
    return plain


def worst_severity(findings: list[Finding]) -> Severity | None:
    return max((f.severity for f in findings), key=lambda s: s.rank, default=None)


def findings_to_frame(findings: list[Finding]) -> pd.DataFrame:
    """One row per finding, the columns of ``FINDING_FIELDS`` (also when empty)."""
    records = [_record(f) for f in findings]
    return pd.DataFrame.from_records(records, columns=list(FINDING_FIELDS))


def findings_to_json(findings: list[Finding], *, indent: int | None = 2) -> str:
    """A JSON array of objects with exactly the keys of ``FINDING_FIELDS`` (strict JSON)."""
    return json.dumps([_record(f) for f in findings], indent=indent, allow_nan=False)


def _record(finding: Finding) -> dict[str, Value]:
    record = asdict(finding)
    record["severity"] = str(finding.severity)
    return record
