"""Which tasks should a new patient record? The task-subset planner.

A study whose training sets are subsets of the tasks (results column ``train_tasks``,
task codes joined by ``+`` in the study's task order) scores every fold model of a
training set S on each task outside S, whole. The planner asks, per budget k and
algorithm: which k tasks, recorded, give the best score on the tasks left unrecorded?

- The *objective* of one fold model is the mean (``mean``) or the lowest (``worst``) of
  its scores over the unrecorded tasks; the score of S for a group of participants is the
  mean objective over their fold models (the same number of folds each, so every
  participant weighs the same).
- The *search* enumerates every subset of size k (``exhaustive``), or grows the best set
  one task at a time (``greedy``: the best single task, then the best task to add, ...,
  which needs the subsets of every size up to k); ``auto`` enumerates when there are at
  most ``max_exhaustive`` subsets of size k. The output states which search ran.
- *In sample*: the subset is chosen on all participants and scored on them (optimistic:
  the best of many subsets on the same data), and per participant on that participant.
  *Held out* (leave one participant out): the subset is chosen on all participants but
  one and scored on the held-out one, who took no part in the choice; the held-out rows
  also give that participant's best possible (``oracle``) score.
- Intervals: a seeded percentile bootstrap (``scipy.stats.bootstrap``) of the mean over
  the fold models behind a score (participants and folds).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from itertools import combinations

import numpy as np
import pandas as pd

from exogen.analysis.uncertainty import bootstrap_interval
from exogen.config.planning import PlanQuestion
from exogen.errors import DataError
from exogen.layout import PLAN_COLUMNS
from exogen.results import ALL_OUTPUTS, TRAIN_SEPARATOR

OBJECTIVES: tuple[str, ...] = ("mean", "worst")
TRAIN_TASKS = "train_tasks"
#: joins the differing choices made without each held-out participant
HELD_OUT_CHOICES = " | "
Subset = tuple[str, ...]


def subset_name(subset: Sequence[str], tasks: Sequence[str]) -> str:
    """``train_tasks`` of a subset: its codes joined by ``+`` in the study's task order."""
    return TRAIN_SEPARATOR.join(task for task in tasks if task in subset)


def model_objectives(results: pd.DataFrame, metric: str, horizon: int) -> pd.DataFrame:
    """Per fold model of a training set (participant, algorithm, ``train_tasks``, fold):
    the mean and the lowest ``metric`` (averaged over the outputs, direct predictions at
    ``horizon``) over the tasks outside its training set; a model scored on fewer of them
    than its peers is a ``DataError`` (a study cut short would bias the choice)."""
    if TRAIN_TASKS not in results.columns:
        raise DataError(
            "the results table has no training sets; run the study with training subsets",
            column=TRAIN_TASKS,
        )
    rows = results[
        (results["metric"] == metric)
        & (results["output"] == ALL_OUTPUTS)
        & (results["prediction"] == "direct")
        & (results["horizon"] == horizon)
    ]
    rows = _own_recordings(rows)
    if rows.empty:
        raise DataError(
            f"no direct {metric!r} rows at horizon {horizon} of models trained on the "
            "participant's own recordings",
            column="metric",
        )
    recorded = rows[TRAIN_TASKS].str.split(TRAIN_SEPARATOR, regex=False)
    outside = [test not in train for test, train in zip(rows["test_task"], recorded, strict=True)]
    rows = rows[outside]
    keys = ["participant", "algorithm", TRAIN_TASKS, "fold"]
    _check_finite(rows, metric)
    grouped = rows.groupby(keys, sort=False)["value"]
    table = grouped.agg(mean="mean", worst="min", tasks="count").reset_index()
    table["size"] = table[TRAIN_TASKS].str.split(TRAIN_SEPARATOR, regex=False).str.len()
    expected = table.groupby(["participant", "size"])["tasks"].transform("max")
    short = table[table["tasks"] < expected]
    if not short.empty:
        first = short.iloc[0]
        raise DataError(
            f"participant {first['participant']}, {first['algorithm']}, training set "
            f"{first[TRAIN_TASKS]}, fold {first['fold']}: scored on {first['tasks']} "
            f"unrecorded tasks, its peers on {expected[short.index[0]]}",
            column="test_task",
        )
    return table


def _check_finite(rows: pd.DataFrame, metric: str) -> None:
    """A missing score would make every comparison with it false and the choice arbitrary."""
    bad = rows[~np.isfinite(rows["value"].to_numpy(dtype=float))]
    if not bad.empty:
        first = bad.iloc[0]
        raise DataError(
            f"participant {first['participant']}, {first['algorithm']}, training set "
            f"{first[TRAIN_TASKS]}, fold {first['fold']}, test task {first['test_task']}: "
            f"{metric} is {first['value']}; the planner needs a finite score of every model",
            column="value",
        )


def _own_recordings(rows: pd.DataFrame) -> pd.DataFrame:
    """The models trained on the scored participant's own recordings alone: no sample of
    the test task added (``shots`` 0) and no other participant's data."""
    if "shots" in rows.columns:
        rows = rows[rows["shots"] == 0]
    if "train_participants" in rows.columns:
        rows = rows[rows["train_participants"] == rows["participant"].astype(str)]
    return rows


class SubsetScores:
    """The fold-model objectives of one algorithm and objective, looked up by subset."""

    def __init__(self, objectives: pd.DataFrame, objective: str, tasks: Sequence[str]) -> None:
        self.tasks = tuple(tasks)
        ordered = objectives.sort_values("fold", kind="stable")
        self._models: dict[tuple[int, str], np.ndarray] = {
            (int(key[0]), str(key[1])): group.to_numpy(dtype=float)
            for key, group in ordered.groupby(["participant", TRAIN_TASKS], sort=False)[objective]
        }
        self.participants: tuple[int, ...] = tuple(
            int(p) for p in dict.fromkeys(objectives["participant"])
        )

    def models(self, subset: Subset, participants: Sequence[int]) -> np.ndarray:
        """The objectives of the fold models of ``subset`` for ``participants``."""
        name = subset_name(subset, self.tasks)
        missing = [p for p in participants if (p, name) not in self._models]
        if missing:
            raise DataError(
                f"participant {missing[0]}: no scores of training set {name!r}; the planner "
                "needs every subset its search visits",
                column=TRAIN_TASKS,
            )
        return np.concatenate([self._models[(p, name)] for p in participants])

    def score(self, subset: Subset, participants: Sequence[int]) -> float:
        return float(self.models(subset, participants).mean())


def search_used(search: str, n_tasks: int, budget: int, max_exhaustive: int) -> str:
    """``auto`` enumerates when the subsets of this size are at most ``max_exhaustive``."""
    if search != "auto":
        return search
    return "exhaustive" if math.comb(n_tasks, budget) <= max_exhaustive else "greedy"


def best_subset(
    score: Callable[[Subset], float], tasks: Sequence[str], budget: int, search: str
) -> Subset:
    """The subset of ``budget`` tasks with the highest ``score`` (ties: the first found,
    in the study's task order), by ``exhaustive`` enumeration or ``greedy`` growth."""
    if search == "exhaustive":
        return max(combinations(tasks, budget), key=score)
    chosen: Subset = ()
    for _ in range(budget):
        remaining = [task for task in tasks if task not in chosen]
        added = max(remaining, key=lambda task: score((*chosen, task)))
        chosen = tuple(task for task in tasks if task in (*chosen, added))
    return chosen


def interval(values: np.ndarray, question: PlanQuestion) -> tuple[float, float]:
    """The seeded percentile bootstrap interval of the mean of ``values``."""
    return bootstrap_interval(
        values, np.mean, question.bootstrap, question.confidence, question.seed
    )


def plan_table(results: pd.DataFrame, tasks: Sequence[str], question: PlanQuestion) -> pd.DataFrame:
    """Per algorithm, objective and budget: the chosen subset in sample (pooled over the
    participants, and per participant) and held out (per held-out participant, and pooled
    over them), with scores, intervals and the search used (columns ``PLAN_COLUMNS``)."""
    objectives = model_objectives(results, question.metric, question.horizon)
    rows: list[dict[str, object]] = []
    for algorithm in dict.fromkeys(objectives["algorithm"]):
        mine = objectives[objectives["algorithm"] == algorithm]
        for objective in OBJECTIVES:
            scores = SubsetScores(mine, objective, tasks)
            for budget in question.budgets:
                tag = {"algorithm": algorithm, "objective": objective, "budget": budget}
                rows += [{**tag, **row} for row in _budget_rows(scores, budget, question)]
    table = pd.DataFrame(rows, columns=list(PLAN_COLUMNS))
    table["participant"] = table["participant"].astype("Int64")
    return table


@dataclass(frozen=True)
class _Choice:
    """One chosen subset: where it was chosen, and the fold models it is scored on."""

    scope: str
    participant: int | None
    chosen: str
    chosen_on: str
    values: np.ndarray
    oracle: float = math.nan


def _budget_rows(
    scores: SubsetScores, budget: int, question: PlanQuestion
) -> list[dict[str, object]]:
    """The rows of one budget: pooled, per participant, held out, held out pooled."""
    search = search_used(question.search, len(scores.tasks), budget, question.max_exhaustive)

    def choose(group: Sequence[int]) -> Subset:
        return best_subset(lambda s: scores.score(s, group), scores.tasks, budget, search)

    def scored(scope: str, who: int | None, on: Sequence[int], subset: Subset) -> _Choice:
        values = scores.models(subset, [who] if who is not None else on)
        return _Choice(scope, who, subset_name(subset, scores.tasks), _group_name(on), values)

    everyone = scores.participants
    choices = [scored("pooled", None, everyone, choose(everyone))]
    own = {p: scored("participant", p, [p], choose([p])) for p in everyone}
    choices += own.values()
    if len(everyone) >= 2:
        held = []
        for q in everyone:
            others = [p for p in everyone if p != q]
            choice = scored("held_out", q, others, choose(others))
            held.append(replace(choice, oracle=float(own[q].values.mean())))
        choices += [*held, _held_out_pooled(held)]
    return [{**_row(choice, question), "search": search} for choice in choices]


def _held_out_pooled(held: list[_Choice]) -> _Choice:
    """Every held-out participant scored on the subset chosen without them."""
    return _Choice(
        "held_out_pooled",
        None,
        HELD_OUT_CHOICES.join(dict.fromkeys(choice.chosen for choice in held)),
        "all but the held-out participant",
        np.concatenate([choice.values for choice in held]),
        float(np.mean([choice.oracle for choice in held])),
    )


def _row(choice: _Choice, question: PlanQuestion) -> dict[str, object]:
    low, high = interval(choice.values, question)
    return {
        "scope": choice.scope,
        "participant": choice.participant,
        "chosen": choice.chosen,
        "chosen_on": choice.chosen_on,
        "score": float(choice.values.mean()),
        "low": low,
        "high": high,
        "models": len(choice.values),
        "oracle": choice.oracle,
    }


def _group_name(participants: Sequence[int]) -> str:
    if len(participants) == 1:
        return f"participant {participants[0]}"
    return "participants " + "+".join(str(p) for p in participants)
