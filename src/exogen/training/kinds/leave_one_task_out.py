"""``leave_one_task_out``: every task but one, pooled; scored on the one left out."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Literal

from exogen.training.kind import TrainingKind, check_two_tasks
from exogen.training.sets import TrainingSet, pooled_sets


class LeaveOneTaskOut(TrainingKind):
    """The subsets of all tasks but one (the domain-generalization protocol)."""

    kind: Literal["leave_one_task_out"] = "leave_one_task_out"

    def training_sets(
        self, participant: int, participants: tuple[int, ...], tasks: tuple[str, ...]
    ) -> list[TrainingSet]:
        return pooled_sets(participant, list(itertools.combinations(tasks, len(tasks) - 1)))

    def check(
        self,
        participants: Sequence[int],
        tasks: Sequence[str],
        algorithms: Sequence[str],
        adaptable: Sequence[str],
    ) -> None:
        check_two_tasks(self.kind, tasks)


KIND = LeaveOneTaskOut
