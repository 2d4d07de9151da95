"""``cross_participant``: the other participants' recordings."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Literal

from pydantic import Field

from exogen.errors import ConfigError
from exogen.training.kind import Distinct, WithShots
from exogen.training.sets import TrainingSet


class CrossParticipant(WithShots):
    """The other participants' recordings of the same task (``tasks: same``) or of every
    task (``all``), with the scored participant's own recordings of ``own_tasks`` added;
    with ``shots``, each set also with the first n samples of each of the participant's
    tasks that are not members, as in few_shot."""

    kind: Literal["cross_participant"] = "cross_participant"
    tasks: Literal["same", "all"] = "same"
    own_tasks: Annotated[list[str], Distinct] = Field(default_factory=list)

    def training_sets(
        self, participant: int, participants: tuple[int, ...], tasks: tuple[str, ...]
    ) -> list[TrainingSet]:
        others = [p for p in participants if p != participant]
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

    def check(
        self,
        participants: Sequence[int],
        tasks: Sequence[str],
        algorithms: Sequence[str],
        adaptable: Sequence[str],
    ) -> None:
        if len(participants) < 2:
            raise ConfigError(
                "field 'training.kind': 'cross_participant' trains on the other participants "
                f"and needs at least 2; the study has {len(participants)} (field 'participants')"
            )
        unknown = [task for task in self.own_tasks if task not in tasks]
        if unknown:
            raise ConfigError(
                f"field 'training.own_tasks': {unknown[0]!r} is not a task of the study; "
                f"valid: {', '.join(tasks)}"
            )
        super().check(participants, tasks, algorithms, adaptable)


KIND = CrossParticipant
