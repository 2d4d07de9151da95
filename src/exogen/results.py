"""The tidy results table: the contract between the study and everything after it.

One row per (participant, algorithm, home task, fold, test task, horizon, prediction,
output, metric). The diagonal cells (``test_task == home_task``) hold the held-out
fold's score; off-diagonal cells hold the fold model's score on the whole other task.
``horizon`` is how many steps (rows) ahead the prediction looks and ``prediction`` how it
was made: ``direct`` (a model trained for that horizon) or ``rollout`` (the horizon-1
model fed its own predictions). ``output`` is an output name, or ``all`` for the score
averaged over the outputs. Metrics: ``r2`` (percent, never clipped), ``rmse``, ``mae``,
``fit_seconds``, ``predict_seconds`` (timings have output ``all``), and
``skill_vs_zero_delta``, ``skill_vs_same_step`` (``1 - MSE / MSE of the reference`` on the
same samples: a fraction, 0 = no better than the reference). A study with ``intervals``
adds, per level, ``coverage_<level>`` (the share of the test samples inside the
split-conformal interval) and ``interval_width_<level>`` (its mean width, in the output's
unit), and ``ood_share`` (the share of samples flagged as unlike the training inputs) and
``ood_auroc`` (output ``all``; ``exogen.evaluation.ood``); intervals calibrated across
tasks with a learned scale add ``difficulty_auroc`` (per output and averaged: the AUROC
of the row's learned difficulty for the test set's large errors,
``exogen.evaluation.cross_task``). Every figure, table and analysis is computed from
this table alone.

The study writes ``results.parquet`` with ``home_task``, ``test_task`` and ``algorithm`` as
ordered categoricals in the study's order, and the config's sha256 and exogen's version in
the Parquet file's key-value metadata (``results_metadata`` reads them back).
``read_results`` turns the categoricals into plain strings, so that old and new files read
as the same table.

A table written before horizons existed (no ``horizon`` or ``prediction`` column) reads
as horizon 1, direct: what it holds. ``headline_rows`` selects the rows the paper's
analyses are about: the direct predictions at the shortest horizon (1 in every study that
has it), with no sample of the test task added to the training set (``shots`` 0).

**Training sets** (``docs/protocol.md``, "Training sets and few-shot"). ``train_tasks``
names the tasks a model was trained on (task codes joined by ``+`` in the study's task
order, e.g. ``H+RL``) and ``train_participants`` whose recordings (participant numbers
joined by ``+``, e.g. ``2+3``); ``participant`` is the participant whose tasks were
scored. For a one-task study (training ``single``) ``train_tasks`` equals ``home_task``
and ``train_participants`` the participant. ``home_task`` is always the ``train_tasks``
string, so every analysis that groups by (participant, home task) keeps reading one
training set as one row of a transfer matrix; a diagonal cell (``test_task`` in
``train_tasks``) holds the held-out fold of that task. ``shots`` is how many samples of
the test task, its first ones in time order, were added to the training set (few-shot);
they are then left out of its score. ``prediction`` ``adapted`` marks a model trained on
the training set and then updated online (``partial_fit``) on those ``shots`` samples,
instead of refitted. A table written before training sets existed reads as one-task
training (``train_tasks`` = ``home_task``, ``train_participants`` = ``participant``,
``shots`` 0): what it holds.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from exogen.errors import DataError
from exogen.parquet import parquet_metadata, read_parquet
from exogen.references import REFERENCE_NAMES


class ResultRow(NamedTuple):
    """One row of the results table: which test set it scores (who was scored, what
    trained the model: the ``+``-joined participants and tasks, ``home_task`` the training
    set's name; which fold, which test task with how many of its samples added to
    training, at which horizon, how predicted) and that set's value of one metric for one
    output (``ALL_OUTPUTS``: averaged over the outputs). A study builds its table as
    columns in these fields' order (``exogen.evaluation.table.ResultRows``)."""

    participant: int
    algorithm: str
    train_participants: str
    train_tasks: str
    home_task: str
    fold: int
    test_task: str
    shots: int
    horizon: int
    prediction: str
    output: str = ""
    metric: str = ""
    value: float = float("nan")


RESULT_COLUMNS: tuple[str, ...] = ResultRow._fields


def _home_task(table: pd.DataFrame) -> pd.Series:
    """The training tasks of a one-task table: its home task."""
    return table["home_task"].astype(str)


def _participant(table: pd.DataFrame) -> pd.Series:
    """The training participants of a one-task table: the participant scored."""
    return table["participant"].astype("int64").astype(str)


#: columns an older table lacks (written before horizons, or before training sets
#: existed), and what they mean there: a value, or how to derive it from the table (what
#: ``DataFrame.assign`` takes, so ``table.assign(**missing)`` completes a table)
ADDED_COLUMNS: dict[str, object] = {
    "horizon": 1,
    "prediction": "direct",
    "train_tasks": _home_task,
    "train_participants": _participant,
    "shots": 0,
}
#: the columns of text (``validate_results`` reads them as plain strings)
TEXT_COLUMNS: tuple[str, ...] = (
    "algorithm",
    "train_participants",
    "train_tasks",
    "home_task",
    "test_task",
    "prediction",
    "output",
    "metric",
)
#: the columns training sets added: a table without them is of one-task training
TRAINING_COLUMNS: tuple[str, ...] = ("train_participants", "train_tasks", "shots")
#: how ``train_tasks`` and ``train_participants`` join their members
TRAIN_SEPARATOR = "+"
#: the naive references a skill is measured against (``exogen.references``)
REFERENCES: tuple[str, ...] = REFERENCE_NAMES
#: the yardsticks exogen runs beside the paper's algorithms: the naive references and the
#: tuned linear model. The paper's analyses that compare algorithms with each other (the
#: graphs' ranks, G and the task ranking, the rank test, the best algorithm) read the
#: others (``paper_algorithm_rows``), so that running the yardsticks beside them leaves
#: the paper's analyses as they were; the scores table shows every algorithm
BASELINES: tuple[str, ...] = (*REFERENCES, "ridge")
SKILL_METRICS: tuple[str, ...] = tuple(f"skill_vs_{name}" for name in REFERENCES)
METRICS: tuple[str, ...] = (
    "r2",
    "rmse",
    "mae",
    "fit_seconds",
    "predict_seconds",
    *SKILL_METRICS,
    "ood_share",
    "ood_auroc",
    "difficulty_auroc",
)
#: the metrics of a prediction interval, one per level (``coverage_0.9``, a fraction, and
#: ``interval_width_0.9``, in the output's unit): ``exogen.evaluation.conformal``
INTERVAL_METRIC = re.compile(r"(coverage|interval_width)_0\.[0-9]+")
PREDICTIONS: tuple[str, ...] = ("direct", "rollout", "adapted")
ALL_OUTPUTS = "all"
#: the Parquet key-value metadata keys of a study's results: the sha256 of the resolved study
#: config as the folder's config.yaml records it (``load_config(...).model_dump_json()``,
#: run options left out) and the exogen version that wrote the table
CONFIG_SHA256_KEY = "exogen.config_sha256"
VERSION_KEY = "exogen.version"
#: the study identity (``exogen.layout.StudyDir.identity``) in a results table's metadata
STUDY_KEY = "exogen.study"


def validate_results(table: pd.DataFrame, source: str | Path = "results table") -> pd.DataFrame:
    """Check that ``table`` has the result columns and known metrics; return it typed."""
    typed = with_added_columns(table)
    missing = [c for c in RESULT_COLUMNS if c not in typed.columns]
    if missing:
        raise DataError(f"missing result column(s) {missing}", file=source, column=missing[0])
    unknown = sorted(
        m for m in set(typed["metric"]) - set(METRICS) if not INTERVAL_METRIC.fullmatch(m)
    )
    if unknown:
        valid = [*METRICS, "coverage_<level>", "interval_width_<level>"]
        raise DataError(f"unknown metric(s) {unknown}; valid: {valid}", file=source)
    for column in ("participant", "fold", "horizon", "shots"):
        typed[column] = typed[column].astype("int64")
    typed["value"] = typed["value"].astype("float64")
    for column in TEXT_COLUMNS:
        typed[column] = typed[column].astype(str)
    return typed.loc[:, [*RESULT_COLUMNS, *(c for c in typed.columns if c not in RESULT_COLUMNS)]]


def headline_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows the paper's analyses read: the direct predictions (the rollouts when a
    study has none) at the shortest horizon, with no sample of the test task in the
    training set (``shots`` 0; a few-shot study's other rows answer another question).
    For a study of one-step predictions, and a table written before horizons existed,
    that is every row."""
    if "horizon" not in table.columns or table.empty:
        return table
    kind = "direct" if (table["prediction"] == "direct").any() else "rollout"
    rows = table[table["prediction"] == kind]
    if "shots" in rows.columns:
        rows = rows[rows["shots"] == 0]
    return rows[rows["horizon"] == rows["horizon"].min()]


def paper_algorithm_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of the algorithms that are not ``BASELINES`` (every row when the table
    holds nothing else: a study of ridge alone still has its matrices)."""
    learned = ~table["algorithm"].astype(str).isin(BASELINES)
    return table[learned] if learned.any() else table


def one_task_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of models trained on one task of the participant scored, with no shots:
    the paper's transfer matrices (a pooled or another participant's training set is not
    a row of one: its held-out parts are not a home task's diagonal). A table without
    the training columns is all of them."""
    if "train_tasks" not in table.columns:
        return table
    one_task = _per_training_set(table, _one_task)["one_task"].to_numpy(dtype=bool)
    no_shots = (with_added_columns(table)["shots"] == 0).to_numpy()
    return table[one_task & no_shots]


def _one_task(keys: pd.DataFrame) -> pd.DataFrame:
    own = keys["train_participants"] == keys["participant"]
    single = ~keys["train_tasks"].str.contains(TRAIN_SEPARATOR, regex=False)
    return pd.DataFrame({"one_task": own & single}, index=keys.index)


#: the columns that decide a row's training kind and whether its cell is seen
_TRAINING_KEYS = ["participant", "train_participants", "train_tasks", "test_task", "shots"]


def with_added_columns(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with the columns an older table lacks (``ADDED_COLUMNS``) filled in."""
    return table.assign(**{c: v for c, v in ADDED_COLUMNS.items() if c not in table.columns})


def _per_training_set(
    table: pd.DataFrame, compute: Callable[[pd.DataFrame], pd.DataFrame]
) -> pd.DataFrame:
    """``compute`` (a frame of distinct ``_TRAINING_KEYS`` as text -> columns, row by
    row) on each distinct combination once, spread back to every row of ``table`` (same
    index): a study's table has millions of rows but a few hundred training sets and test
    tasks, so the keys are grouped as they are and only one row of each is turned into
    text."""
    keys = with_added_columns(table)[_TRAINING_KEYS]
    group = keys.groupby(_TRAINING_KEYS, sort=False, dropna=False).ngroup().to_numpy()
    first = np.unique(group, return_index=True)[1]
    distinct = keys.iloc[first].astype(str).reset_index(drop=True)
    return compute(distinct).iloc[group].set_axis(table.index)


def _members(names: pd.Series) -> list[frozenset[str]]:
    """Each ``train_tasks`` / ``train_participants`` string as the set of its members."""
    return [frozenset(name.split(TRAIN_SEPARATOR)) for name in names]


def _seen(keys: pd.DataFrame) -> pd.DataFrame:
    tasks, people = _members(keys["train_tasks"]), _members(keys["train_participants"])
    seen = [
        test in trained and who_scored in who
        for test, trained, who_scored, who in zip(
            keys["test_task"], tasks, keys["participant"], people, strict=True
        )
    ]
    return pd.DataFrame({"unseen": [not s for s in seen]}, index=keys.index)


def unseen_rows(table: pd.DataFrame) -> pd.Series:
    """Per row (a boolean Series on the table's index): whether its cell is *unseen*, the
    test task scored whole by models that never trained on it, rather than *seen*, a
    held-out fold of one of the training set's own recordings.

    A row is seen when its test task is among its ``train_tasks`` and its participant
    among its ``train_participants``; unseen otherwise: a task the set left out, or
    another participant's recordings (``cross_participant``). For one-task training that
    is exactly ``home_task != test_task`` (a table without the training columns reads as
    one-task training). A few-shot row (``shots`` > 0) is unseen: its test task is scored
    on the samples after its shots. The table cannot tell one case apart: with
    ``cross_participant``'s ``own_tasks``, a task only the other participants recorded
    reads as seen when the scored participant is a member through another task."""
    if table.empty:
        return pd.Series(False, index=table.index, name="unseen", dtype=bool)
    return _per_training_set(table, _seen)["unseen"].astype(bool)


def _kinds(keys: pd.DataFrame) -> pd.DataFrame:
    n_tasks = [len(tasks) for tasks in _members(keys["train_tasks"])]
    others = [
        bool(who - {p})
        for p, who in zip(keys["participant"], _members(keys["train_participants"]), strict=True)
    ]
    labels = []
    for n, other, shots in zip(n_tasks, others, keys["shots"].astype(int), strict=True):
        text = f"{n} tasks" if n > 1 else ("1 task" if other else "one task")
        text = f"other participants, {text}" if other else text
        labels.append(f"{text} + {shots} shots" if shots else text)
    return pd.DataFrame(
        {"training": labels, "n_train_tasks": n_tasks, "other_participants": others},
        index=keys.index,
    )


#: the columns ``training_kind`` gives
KIND_COLUMNS: tuple[str, ...] = ("training", "n_train_tasks", "other_participants")


def training_kind(table: pd.DataFrame) -> pd.DataFrame:
    """Per row (same index): what its model was trained on, as the analyses group it.
    ``n_train_tasks`` (how many tasks ``train_tasks`` names), ``other_participants``
    (whether the training set holds participants other than the one scored) and
    ``training``, a label of both and the shots: ``one task``, ``5 tasks``, ``other
    participants, 1 task``, ``one task + 50 shots``. Every training set of one study's
    ``training`` kind has the same label, so its cells pool into one headline."""
    if table.empty:
        return pd.DataFrame(
            {"training": [], "n_train_tasks": [], "other_participants": []}, index=table.index
        ).astype({"training": str, "n_train_tasks": "int64", "other_participants": bool})
    kinds = _per_training_set(table, _kinds)
    return kinds.astype({"n_train_tasks": "int64", "other_participants": bool})


def read_results(path: str | Path) -> pd.DataFrame:
    """Read a results table written as Parquet or CSV (``RESULT_COLUMNS``; a table of an
    earlier version reads with the columns it lacked filled in).

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...      "algorithms": ["ridge"], "tasks": ["H", "V"]}
    ... )
    >>> _ = exogen.run_study(config, exogen.RunOptions(out="runs/doc-study", n_jobs=1))
    >>> table = exogen.read_results("runs/doc-study/results.parquet")
    >>> sorted(table["metric"].unique())[:3]
    ['fit_seconds', 'mae', 'predict_seconds']
    """
    path = Path(path)
    if not path.is_file():
        raise DataError("no results table here", file=path)
    table = read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    return validate_results(table, path)


def results_metadata(path: str | Path) -> dict[str, object]:
    """Where a Parquet results table comes from and its order: ``config_sha256``,
    ``exogen_version``, ``tasks`` and ``algorithms`` (the study's order), each None when
    the file does not record it (a table written before exogen recorded them)."""
    path = Path(path)
    if not path.is_file():
        raise DataError("no results table here", file=path)
    stored = parquet_metadata(path)
    columns = read_parquet(path, columns=["home_task", "algorithm"])
    order = {
        key: list(columns[column].cat.categories)
        if isinstance(columns[column].dtype, pd.CategoricalDtype)
        else None
        for key, column in (("tasks", "home_task"), ("algorithms", "algorithm"))
    }
    return {
        "config_sha256": stored.get(CONFIG_SHA256_KEY),
        "exogen_version": stored.get(VERSION_KEY),
        **order,
    }
