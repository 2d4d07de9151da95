"""``leave_one_task_out``: every task but one, pooled; scored on the one left out."""

from __future__ import annotations

import itertools
from typing import Literal

from exogen.training.kind import StudyScope, TrainingKind, check_two_tasks
from exogen.training.sets import TrainingSet, pooled_sets


class LeaveOneTaskOut(TrainingKind):
    """The subsets of all tasks but one (the domain-generalization protocol)."""

    kind: Literal["leave_one_task_out"] = "leave_one_task_out"

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        tasks = study.tasks
        return pooled_sets(participant, list(itertools.combinations(tasks, len(tasks) - 1)))

    def check(self, study: StudyScope) -> None:
        check_two_tasks(self.kind, study.tasks)
