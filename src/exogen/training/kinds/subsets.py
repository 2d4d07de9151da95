"""``subsets``: every subset of the participant's tasks of each size in ``sizes``."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Annotated, Literal

from pydantic import Field

from exogen.errors import ConfigError
from exogen.training.kind import Distinct, StudyScope, TrainingKind, check_two_tasks
from exogen.training.sets import TrainingSet, pooled_sets

#: the most training sets the subsets of one participant may make: each is fitted once
#: per fold, algorithm and horizon (PeARL's six tasks make at most 62; 20 tasks and sizes
#: 1 to 10 would make 616,665, and their units' descriptions fill the memory first)
MAX_TRAINING_SETS = 10_000


def subset_count(n_tasks: int, sizes: Sequence[int]) -> int:
    """How many subsets of ``n_tasks`` tasks have one of the ``sizes``."""
    return sum(math.comb(n_tasks, size) for size in sizes)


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
        count = subset_count(n, self.sizes)
        if count > MAX_TRAINING_SETS:
            raise ConfigError(
                f"field 'training.sizes': subsets of size(s) {self.sizes} of {n} tasks are "
                f"{count:,} training sets per participant, above the bound of "
                f"{MAX_TRAINING_SETS:,}; choose fewer or smaller sizes, or fewer tasks"
            )
