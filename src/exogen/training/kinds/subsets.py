"""``subsets``: every subset of the participant's tasks of each size in ``sizes``."""

from __future__ import annotations

import itertools
from typing import Annotated, Literal

from pydantic import Field

from exogen.errors import ConfigError
from exogen.training.kind import Distinct, StudyScope, TrainingKind, check_two_tasks
from exogen.training.sets import TrainingSet, pooled_sets


class Subsets(TrainingKind):
    """Every subset of each size in ``sizes``, its tasks pooled; each leaves at least
    one task of the study unseen."""

    kind: Literal["subsets"] = "subsets"
    sizes: Annotated[list[Annotated[int, Field(ge=1, strict=True)]], Distinct] = Field(
        default_factory=lambda: [1, 2, 3, 4, 5], min_length=1
    )

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        tasks = study.tasks
        subsets = [s for size in self.sizes for s in itertools.combinations(tasks, size)]
        return pooled_sets(participant, subsets)

    def check(self, study: StudyScope) -> None:
        n = len(study.tasks)
        bad = [size for size in self.sizes if not 1 <= size <= n - 1]
        if bad:
            raise ConfigError(
                f"field 'training.sizes': {bad[0]} is out of range; valid: 1 to {n - 1} "
                f"(a training set leaves at least one of the study's {n} tasks unseen)"
            )
        check_two_tasks(self.kind, study.tasks)
