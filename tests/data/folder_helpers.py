"""Crafted Processed-schema frames, and small folders of them, for the data tests."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from exogen.data.schema import CANONICAL_TO_PROCESSED, PROCESSED_COLUMNS, PROCESSED_TO_CANONICAL

THRESHOLDS = ("Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T")
DELTAS = ("del_psi_gyro_E", "del_gyro_z_deg_E", "del_psi_gyro_H", "del_gyro_z_deg_H")


def with_deltas(raw: pd.DataFrame, starts: tuple[int, ...] = (0,)) -> pd.DataFrame:
    """``raw`` with each backward delta the change of its signal since the row before, as
    a recording's are, and NaN on the rows that start a recording (``starts``)."""
    raw = raw.copy()
    recording = np.cumsum(np.isin(np.arange(len(raw)), starts))
    for delta in DELTAS:
        state = PROCESSED_TO_CANONICAL[delta].removesuffix("_backward_delta")
        change = raw[CANONICAL_TO_PROCESSED[state]].diff()
        raw[delta] = change.where(pd.Series(recording).diff().fillna(1).to_numpy() == 0)
    return raw


def processed_frame(n_rows: int = 12, seed: int = 0) -> pd.DataFrame:
    """A valid Processed-schema frame: random signals, thresholds 50 then 45, backward
    deltas the changes of their signals, NaN on row 0 only (one recording)."""
    rng = np.random.default_rng(seed)
    raw = pd.DataFrame({c: rng.normal(scale=10.0, size=n_rows) for c in PROCESSED_COLUMNS})
    for column in THRESHOLDS:
        raw[column] = np.where(np.arange(n_rows) < n_rows // 2, 50, 45)
    return with_deltas(raw)


def crafted(n_rows: int = 6, join_at: int | None = 3, threshold_change_at: int | None = 2):
    """A tiny Processed-schema frame: deltas NaN at row 0 (and at ``join_at``)."""
    rng = np.random.default_rng(0)
    data = {column: rng.normal(size=n_rows) for column in PROCESSED_COLUMNS}
    for column in ("Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T"):
        data[column] = np.full(n_rows, 50.0)
        if threshold_change_at is not None:
            data[column][threshold_change_at:] = 45.0
    return with_deltas(pd.DataFrame(data), (0,) if join_at is None else (0, join_at))


def write_csv(raw: pd.DataFrame, path: Path, **options) -> Path:
    """``raw`` as a CSV with the unnamed row-index column, as published."""
    path.parent.mkdir(parents=True, exist_ok=True)
    raw.to_csv(path, **options)
    return path


def processed_folder(root: Path, participants=(1, 2), tasks=("H", "V"), n_rows=12) -> Path:
    """``root/participant<N>/Processed_data_<TASK>.csv`` of crafted frames."""
    for i, participant in enumerate(participants):
        for j, task in enumerate(tasks):
            path = root / f"participant{participant}" / f"Processed_data_{task}.csv"
            write_csv(processed_frame(n_rows, seed=10 * i + j), path)
    return root


def describe(root: Path, description: dict) -> Path:
    """Write ``root/exogen-dataset.yaml``."""
    path = root / "exogen-dataset.yaml"
    path.write_text(yaml.safe_dump(description, sort_keys=False), encoding="utf-8")
    return path


def hashes(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root`` (to check that nothing was modified)."""
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def ridge_study(root: Path, config: Path) -> Path:
    """``config``: a study of ridge on every sample of the folder ``root``, in this
    process."""
    body = {
        "dataset": {"name": "folder", "params": {"path": str(root)}},
        "algorithms": ["ridge"],
        "selection": {"kind": "all"},
        "n_jobs": 1,
    }
    config.write_text(yaml.safe_dump(body))
    return config
