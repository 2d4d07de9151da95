"""A training set: what the fold models of one scored participant are trained on."""

from __future__ import annotations

from dataclasses import dataclass

from exogen.results import TRAIN_SEPARATOR


@dataclass(frozen=True)
class TrainingSet:
    """What the fold models of one scored ``participant`` are trained on.

    *Members*, each a (participant, task) whose selected samples are pooled, and, for
    few-shot, the first ``shots`` samples of one ``destination`` task of the scored
    participant. Each member is cut into its own folds
    (``exogen.evaluation.folds.pooled_fold_indices``): fold k trains on every member's
    training part of fold k. The scored participant's tasks that are members are scored on
    their held-out fold k; the others are scored whole (few-shot: only the destination, on
    its samples after the shots)."""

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
        """The ``train_tasks`` (and ``home_task``) of its results-table rows: the tasks
        joined by ``+`` (``V+LR``), a task's own name for a one-task set."""
        return TRAIN_SEPARATOR.join(self.tasks)

    @property
    def own(self) -> bool:
        """A set of one task of the scored participant, without shots: the paper's unit."""
        return self.members == ((self.participant, self.tasks[0]),) and not self.shots

    def own_tasks(self) -> tuple[str, ...]:
        """The members that are the scored participant's (scored on their held-out fold)."""
        return tuple(task for p, task in self.members if p == self.participant)


def single_task_sets(participant: int, tasks: tuple[str, ...]) -> list[TrainingSet]:
    """One set per task of the participant: the paper's home tasks."""
    return [TrainingSet(participant, ((participant, task),)) for task in tasks]


def pooled_sets(participant: int, subsets: list[tuple[str, ...]]) -> list[TrainingSet]:
    """One set per subset of the participant's tasks, its tasks pooled."""
    return [TrainingSet(participant, tuple((participant, t) for t in s)) for s in subsets]
