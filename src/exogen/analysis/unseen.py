"""The headline a clinic needs: does a model beat naive extrapolation on a task it never saw?

The unseen cells (``exogen.results.unseen_rows``: a task the training set left out, or
another participant's recordings) of the skill against each reference, grouped by what
the models were trained on (``exogen.results.training_kind``: ``one task``, ``5 tasks``,
``other participants, 6 tasks``, ``one task + 50 shots``), so that a study of
leave-one-task-out training reports its 18 cells of the left-out task and nothing else.
A cell is one (participant, training set, test task)'s fold mean
(``exogen.analysis.forecast.skill_cells``); the median, mean, share above 0 and count are
over the cells of every participant, the interval of the median the bootstrap of
``exogen.analysis.uncertainty`` (participants, then the folds of each training set).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from exogen.analysis.forecast import (
    REFERENCES,
    ROUNDING,
    skill_cells,
    skill_rows,
)
from exogen.analysis.matrices import algorithms
from exogen.analysis.uncertainty import Resampling, cell_bootstrap, pooled_median
from exogen.results import KIND_COLUMNS, training_kind

KEYS = ["algorithm", "prediction", "horizon", "reference", *KIND_COLUMNS, "shots"]
COLUMNS = [*KEYS, "median", "mean", "positive_share", "cells", "median_low", "median_high"]
#: the bootstrap cells: the keys of one participant's cell, and what groups them
BOOT_KEYS = ["algorithm", "home_task", "test_task", "shots", "training"]
#: what names one median of the table (the training label holds its shots)
INTERVAL_KEYS = ["algorithm", "prediction", "horizon", "reference", "training"]


def unseen_task_skill(results: pd.DataFrame, resampling: Resampling | None = None) -> pd.DataFrame:
    """Per algorithm, prediction kind, horizon, reference and training kind: the
    ``median``, ``mean``, ``positive_share`` (above 0 beyond rounding) and number of the
    unseen skill cells, and with ``resampling`` the interval of the median
    (``median_low``, ``median_high``; NaN without). A reference against itself (skill 0
    by construction) is left out. No rows, with the columns, without skill rows."""
    frames = [skill_cells(results, r).assign(reference=r) for r in REFERENCES]
    frames = [frame for frame in frames if not frame.empty]
    if not frames:
        return pd.DataFrame(columns=COLUMNS)
    cells = pd.concat(frames, ignore_index=True)
    cells = cells[cells["unseen"].astype(bool) & (cells["algorithm"] != cells["reference"])]
    if cells.empty:
        return pd.DataFrame(columns=COLUMNS)
    cells = cells.assign(positive=cells["value"] > ROUNDING)
    table = (
        cells.groupby(KEYS, sort=False)
        .agg(
            median=("value", "median"),
            mean=("value", "mean"),
            positive_share=("positive", "mean"),
            cells=("value", "count"),
        )
        .reset_index()
    )
    bounds = _intervals(results, resampling) if resampling is not None else None
    if bounds is None:
        table = table.assign(median_low=np.nan, median_high=np.nan)
    else:
        table = table.merge(bounds, on=INTERVAL_KEYS, how="left")
    return _ordered(table, algorithms(cells))[COLUMNS]


def _intervals(results: pd.DataFrame, resampling: Resampling) -> pd.DataFrame:
    """The bootstrap interval of each median of ``unseen_task_skill``: per reference,
    prediction kind and horizon one bootstrap, every algorithm and kind on its resamples."""
    records = []
    for reference in REFERENCES:
        rows = skill_rows(results, reference)
        rows = rows[rows["unseen"].astype(bool) & (rows["algorithm"] != reference)]
        rows = rows.assign(training=training_kind(rows)["training"])
        for (prediction, horizon), group in rows.groupby(["prediction", "horizon"]):
            boot = cell_bootstrap(group, BOOT_KEYS, ["home_task"], resampling)
            for algorithm, kind in boot.cells[["algorithm", "training"]].drop_duplicates().values:
                where = (boot.cells["algorithm"] == algorithm) & (boot.cells["training"] == kind)
                interval = boot.interval(pooled_median, where.to_numpy())
                records.append(
                    {"algorithm": algorithm, "prediction": prediction, "horizon": horizon}
                    | {"reference": reference, "training": kind}
                    | {"median_low": interval.low, "median_high": interval.high}
                )
    return pd.DataFrame.from_records(records, columns=[*INTERVAL_KEYS, "median_low", "median_high"])


def _ordered(table: pd.DataFrame, algorithm_order: list[str]) -> pd.DataFrame:
    """Training kinds from the most tasks (own participant first), then the algorithms
    (``matrices.algorithms``), prediction kinds (direct first), horizons, references."""
    position = {name: i for i, name in enumerate(algorithm_order)}
    keys = pd.DataFrame(
        {
            "k": table["other_participants"].astype(int),
            "s": table["shots"],
            "n": -table["n_train_tasks"],
            "a": table["algorithm"].map(position),
            "p": (table["prediction"] != "direct").astype(int),
            "h": table["horizon"],
            "r": table["reference"].map({r: i for i, r in enumerate(REFERENCES)}),
        }
    )
    order = keys.sort_values(list(keys.columns), kind="stable").index
    return table.loc[order].reset_index(drop=True)


def unseen_records(table: pd.DataFrame) -> list[dict[str, Any]]:
    """``unseen_task_skill`` as plain values (``summary.json``'s ``unseen_task_skill``)."""
    records = []
    for record in table.to_dict(orient="records"):
        plain: dict[str, Any] = {}
        for key, value in record.items():
            value = value.item() if hasattr(value, "item") else value
            plain[key] = None if isinstance(value, float) and np.isnan(value) else value
        records.append(plain)
    return records
