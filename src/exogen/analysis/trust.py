"""Can a prediction on a new task be trusted? Coverage, width and the OOD flag by cell.

A study with ``intervals`` (``exogen.evaluation.conformal``) has, per cell and level,
``coverage_<level>`` (the share of the test samples inside the interval) and
``interval_width_<level>``, and ``ood_share`` (the share flagged as unlike the training
inputs) and ``ood_auroc`` (how well the OOD score ranks the large errors first,
``exogen.evaluation.ood``). A cell is one (participant, algorithm, training set, test
task, horizon, prediction)'s fold mean (``exogen.analysis.forecast.metric_cells``),
*seen* or *unseen* as ``exogen.results.unseen_rows`` decides; rows with shots are left
out. The calibration promises the level on the seen cells (exchangeable samples within a
task); on the unseen cells the coverage is what it is measured to be.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from exogen.analysis.forecast import CELL_CONTEXT, SKILL_CELL_KEYS, metric_cells

KEYS = ["algorithm", "prediction", "horizon"]
CELL_KEYS = [*SKILL_CELL_KEYS, *CELL_CONTEXT]
COVERAGE_COLUMNS = [
    *KEYS,
    "level",
    "seen_coverage",
    "seen_cells",
    "unseen_coverage",
    "unseen_coverage_min",
    "unseen_below",
    "unseen_cells",
    "seen_width",
    "unseen_width",
]
OOD_COLUMNS = [*KEYS, "seen_flagged", "unseen_flagged", "unseen_auroc", "auroc_cells"]
#: an unseen cell covering less than its level minus this is counted as under-covering
UNDER_COVERAGE = 0.05
TASK_COLUMNS = [*KEYS, "level", "test_task", "coverage", "lowest", "cells"]
#: how many of the lowest-covering unseen cells the report names
WORST_CELLS = 5
WORST_COLUMNS = [
    "participant",
    "algorithm",
    "train_tasks",
    "test_task",
    "prediction",
    "horizon",
    "level",
    "coverage",
]
DIFFICULTY_COLUMNS = [*KEYS, "unseen_auroc", "unseen_auroc_min", "cells"]


def interval_levels(results: pd.DataFrame) -> list[str]:
    """The levels the table has coverage rows of, as named in the metrics, ascending."""
    metrics = results["metric"].unique()
    return sorted(
        {m.removeprefix("coverage_") for m in metrics if m.startswith("coverage_")}, key=float
    )


def _cells(results: pd.DataFrame, metric: str) -> pd.DataFrame:
    cells = metric_cells(results, metric)
    return cells[cells["shots"] == 0] if not cells.empty else cells


def coverage_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon, level): the median coverage of the seen and
    of the unseen cells, the lowest unseen one, the share of unseen cells below
    ``level - UNDER_COVERAGE``, the cell counts and the median widths (mean over the
    outputs, in their units). No rows (with the columns) without coverage rows."""
    frames = []
    for level in interval_levels(results):
        coverage = _cells(results, f"coverage_{level}")
        width = _cells(results, f"interval_width_{level}").rename(columns={"value": "width"})
        cells = coverage.merge(width[[*CELL_KEYS, "width"]], on=CELL_KEYS).assign(level=level)
        cells = cells.assign(below=cells["value"] < float(level) - UNDER_COVERAGE)
        frames.append(_by_seen(cells))
    if not frames:
        return pd.DataFrame(columns=COVERAGE_COLUMNS)
    return pd.concat(frames, ignore_index=True)[COVERAGE_COLUMNS]


def _by_seen(cells: pd.DataFrame) -> pd.DataFrame:
    """One level's cells summarised per key, seen and unseen side by side."""
    keys = [*KEYS, "level"]
    seen = cells[~cells["unseen"].astype(bool)].groupby(keys, sort=False)
    unseen = cells[cells["unseen"].astype(bool)].groupby(keys, sort=False)
    table = pd.concat(
        [
            seen["value"].median().rename("seen_coverage"),
            seen["value"].count().rename("seen_cells"),
            unseen["value"].median().rename("unseen_coverage"),
            unseen["value"].min().rename("unseen_coverage_min"),
            unseen["below"].mean().rename("unseen_below"),
            unseen["value"].count().rename("unseen_cells"),
            seen["width"].median().rename("seen_width"),
            unseen["width"].median().rename("unseen_width"),
        ],
        axis=1,
    )
    counts = ["seen_cells", "unseen_cells"]
    table[counts] = table[counts].fillna(0).astype("int64")
    return table.reset_index()


def ood_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon): the mean share of samples flagged on the
    seen and on the unseen cells, and the median AUROC of the OOD score for the large
    errors over the unseen cells where it is defined (``auroc_cells`` of them)."""
    flagged = _cells(results, "ood_share")
    auroc = _cells(results, "ood_auroc")
    if flagged.empty:
        return pd.DataFrame(columns=OOD_COLUMNS)
    unseen = flagged["unseen"].astype(bool)
    defined = auroc[auroc["unseen"].astype(bool) & np.isfinite(auroc["value"].astype(float))]
    table = pd.concat(
        [
            flagged[~unseen].groupby(KEYS, sort=False)["value"].mean().rename("seen_flagged"),
            flagged[unseen].groupby(KEYS, sort=False)["value"].mean().rename("unseen_flagged"),
            defined.groupby(KEYS, sort=False)["value"].median().rename("unseen_auroc"),
            defined.groupby(KEYS, sort=False)["value"].count().rename("auroc_cells"),
        ],
        axis=1,
    )
    table["auroc_cells"] = table["auroc_cells"].fillna(0).astype("int64")
    return table.reset_index()[OOD_COLUMNS]


def task_coverage_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon, test task), at the highest level: the median
    coverage of the unseen cells of that task (over participants and training sets), the
    lowest, and how many cells; the tasks that break the intervals first. No rows (with
    the columns) without coverage rows."""
    levels = interval_levels(results)
    if not levels:
        return pd.DataFrame(columns=TASK_COLUMNS)
    cells = _cells(results, f"coverage_{levels[-1]}")
    unseen = cells[cells["unseen"].astype(bool)]
    grouped = unseen.groupby([*KEYS, "test_task"], sort=False)["value"]
    table = grouped.agg(coverage="median", lowest="min", cells="count").reset_index()
    return table.assign(level=levels[-1])[TASK_COLUMNS]


def worst_cells(results: pd.DataFrame, count: int = WORST_CELLS) -> pd.DataFrame:
    """The ``count`` unseen cells covering least at the highest level, lowest first: who
    (participant, training tasks) and what (algorithm, test task, horizon) they are."""
    levels = interval_levels(results)
    if not levels:
        return pd.DataFrame(columns=WORST_COLUMNS)
    cells = _cells(results, f"coverage_{levels[-1]}")
    unseen = cells[cells["unseen"].astype(bool)].rename(columns={"value": "coverage"})
    lowest = unseen.sort_values("coverage", kind="stable").head(count)
    return lowest.assign(level=levels[-1])[WORST_COLUMNS].reset_index(drop=True)


def difficulty_table(results: pd.DataFrame) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon) of a study with a learned scale: the median
    over the unseen cells of the difficulty's AUROC for the large errors (mean over the
    outputs; ``exogen.evaluation.cross_task.difficulty_auroc``), its lowest and the cells;
    no rows without ``difficulty_auroc`` rows."""
    cells = _cells(results, "difficulty_auroc")
    if cells.empty:
        return pd.DataFrame(columns=DIFFICULTY_COLUMNS)
    unseen = cells[cells["unseen"].astype(bool) & np.isfinite(cells["value"].astype(float))]
    grouped = unseen.groupby(KEYS, sort=False)["value"]
    table = grouped.agg(unseen_auroc="median", unseen_auroc_min="min", cells="count")
    return table.reset_index()[DIFFICULTY_COLUMNS]


def trust_finding(coverage: pd.DataFrame, ood: pd.DataFrame) -> str | None:
    """One sentence from the numbers: at the highest level and shortest horizon of the
    first prediction kind, per algorithm, the median coverage seen and unseen and the OOD
    score's median AUROC, and how far under the level each falls at worst; None without
    coverage rows."""
    if coverage.empty:
        return None
    top = coverage[coverage["level"] == max(coverage["level"], key=float)]
    top = top[top["horizon"] == top["horizon"].min()]
    top = top[top["prediction"] == top["prediction"].iloc[0]]
    auroc = ood.set_index(KEYS)["unseen_auroc"] if not ood.empty else pd.Series(dtype=float)
    parts = []
    for row in top.itertuples(index=False):
        area = auroc.get((row.algorithm, row.prediction, row.horizon), float("nan"))
        parts.append(
            f"{row.algorithm} {_percent(row.seen_coverage)} seen, "
            f"{_percent(row.unseen_coverage)} unseen (OOD AUROC {area:.2f})"
        )
    level = float(top["level"].iloc[0])
    return (
        f"{_percent(level)} intervals at horizon {int(top['horizon'].iloc[0])} cover a median "
        f"of {'; '.join(parts)}: within a task {_shortfall(level, top['seen_coverage'])}, "
        f"on a new task {_shortfall(level, top['unseen_coverage'])}."
    )


def worst_finding(tasks: pd.DataFrame) -> str | None:
    """One sentence naming, at the highest level, the unseen test tasks whose median
    coverage falls furthest under it (at most three, lowest first, over every algorithm
    and horizon), or saying none falls ``UNDER_COVERAGE`` under; None without rows."""
    if tasks.empty:
        return None
    level = float(tasks["level"].iloc[0])
    under = tasks[tasks["coverage"] < level - UNDER_COVERAGE].sort_values("coverage")
    if under.empty:
        return (
            f"No task never seen falls more than {100 * UNDER_COVERAGE:.0f} points under the "
            f"{_percent(level)} level (median over its cells)."
        )
    named = [
        f"{row.test_task} ({row.algorithm}, horizon {int(row.horizon)}: {_percent(row.coverage)}, "
        f"lowest cell {_percent(row.lowest)})"
        for row in under.head(3).itertuples(index=False)
    ]
    return f"The tasks never seen that the {_percent(level)} intervals cover least: " + (
        "; ".join(named) + "."
    )


def _shortfall(level: float, medians: pd.Series) -> str:
    """How far the worst median falls under the level, in words."""
    worst = 100 * (level - float(medians.min())) if medians.notna().any() else float("nan")
    if not np.isfinite(worst):
        return "no cell"
    if worst <= 0:
        return "at least the level"
    return f"up to {worst:.0f} point(s) under it"


def _percent(value: float | None) -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{100 * value:.0f}%"


def trust_record(results: pd.DataFrame) -> dict[str, Any] | None:
    """The trust tables as plain records for ``summary.json`` (None without intervals,
    so that a study without them keeps its summary as it was)."""
    coverage = coverage_table(results)
    if coverage.empty:
        return None
    ood = ood_table(results)
    tasks = task_coverage_table(results)
    difficulty = difficulty_table(results)
    return {
        "coverage": _records(coverage),
        "ood": _records(ood),
        "finding": trust_finding(coverage, ood),
        "tasks": _records(tasks),
        "worst": worst_finding(tasks),
        **({"difficulty": _records(difficulty)} if not difficulty.empty else {}),
    }


def _records(table: pd.DataFrame) -> list[dict[str, Any]]:
    """Rows as JSON values (NaN as None)."""
    plain = table.astype(object).where(table.notna(), None)
    return [
        {k: v.item() if isinstance(v, np.generic) else v for k, v in row.items()}
        for row in plain.to_dict(orient="records")
    ]


def trust_lines(record: Mapping[str, Any] | None) -> list[str]:
    """The summary's lines: the finding, then per algorithm, horizon and level the
    coverage seen and unseen (none without intervals)."""
    if not record:
        return []
    lines = [f"Trust: {record['finding']}"]
    if record.get("worst"):
        lines.append(f"Trust: {record['worst']}")
    for row in record["coverage"]:
        lines.append(
            f"Coverage {row['algorithm']} {row['prediction']} horizon {row['horizon']} at "
            f"{row['level']}: seen {_percent(row['seen_coverage'])} "
            f"({row['seen_cells']} cells), unseen {_percent(row['unseen_coverage'])} "
            f"({row['unseen_cells']} cells, lowest {_percent(row['unseen_coverage_min'])})"
        )
    return lines
