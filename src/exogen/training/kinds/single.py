"""``single``: one home task of the participant, the paper's protocol (the default)."""

from __future__ import annotations

from typing import ClassVar, Literal

from exogen.training.kind import StudyScope, TrainingKind
from exogen.training.sets import TrainingSet, single_task_sets


class Single(TrainingKind):
    """Each task of the participant on its own: scored on its held-out folds (seen) and
    on the participant's other tasks whole (unseen)."""

    kind: Literal["single"] = "single"
    sets_are_tasks: ClassVar[bool] = True

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        return single_task_sets(participant, study.tasks)
