"""``cross_participant``: the other participants' recordings."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from exogen.errors import ConfigError
from exogen.training.kind import Distinct, StudyScope, WithShots
from exogen.training.sets import TrainingSet


class CrossParticipant(WithShots):
    """The other participants' recordings of the same task (``tasks: same``) or of every
    task (``all``), with the scored participant's own recordings of ``own_tasks`` added;
    with ``shots``, each set also with the first n samples of each of the participant's
    tasks that are not members, as in few_shot."""

    kind: Literal["cross_participant"] = "cross_participant"
    tasks: Literal["same", "all"] = "same"
    own_tasks: Annotated[list[str], Distinct] = Field(default_factory=list)

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        tasks = study.tasks
        others = [p for p in study.participants if p != participant]
        groups = [[task] for task in tasks] if self.tasks == "same" else [list(tasks)]
        order = {task: i for i, task in enumerate(tasks)}
        sets = []
        for group in groups:
            members = [(p, task) for task in group for p in others]
            members += [(participant, task) for task in self.own_tasks]
            members.sort(key=lambda m: (order[m[1]], m[0]))
            sets.append(TrainingSet(participant, tuple(members)))
        destinations = [[t for t in tasks if t not in base.own_tasks()] for base in sets]
        return sets + self.shot_sets(sets, destinations)

    def check(self, study: StudyScope) -> None:
        if len(study.participants) < 2:
            raise ConfigError(
                "field 'training.kind': 'cross_participant' trains on the other participants "
                f"and needs at least 2; the study has {len(study.participants)} "
                "(field 'participants')"
            )
        unknown = [task for task in self.own_tasks if task not in study.tasks]
        if unknown:
            raise ConfigError(
                f"field 'training.own_tasks': {unknown[0]!r} is not a task of the study; "
                f"valid: {', '.join(study.tasks)}"
            )
        super().check(study)
