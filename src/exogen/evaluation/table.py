"""Finished unit records -> the tidy results table and the tuning table."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from exogen.evaluation.conformal import IntervalStats
from exogen.evaluation.metrics import ErrorStats, skill, skill_average
from exogen.evaluation.units import FitUnit, TuneUnit
from exogen.results import ALL_OUTPUTS, RESULT_COLUMNS, TRAIN_SEPARATOR, ResultRow


def unit_rows(unit: FitUnit, record: Mapping[str, Any], averaging: str) -> list[ResultRow]:
    """The results-table rows of one finished fit unit: its direct scores at its horizon
    (and its online-updated model's, ``adapted``, with shots), and its rollouts' at each
    rollout horizon. A few-shot unit's ``fit_seconds`` row names its destination as
    ``test_task`` (one row per unit)."""
    kind = "direct" if unit.forecast.direct else "rollout"

    def scored(task: str, horizon: int, prediction: str) -> ResultRow:
        return ResultRow(*training_columns(unit), unit.fold, task, unit.shots, horizon, prediction)

    outputs = record["outputs"]
    fit_task = unit.test_tasks[0] if unit.shots else unit.home_task
    fit = scored(fit_task, unit.forecast.horizon, kind)
    rows = [fit.scores(ALL_OUTPUTS, "fit_seconds", record["fit_seconds"])]
    for prediction, entry in (("direct", "tests"), ("adapted", "adapted")):
        for task, scores in record.get(entry, {}).items():
            where = scored(task, unit.forecast.horizon, prediction)
            rows += score_rows(where, outputs, scores, averaging)
    for task, trust in record.get("trust", {}).get("tests", {}).items():
        where = scored(task, unit.forecast.horizon, "direct")
        rows += trust_rows(where, outputs, trust)
    for task, rollouts in record.get("rollout", {}).items():
        for horizon in unit.forecast.rollout_horizons:
            where = scored(task, horizon, "rollout")
            rows += score_rows(where, outputs, rollouts[str(horizon)], averaging)
            trust = record.get("rollout_trust", {}).get(task, {})
            if str(horizon) in trust:
                rows += interval_rows(where, outputs, trust[str(horizon)])
        seconds = rollouts["predict_seconds"]
        rows.append(scored(task, 1, "rollout").scores(ALL_OUTPUTS, "predict_seconds", seconds))
    return rows


def training_columns(unit: FitUnit) -> tuple[int, str, str, str, str]:
    """The results-table columns that name who was scored and what trained the model:
    participant, algorithm (a residual model's with its reference,
    ``xgboost_res_same_step``), train_participants, train_tasks, home_task."""
    return (
        unit.participant,
        unit.forecast.recipe.result_name(unit.algorithm),
        TRAIN_SEPARATOR.join(str(p) for p in unit.train_participants),
        TRAIN_SEPARATOR.join(unit.train_tasks),
        unit.home_task,
    )


def score_rows(
    where: ResultRow, outputs: Sequence[str], scores: Mapping[str, Any], averaging: str
) -> list[ResultRow]:
    """The rows of one scored test set: R^2, RMSE and MAE per output and averaged, the
    skill against each reference, and the prediction time when there is one."""
    stats = ErrorStats.from_dict(scores)
    metrics = {"r2": stats.r2(), "rmse": stats.rmse(), "mae": stats.mae()}
    averages = {
        "r2": stats.r2_average(averaging),
        "rmse": float(np.mean(metrics["rmse"])),
        "mae": float(np.mean(metrics["mae"])),
    }
    for reference, sse in scores.get("reference_sse", {}).items():
        values = skill(stats.sse, np.asarray(sse), stats.sst)
        metrics[f"skill_vs_{reference}"] = values
        averages[f"skill_vs_{reference}"] = skill_average(values)
    rows = []
    for j, output in enumerate(outputs):
        rows += [where.scores(output, name, float(v[j])) for name, v in metrics.items()]
    rows += [where.scores(ALL_OUTPUTS, name, value) for name, value in averages.items()]
    if "predict_seconds" in scores:
        rows.append(where.scores(ALL_OUTPUTS, "predict_seconds", scores["predict_seconds"]))
    return rows


def trust_rows(
    where: ResultRow, outputs: Sequence[str], trust: Mapping[str, Any]
) -> list[ResultRow]:
    """The rows of one test set's trust (``exogen.evaluation.trust``): its intervals'
    (``interval_rows``), ``ood_share`` (the share of samples flagged) and ``ood_auroc``
    (output ``all``; no row where it is undefined)."""
    rows = interval_rows(where, outputs, trust["intervals"])
    ood = trust["ood"]
    rows.append(where.scores(ALL_OUTPUTS, "ood_share", ood["flagged"] / ood["n"]))
    if np.isfinite(ood["auroc"]):  # undefined where no sample, or every one, errs large
        rows.append(where.scores(ALL_OUTPUTS, "ood_auroc", float(ood["auroc"])))
    return rows


def interval_rows(
    where: ResultRow, outputs: Sequence[str], intervals: Mapping[str, Any]
) -> list[ResultRow]:
    """Per level, ``coverage_<level>`` and ``interval_width_<level>`` per output and
    averaged over the outputs (coverage as a fraction, width in the output's unit)."""
    rows = []
    for name, values in IntervalStats.from_dict(intervals).metrics().items():
        rows += [where.scores(output, name, float(values[j])) for j, output in enumerate(outputs)]
        rows.append(where.scores(ALL_OUTPUTS, name, float(np.mean(values))))
    return rows


def results_table(units: Sequence[FitUnit], records: Mapping[str, Mapping], averaging: str):
    """The tidy long table of every unit, in plan order."""
    rows = [row for unit in units for row in unit_rows(unit, records[unit.key], averaging)]
    table = pd.DataFrame.from_records(rows, columns=list(RESULT_COLUMNS))
    for column in ("participant", "fold", "shots", "horizon"):
        table[column] = table[column].astype("int64")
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
                    "algorithm": unit.forecast.recipe.result_name(unit.algorithm),
                    "home_task": unit.home_task,
                    "horizon": unit.forecast.horizon,
                    "params": json.dumps(candidate["params"], sort_keys=True),
                    "inner_r2": candidate["inner_r2"],
                    "chosen": candidate["params"] == record["chosen"],
                }
            )
    columns = ["participant", "algorithm", "home_task", "horizon", "params", "inner_r2", "chosen"]
    return pd.DataFrame(rows, columns=columns)
