"""The base of every training-set kind, and the checks several kinds share."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar

from pydantic import AfterValidator, Field

from exogen.errors import ConfigError
from exogen.strict import Strict
from exogen.training.sets import TrainingSet


def _distinct(values: list[Any] | None) -> list[Any] | None:
    """A list without repeats; numbers sorted (a set of sizes or counts has no order)."""
    if values is None:
        return values
    if len(set(values)) != len(values):
        raise ValueError(f"repeated values in {values}")
    return sorted(values) if all(isinstance(v, int) for v in values) else values


#: a config list whose values must be distinct (numbers are sorted)
Distinct = AfterValidator(_distinct)
#: the algorithms a few-shot study also updates online, unless ``adapt`` says otherwise
DEFAULT_ADAPT: tuple[str, ...] = ("lwpr",)


@dataclass(frozen=True)
class StudyScope:
    """What a kind's sets and checks depend on: the study's participants and tasks (in
    its order), its algorithms, and those whose model can be updated online."""

    participants: tuple[int, ...]
    tasks: tuple[str, ...]
    algorithms: tuple[str, ...] = ()
    adaptable: tuple[str, ...] = ()


class TrainingKind(Strict):
    """A kind of training set: its config fields, and the sets it yields.

    A subclass sets ``kind`` (a ``Literal`` of its name, the config's ``training.kind``),
    declares its own fields, and implements ``training_sets``; ``check`` refuses what the
    study's participants, tasks and algorithms cannot run, before anything is written."""

    kind: str
    #: its sets are single tasks of the scored participant, so a results row's
    #: ``home_task`` is a task (its tables may order tasks as categoricals)
    sets_are_tasks: ClassVar[bool] = False

    def training_sets(self, participant: int, study: StudyScope) -> list[TrainingSet]:
        """The scored ``participant``'s training sets, in results-table order."""
        raise NotImplementedError

    def check(self, study: StudyScope) -> None:
        """A ``ConfigError`` naming the field for what the study cannot run."""

    def shot_counts(self) -> list[int]:
        """The numbers of a destination task's samples added to training (0: none)."""
        return [0]

    def adapt_algorithms(self) -> tuple[str, ...]:
        """The algorithms whose home-trained model is also updated online on the shots."""
        return ()

    def key_params(self) -> dict[str, Any]:
        """The kind and its fields, as the summary records them (shot counts resolved)."""
        values = self.model_dump(mode="json")
        if "shots" in values:
            values["shots"] = self.shot_counts()
        return values


def check_two_tasks(kind: str, tasks: Sequence[str]) -> None:
    """A kind that leaves a task unseen needs at least two."""
    if len(tasks) < 2:
        raise ConfigError(
            f"field 'training.kind': {kind!r} needs at least 2 tasks; the study has "
            f"{len(tasks)} (field 'tasks')"
        )


class WithShots(TrainingKind):
    """A kind that may add the first samples of a destination task to training, and
    update an algorithm's home-trained model online on them (``adapt``)."""

    #: None: the kind's default counts (``default_shots``)
    shots: Annotated[list[Annotated[int, Field(ge=0, strict=True)]] | None, Distinct] = Field(
        None, min_length=1
    )
    adapt: Annotated[list[str], Distinct] = Field(default_factory=lambda: list(DEFAULT_ADAPT))
    default_shots: ClassVar[tuple[int, ...]] = (0,)

    def shot_counts(self) -> list[int]:
        return list(self.default_shots) if self.shots is None else self.shots

    def adapt_algorithms(self) -> tuple[str, ...]:
        return tuple(self.adapt)

    def check(self, study: StudyScope) -> None:
        for name in self.adapt:
            if name in study.algorithms and name not in study.adaptable:
                valid = ", ".join(study.adaptable) or "none of the study's algorithms"
                raise ConfigError(
                    f"field 'training.adapt': {name!r} cannot be updated online (its model "
                    f"has no partial_fit); valid: {valid}"
                )

    def shot_sets(self, bases: list[TrainingSet], destinations: list[list[str]]) -> list:
        """Each base set once per destination task (``destinations[i]`` for ``bases[i]``)
        and shot count above 0."""
        return [
            TrainingSet(base.participant, base.members, shots, destination)
            for base, targets in zip(bases, destinations, strict=True)
            for destination in targets
            for shots in self.shot_counts()
            if shots > 0
        ]


def check_shots(kind: TrainingKind, lengths: Mapping[tuple[int, str], int]) -> None:
    """Every shot count leaves at least two samples of every destination to score
    (``lengths``: (participant, task) -> selected samples)."""
    (participant, task), smallest = min(lengths.items(), key=lambda kv: kv[1])
    too_many = [n for n in kind.shot_counts() if n > 0 and n > smallest - 2]
    if too_many:
        raise ConfigError(
            f"field 'training.shots': {too_many[0]} leaves fewer than 2 samples of "
            f"participant {participant}, task {task} ({smallest} selected samples) to score; "
            f"valid: 0 to {smallest - 2} (or select more samples, field 'selection')"
        )
