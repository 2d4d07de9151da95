"""Well-formed Model-file lines with made-up values, and the file that holds them, for
the tests of every reader of Model files."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from exogen.data.model_files import NUMERIC_COLUMNS, REQUIRED_COLUMNS, THRESHOLD_COLUMNS

NAME = "Model_data_20240102-030405_LeftFootRightEye.csv"


def synthetic_lines(n: int) -> list[list[str]]:
    """``n`` well-formed lines with made-up values (never real data)."""
    lines = []
    for k in range(n):
        values = {name: f"{0.5 * k + i:.6f}" for i, name in enumerate(NUMERIC_COLUMNS)}
        values["time"] = f"{100.0 + 0.05 * k:.6f}"
        values["time_H"] = f"{100.004 + 0.05 * k:.6f}"
        for name in THRESHOLD_COLUMNS:
            values[name] = str(50 - 5 * (k // 3))
        values["gyro_z_E"] = repr(0.1 * float(np.sin(k)))
        values["device_type"], values["device_type_H"] = "E", "H"
        lines.append([values[name] for name in REQUIRED_COLUMNS])
    return lines


def write(path: Path, lines: list[list[str]], header: list[str] | None = None) -> Path:
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(list(REQUIRED_COLUMNS) if header is None else header)
        writer.writerows(lines)
    return path
