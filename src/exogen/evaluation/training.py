"""The training sets of a study (config field ``training``) and their checks.

A *training set* is what one family of fold models is trained on: *members*, each a
(participant, task) whose selected samples are pooled, and, for few-shot, the first
``shots`` samples of one ``destination`` task of the scored participant. Each member is cut
into its own folds (``exogen.evaluation.folds.pooled_fold_indices``): fold k trains on
every member's training part of fold k. The scored participant's tasks that are members
are scored on their held-out fold k; the others are scored whole (few-shot: only the
destination, on its samples after the shots). ``docs/protocol.md`` has the whole rule.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from exogen.config.study import TrainingConfig
from exogen.errors import ConfigError
from exogen.results import TRAIN_SEPARATOR


@dataclass(frozen=True)
class TrainingSet:
    """What the fold models of one scored ``participant`` are trained on (see module)."""

    participant: int
    members: tuple[tuple[int, str], ...]
    shots: int = 0
    destination: str | None = None

    @property
    def tasks(self) -> tuple[str, ...]:
        """The members' tasks, each once, in member order (which is the study's)."""
        return tuple(dict.fromkeys(task for _, task in self.members))

    @property
    def participants(self) -> tuple[int, ...]:
        return tuple(sorted({p for p, _ in self.members}))

    @property
    def name(self) -> str:
        """The ``home_task`` (and ``train_tasks``) of its results-table rows."""
        return TRAIN_SEPARATOR.join(self.tasks)

    @property
    def own(self) -> bool:
        """A set of one task of the scored participant, without shots: the paper's unit."""
        return self.members == ((self.participant, self.tasks[0]),) and not self.shots

    def own_tasks(self) -> tuple[str, ...]:
        """The members that are the scored participant's (scored on their held-out fold)."""
        return tuple(task for p, task in self.members if p == self.participant)


def training_sets(
    training: TrainingConfig, participants: Sequence[int], tasks: Sequence[str]
) -> dict[int, list[TrainingSet]]:
    """Per scored participant, its training sets in table order."""
    return {p: _sets_of(training, p, participants, tasks) for p in participants}


def _sets_of(
    training: TrainingConfig, participant: int, participants: Sequence[int], tasks: Sequence[str]
) -> list[TrainingSet]:
    kind = training.kind
    if kind == "cross_participant":
        return _cross_participant(training, participant, participants, tasks)
    singles = [TrainingSet(participant, ((participant, task),)) for task in tasks]
    if kind == "single":
        return singles
    if kind == "few_shot":
        return singles + [
            TrainingSet(participant, ((participant, home),), shots, destination)
            for home, destination in itertools.permutations(tasks, 2)
            for shots in training.shot_counts()
            if shots > 0
        ]
    sizes = [len(tasks) - 1] if kind == "leave_one_task_out" else training.sizes
    return [
        TrainingSet(participant, tuple((participant, task) for task in subset))
        for size in sizes
        for subset in itertools.combinations(tasks, size)
    ]


def _cross_participant(
    training: TrainingConfig, participant: int, participants: Sequence[int], tasks: Sequence[str]
) -> list[TrainingSet]:
    """The other participants' recordings (of one task each, or of all), with the scored
    participant's ``own_tasks`` added; members in the study's task order. With shots,
    each set also with the first n samples of each of the participant's tasks (that are
    not members)."""
    others = [p for p in participants if p != participant]
    groups = [[task] for task in tasks] if training.tasks == "same" else [list(tasks)]
    sets = []
    for group in groups:
        members = [(p, task) for task in group for p in others]
        members += [(participant, task) for task in training.own_tasks]
        order = {task: i for i, task in enumerate(tasks)}
        members.sort(key=lambda m: (order[m[1]], m[0]))
        sets.append(TrainingSet(participant, tuple(members)))
    return sets + [
        TrainingSet(participant, base.members, shots, destination)
        for base in sets
        for destination in tasks
        if destination not in base.own_tasks()
        for shots in training.shot_counts()
        if shots > 0
    ]


def check_training(
    training: TrainingConfig,
    participants: Sequence[int],
    tasks: Sequence[str],
    algorithms: Sequence[str],
    adaptable: Sequence[str],
) -> None:
    """A ``ConfigError`` naming the field and its valid values for a training config the
    study's participants, tasks and algorithms cannot run (before anything is written).

    ``adaptable``: the study's algorithms whose model can be updated online."""
    n = len(tasks)
    if training.kind == "subsets":
        bad = [size for size in training.sizes if not 1 <= size <= n - 1]
        if bad:
            raise ConfigError(
                f"field 'training.sizes': {bad[0]} is out of range; valid: 1 to {n - 1} "
                f"(a training set leaves at least one of the study's {n} tasks unseen)"
            )
    if training.kind in ("subsets", "leave_one_task_out", "few_shot") and n < 2:
        raise ConfigError(
            f"field 'training.kind': {training.kind!r} needs at least 2 tasks; the study has "
            f"{n} (field 'tasks')"
        )
    if training.kind == "cross_participant":
        _check_cross_participant(training, participants, tasks)
    if training.kind in ("few_shot", "cross_participant"):
        for name in training.adapt:
            if name in algorithms and name not in adaptable:
                valid = ", ".join(adaptable) or "none of the study's algorithms"
                raise ConfigError(
                    f"field 'training.adapt': {name!r} cannot be updated online (its model "
                    f"has no partial_fit); valid: {valid}"
                )


def _check_cross_participant(
    training: TrainingConfig, participants: Sequence[int], tasks: Sequence[str]
) -> None:
    if len(participants) < 2:
        raise ConfigError(
            "field 'training.kind': 'cross_participant' trains on the other participants and "
            f"needs at least 2; the study has {len(participants)} (field 'participants')"
        )
    unknown = [task for task in training.own_tasks if task not in tasks]
    if unknown:
        raise ConfigError(
            f"field 'training.own_tasks': {unknown[0]!r} is not a task of the study; "
            f"valid: {', '.join(tasks)}"
        )


def check_shots(training: TrainingConfig, lengths: Mapping[tuple[int, str], int]) -> None:
    """Every shot count leaves at least two samples of every destination to score
    (``lengths``: (participant, task) -> selected samples)."""
    (participant, task), smallest = min(lengths.items(), key=lambda kv: kv[1])
    too_many = [n for n in training.shot_counts() if n > 0 and n > smallest - 2]
    if too_many:
        raise ConfigError(
            f"field 'training.shots': {too_many[0]} leaves fewer than 2 samples of "
            f"participant {participant}, task {task} ({smallest} selected samples) to score; "
            f"valid: 0 to {smallest - 2} (or select more samples, field 'selection')"
        )
