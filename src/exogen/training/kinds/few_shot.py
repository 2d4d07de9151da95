"""``few_shot``: a home task plus the first n samples of another task."""

from __future__ import annotations

from typing import ClassVar, Literal

from exogen.training.kind import StudyScope, WithShots, check_two_tasks
from exogen.training.sets import TrainingSet, single_task_sets

#: the few-shot target (R^2 in percent) of a study that sets none
DEFAULT_TARGET = 50.0


class FewShot(WithShots):
    """The one-task sets, and each home task plus the first n samples of each other task
    for each n in ``shots``, scored on that task's remaining samples; the algorithms in
    ``adapt`` are also trained on the home task alone and then updated online
    (``partial_fit``) on the n samples. ``target`` is the score (R^2 in percent) whose
    smallest n is reported (``exogen.analysis.few_shot.shots_to_reach``)."""

    kind: Literal["few_shot"] = "few_shot"
    target: float = DEFAULT_TARGET
    sets_are_tasks: ClassVar[bool] = True
    default_shots: ClassVar[tuple[int, ...]] = (0, 50, 200, 1000)

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        singles = single_task_sets(participant, study.tasks)
        others = [[t for t in study.tasks if t != base.tasks[0]] for base in singles]
        return singles + self.shot_sets(singles, others)

    def check(self, study: StudyScope) -> None:
        check_two_tasks(self.kind, study.tasks)
        super().check(study)
