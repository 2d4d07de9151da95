"""The tidy results table: the contract between the study and everything after it.

One row per (participant, algorithm, home task, fold, test task, output, metric). The
diagonal cells (``test_task == home_task``) hold the held-out fold's score; off-diagonal
cells hold the fold model's score on the whole other task. ``output`` is an output name,
or ``all`` for the score averaged over the outputs. Metrics: ``r2`` (percent, never
clipped), ``rmse``, ``mae``, ``fit_seconds``, ``predict_seconds`` (timings have output
``all``). Every figure, table and analysis is computed from this table alone.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from exogen.errors import DataError

RESULT_COLUMNS: tuple[str, ...] = (
    "participant",
    "algorithm",
    "home_task",
    "fold",
    "test_task",
    "output",
    "metric",
    "value",
)
METRICS: tuple[str, ...] = ("r2", "rmse", "mae", "fit_seconds", "predict_seconds")
ALL_OUTPUTS = "all"


def validate_results(table: pd.DataFrame, source: str | Path = "results table") -> pd.DataFrame:
    """Check that ``table`` has the result columns and known metrics; return it typed."""
    missing = [c for c in RESULT_COLUMNS if c not in table.columns]
    if missing:
        raise DataError(f"missing result column(s) {missing}", file=source, column=missing[0])
    unknown = sorted(set(table["metric"]) - set(METRICS))
    if unknown:
        raise DataError(f"unknown metric(s) {unknown}; valid: {list(METRICS)}", file=source)
    typed = table.copy()
    typed["participant"] = typed["participant"].astype("int64")
    typed["fold"] = typed["fold"].astype("int64")
    typed["value"] = typed["value"].astype("float64")
    for column in ("algorithm", "home_task", "test_task", "output", "metric"):
        typed[column] = typed[column].astype(str)
    return typed


def read_results(path: str | Path) -> pd.DataFrame:
    """Read a results table written as Parquet or CSV."""
    path = Path(path)
    if not path.is_file():
        raise DataError("no results table here", file=path)
    table = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    return validate_results(table, path)
