"""Finished unit records -> the tidy results table and the tuning table."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
import pandas as pd

from exogen.evaluation.conformal import IntervalStats
from exogen.evaluation.metrics import ErrorStats, skill, skill_average
from exogen.evaluation.units import FitUnit, TuneUnit
from exogen.results import ALL_OUTPUTS, RESULT_COLUMNS, TRAIN_SEPARATOR


class ResultRows:
    """The results table's rows as they are found, kept as columns: each scored set's key
    (the first ten columns, ``results.ResultRow``'s fields before ``output``) once, with
    its rows' outputs, metrics and values; ``table`` repeats each key over its rows. A
    study's table of a hundred thousand rows is built in a few array operations rather
    than one tuple per row (a rerun, every unit reused, spent seconds on those)."""

    def __init__(self, averaging: str) -> None:
        self.averaging = averaging
        self._keys: list[tuple[Any, ...]] = []
        self._sizes: list[int] = []
        self._outputs: list[str] = []
        self._metrics: list[str] = []
        self._values: list[np.ndarray] = []
        self._rows = 0
        self._scored: dict[tuple[Any, ...], TestSets] = {}

    def add(
        self, key: tuple[Any, ...], outputs: Sequence[str], metrics: Sequence[str], values: Any
    ) -> None:
        """Rows of one scored set: ``key``, then per row its output, metric and value."""
        values = np.asarray(values, dtype=np.float64)
        self._keys.append(key)
        self._sizes.append(len(values))
        self._outputs += outputs
        self._metrics += metrics
        self._values.append(values)
        self._rows += len(values)

    def add_scores(
        self, key: tuple[Any, ...], outputs: Sequence[str], scores: Mapping[str, Any]
    ) -> None:
        """The rows of one scored test set: R^2, RMSE and MAE per output and averaged
        (``averaging`` for R^2), the skill against each reference, and the prediction
        time when there is one; their values computed in ``table``, with every test set
        of the same outputs and references (``TestSets``)."""
        references = tuple(scores.get("reference_sse", {}))
        timed = "predict_seconds" in scores
        sets = self._scored.setdefault((len(outputs), references, timed), TestSets(references))
        names = ["r2", "rmse", "mae", *(f"skill_vs_{name}" for name in references)]
        averages = [*names, *(["predict_seconds"] if timed else [])]
        sets.add(self._rows, scores)
        self.add(
            key,
            [output for output in outputs for _ in names] + [ALL_OUTPUTS] * len(averages),
            names * len(outputs) + averages,
            np.full(len(outputs) * len(names) + len(averages), np.nan),
        )

    def table(self) -> pd.DataFrame:
        """The tidy long table, ``RESULT_COLUMNS``, in the order the rows were added."""
        row_of_key = np.repeat(np.arange(len(self._keys)), self._sizes)
        columns: dict[str, Any] = {}
        for i, name in enumerate(RESULT_COLUMNS[:KEY_COLUMNS]):
            keys = np.empty(len(self._keys), dtype=object)
            keys[:] = [key[i] for key in self._keys]
            columns[name] = keys[row_of_key]
        columns["output"] = np.array(self._outputs, dtype=object)
        columns["metric"] = np.array(self._metrics, dtype=object)
        values = np.concatenate(self._values) if self._values else np.zeros(0)
        for sets in self._scored.values():
            sets.score(values, self.averaging)
        columns["value"] = values
        table = pd.DataFrame(columns, columns=list(RESULT_COLUMNS))
        for column in ("participant", "fold", "shots", "horizon"):
            table[column] = table[column].astype("int64")
        table["value"] = table["value"].astype("float64")
        return table


class TestSets:
    """The statistics of test sets with the same outputs and references, scored together:
    R^2, RMSE, MAE and the skill against each reference per output (each an elementwise
    function of the statistics, so a matrix of sets gives every set's own values), then
    their averages over the outputs and the prediction time, written into the table's
    values at each set's first row."""

    def __init__(self, references: tuple[str, ...]) -> None:
        self.references = references
        self._starts: list[int] = []
        self._n: list[int] = []
        self._sums: dict[str, list[list[float]]] = {"sse": [], "sst": [], "sae": []}
        self._reference_sse: list[list[list[float]]] = []
        self._seconds: list[float] = []

    def add(self, start: int, scores: Mapping[str, Any]) -> None:
        self._starts.append(start)
        self._n.append(int(scores["n"]))
        for name, sums in self._sums.items():
            sums.append(scores[name])
        self._reference_sse.append([scores["reference_sse"][r] for r in self.references])
        if "predict_seconds" in scores:
            self._seconds.append(scores["predict_seconds"])

    def score(self, values: np.ndarray, averaging: str) -> None:
        """Write every set's rows (``ResultRows.add_scores``' order) into ``values``."""
        sse, sst, sae = (np.array(self._sums[name], dtype=np.float64) for name in self._sums)
        # a column of counts: every method of ErrorStats is elementwise
        stats = ErrorStats(n=cast(int, np.array(self._n)[:, None]), sse=sse, sst=sst, sae=sae)
        per_output = [stats.r2(), stats.rmse(), stats.mae()]
        averages = [
            [
                ErrorStats(n, *row).r2_average(averaging)
                for n, *row in zip(self._n, sse, sst, sae, strict=True)
            ],
            np.mean(per_output[1], axis=1),  # each row's mean as np.mean of the row gives it
            np.mean(per_output[2], axis=1),
        ]
        for i in range(len(self.references)):
            reference = np.array([sums[i] for sums in self._reference_sse], dtype=np.float64)
            skills = skill(sse, reference, sst)
            per_output.append(skills)
            averages.append(_skill_averages(skills))
        if self._seconds:
            averages.append(self._seconds)
        block = np.concatenate(
            [np.stack(per_output, axis=2).reshape(len(sse), -1), np.column_stack(averages)], axis=1
        )
        values[np.asarray(self._starts)[:, None] + np.arange(block.shape[1])] = block


def _skill_averages(skills: np.ndarray) -> np.ndarray:
    """``skill_average`` of each row: the row's mean where every output has a skill (as
    ``np.mean`` of the row gives it), ``skill_average`` itself where one has none."""
    averages = np.mean(skills, axis=1)
    for row in np.flatnonzero(np.isnan(skills).any(axis=1)):
        averages[row] = skill_average(skills[row])
    return averages


#: the columns that say which set was scored (``ResultRow`` up to ``prediction``)
KEY_COLUMNS = RESULT_COLUMNS.index("output")


def unit_rows(rows: ResultRows, unit: FitUnit, record: Mapping[str, Any]) -> None:
    """Add the results-table rows of one finished fit unit: its direct scores at its
    horizon (and its online-updated model's, ``adapted``, with shots), and its rollouts'
    at each rollout horizon. A few-shot unit's ``fit_seconds`` row names its destination
    as ``test_task`` (one row per unit)."""
    kind = "direct" if unit.forecast.direct else "rollout"
    training = training_columns(unit)

    def scored(task: str, horizon: int, prediction: str) -> tuple[Any, ...]:
        return (*training, unit.fold, task, unit.shots, horizon, prediction)

    outputs = record["outputs"]
    fit_task = unit.test_tasks[0] if unit.shots else unit.home_task
    fit = scored(fit_task, unit.forecast.horizon, kind)
    rows.add(fit, [ALL_OUTPUTS], ["fit_seconds"], [record["fit_seconds"]])
    for prediction, entry in (("direct", "tests"), ("adapted", "adapted")):
        for task, scores in record.get(entry, {}).items():
            rows.add_scores(scored(task, unit.forecast.horizon, prediction), outputs, scores)
    for task, trust in record.get("trust", {}).get("tests", {}).items():
        trust_rows(rows, scored(task, unit.forecast.horizon, "direct"), outputs, trust)
    for task, rollouts in record.get("rollout", {}).items():
        for horizon in unit.forecast.rollout_horizons:
            where = scored(task, horizon, "rollout")
            rows.add_scores(where, outputs, rollouts[str(horizon)])
            trust = record.get("rollout_trust", {}).get(task, {})
            if str(horizon) in trust:
                interval_rows(rows, where, outputs, trust[str(horizon)])
        seconds = rollouts["predict_seconds"]
        rows.add(scored(task, 1, "rollout"), [ALL_OUTPUTS], ["predict_seconds"], [seconds])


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


def trust_rows(
    rows: ResultRows, where: tuple[Any, ...], outputs: Sequence[str], trust: Mapping[str, Any]
) -> None:
    """Add the rows of one test set's trust (``exogen.evaluation.trust``): its intervals'
    (``interval_rows``), ``ood_share`` (the share of samples flagged) and ``ood_auroc``
    (output ``all``; no row where it is undefined), and ``difficulty_rows`` with a
    learned difficulty."""
    interval_rows(rows, where, outputs, trust["intervals"])
    ood = trust["ood"]
    rows.add(where, [ALL_OUTPUTS], ["ood_share"], [ood["flagged"] / ood["n"]])
    if np.isfinite(ood["auroc"]):  # undefined where no sample, or every one, errs large
        rows.add(where, [ALL_OUTPUTS], ["ood_auroc"], [float(ood["auroc"])])
    if "difficulty_auroc" in trust:
        difficulty_rows(rows, where, outputs, trust["difficulty_auroc"])


def difficulty_rows(
    rows: ResultRows, where: tuple[Any, ...], outputs: Sequence[str], aurocs: Sequence[float]
) -> None:
    """Add ``difficulty_auroc`` per output where it is defined, and its mean over those
    outputs (output ``all``; none where no output has one)."""
    defined = [(name, float(v)) for name, v in zip(outputs, aurocs, strict=True) if np.isfinite(v)]
    if not defined:
        return
    names, values = [name for name, _ in defined], [v for _, v in defined]
    rows.add(
        where,
        [*names, ALL_OUTPUTS],
        ["difficulty_auroc"] * (len(names) + 1),
        [*values, float(np.mean(values))],
    )


def interval_rows(
    rows: ResultRows, where: tuple[Any, ...], outputs: Sequence[str], intervals: Mapping[str, Any]
) -> None:
    """Add, per level, ``coverage_<level>`` and ``interval_width_<level>`` per output and
    averaged over the outputs (coverage as a fraction, width in the output's unit)."""
    for name, values in IntervalStats.from_dict(intervals).metrics().items():
        rows.add(
            where,
            [*outputs, ALL_OUTPUTS],
            [name] * (len(outputs) + 1),
            [*(float(values[j]) for j in range(len(outputs))), float(np.mean(values))],
        )


def results_table(units: Sequence[FitUnit], records: Mapping[str, Mapping], averaging: str):
    """The tidy long table of every unit, in plan order."""
    rows = ResultRows(averaging)
    for unit in units:
        unit_rows(rows, unit, records[unit.key])
    return rows.table()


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
