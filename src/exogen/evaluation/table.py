"""Finished unit records -> the tidy results table and the tuning table."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from exogen.evaluation.metrics import ErrorStats
from exogen.evaluation.units import FitUnit, TuneUnit
from exogen.results import ALL_OUTPUTS, RESULT_COLUMNS


def unit_rows(unit: FitUnit, record: Mapping[str, Any], averaging: str) -> list[tuple]:
    """The results-table rows (``RESULT_COLUMNS``) of one finished fit unit."""
    head = (unit.participant, unit.algorithm, unit.home_task, unit.fold)
    outputs = record["outputs"]
    rows: list[tuple] = [(*head, unit.home_task, ALL_OUTPUTS, "fit_seconds", record["fit_seconds"])]
    for task in unit.test_tasks:
        scores = record["tests"][task]
        stats = ErrorStats.from_dict(scores)
        r2, rmse, mae = stats.r2(), stats.rmse(), stats.mae()
        for j, output in enumerate(outputs):
            rows.append((*head, task, output, "r2", float(r2[j])))
            rows.append((*head, task, output, "rmse", float(rmse[j])))
            rows.append((*head, task, output, "mae", float(mae[j])))
        rows.append((*head, task, ALL_OUTPUTS, "r2", stats.r2_average(averaging)))
        rows.append((*head, task, ALL_OUTPUTS, "rmse", float(np.mean(rmse))))
        rows.append((*head, task, ALL_OUTPUTS, "mae", float(np.mean(mae))))
        rows.append((*head, task, ALL_OUTPUTS, "predict_seconds", scores["predict_seconds"]))
    return rows


def results_table(units: Sequence[FitUnit], records: Mapping[str, Mapping], averaging: str):
    """The tidy long table of every unit, in plan order."""
    rows = [row for unit in units for row in unit_rows(unit, records[unit.key], averaging)]
    table = pd.DataFrame.from_records(rows, columns=list(RESULT_COLUMNS))
    table["participant"] = table["participant"].astype("int64")
    table["fold"] = table["fold"].astype("int64")
    table["value"] = table["value"].astype("float64")
    return table


def tuning_table(units: Sequence[TuneUnit], records: Mapping[str, Mapping]) -> pd.DataFrame:
    """One row per tuning candidate: its inner-CV R^2 and whether it was chosen."""
    rows = []
    for unit in units:
        record = records[unit.key]
        for candidate in record["candidates"]:
            rows.append(
                {
                    "participant": unit.participant,
                    "algorithm": unit.algorithm,
                    "home_task": unit.home_task,
                    "params": json.dumps(candidate["params"], sort_keys=True),
                    "inner_r2": candidate["inner_r2"],
                    "chosen": candidate["params"] == record["chosen"],
                }
            )
    columns = ["participant", "algorithm", "home_task", "params", "inner_r2", "chosen"]
    return pd.DataFrame(rows, columns=columns)
