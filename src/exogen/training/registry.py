"""Training-set kinds by name: the built-in ones (``BUILTIN``) and those a user registers
(``register_training_kind``), in one registry (``REGISTRY``, the pattern of
``exogen.registry``).

``parse_training`` turns the config's ``training`` mapping into its kind's model, with the
one-line errors of every config field. A config written by an earlier version holds every
kind's fields at their defaults (``config.yaml``): those are dropped, so that it still reads.
"""

# no ``from __future__ import annotations``: the kind the Examples define is a pydantic
# model, whose annotations must be objects when the doctest runs in this module's names
from collections.abc import Mapping
from typing import Any

from exogen.errors import ConfigError
from exogen.registry import Registry
from exogen.training.kind import TrainingKind
from exogen.training.kinds.cross_participant import CrossParticipant
from exogen.training.kinds.few_shot import FewShot
from exogen.training.kinds.leave_one_task_out import LeaveOneTaskOut
from exogen.training.kinds.single import Single
from exogen.training.kinds.subsets import Subsets

#: the fields (and defaults) of the single training model of versions before the kinds:
#: such a value of a field the kind does not read is what that version wrote back
LEGACY_DEFAULTS: dict[str, Any] = {
    "sizes": [1, 2, 3, 4, 5],
    "tasks": "same",
    "own_tasks": [],
    "shots": None,
    "adapt": ["lwpr"],
    "target": 50.0,
}


def kind_name(kind: type[TrainingKind]) -> Any:
    """The name a kind's config gives (the default of its ``kind`` field)."""
    return kind.model_fields["kind"].default


#: the kinds that come with exogen, by name, in the documented order
BUILTIN: dict[str, type[TrainingKind]] = {
    kind_name(kind): kind for kind in (Single, Subsets, LeaveOneTaskOut, CrossParticipant, FewShot)
}
#: every kind by name: the built-in ones and those a user registers
REGISTRY: Registry[type[TrainingKind]] = Registry("training kind", BUILTIN)


def training_kinds() -> dict[str, type[TrainingKind]]:
    """Every kind by name: the built-in ones in the documented order, then the user's."""
    return dict(REGISTRY)


def register_training_kind(name: str, kind: type[TrainingKind]) -> type[TrainingKind]:
    """Make one's own kind of training set available to configs as ``training.kind: name``.

    A kind is a config model: a subclass of ``exogen.training.kind.TrainingKind`` with a
    field ``kind: Literal["<name>"] = "<name>"``, its own fields (checked like every
    config field), ``training_sets(participant, study)``, which returns the participant's
    ``TrainingSet``s (members pooled), and optionally ``check(study)``, which raises a
    ``ConfigError`` naming the field for what the study cannot run. The study, the unit
    keys (the members are in them) and the results pick it up; it lives in this process
    (a study builds its training sets in the process that runs it).

    Parameters
    ----------
    name : str
        The name a config's ``training.kind`` gives: the default of the class's ``kind``
        field, and not a built-in kind's (registering a name again replaces one's own
        earlier registration).
    kind : type
        The ``TrainingKind`` subclass.

    Returns
    -------
    type
        ``kind``.

    Examples
    --------
    >>> from typing import Literal
    >>> import exogen
    >>> from exogen.training.kind import StudyScope, TrainingKind
    >>> from exogen.training.sets import TrainingSet
    >>> class FirstTask(TrainingKind):  # the participant's first task only
    ...     kind: Literal["first_task"] = "first_task"
    ...     def training_sets(self, participant, study):
    ...         return [TrainingSet(participant, ((participant, study.tasks[0]),))]
    >>> _ = exogen.register_training_kind("first_task", FirstTask)
    >>> config = exogen.build_config({"training": {"kind": "first_task"}})
    >>> [s.name for s in config.training.training_sets(1, StudyScope((1,), ("H", "V")))]
    ['H']
    >>> exogen.register_training_kind("single", FirstTask)
    Traceback (most recent call last):
    ...
    exogen.errors.ConfigError: training kind name 'single' is a built-in training kind's; ...
    >>> exogen.unregister_training_kind("first_task")  # registered for this process only
    """
    REGISTRY.check_new(name)
    if not isinstance(kind, type) or not issubclass(kind, TrainingKind):
        raise ConfigError(f"training kind {name!r}: {kind!r} is not a TrainingKind subclass")
    if kind_name(kind) != name:
        raise ConfigError(
            f"training kind {name!r}: the class's field 'kind' defaults to "
            f"{kind_name(kind)!r}; give it Literal[{name!r}] = {name!r}"
        )
    return REGISTRY.register(name, kind)


def unregister_training_kind(name: str) -> None:
    """Forget one's own kind of training set: a config's ``training.kind`` naming it is
    refused again. A built-in kind's name, or one never registered, changes nothing.

    Parameters
    ----------
    name : str
        The name given to ``register_training_kind``.

    Examples
    --------
    >>> import exogen
    >>> exogen.unregister_training_kind("single")  # a built-in kind stays
    >>> exogen.build_config({"training": {"kind": "single"}}).training.kind
    'single'
    """
    REGISTRY.unregister(name)


def parse_training(value: Any) -> Any:
    """The kind's model for a config's ``training`` mapping (anything else as it is, for
    pydantic to refuse). A ``ValueError`` names the field and its valid values."""
    if not isinstance(value, Mapping):
        return value
    known = training_kinds()
    name = value.get("kind", "single")
    kind = known.get(name) if isinstance(name, str) else None
    if kind is None:
        raise ValueError(
            f"field 'training.kind': {name!r} is not a training kind; valid: {', '.join(known)}"
        )
    read = [field for field in kind.model_fields if field != "kind"]
    fields = {}
    for field, given in value.items():
        if field in kind.model_fields:
            fields[field] = given
        elif field in LEGACY_DEFAULTS and given == LEGACY_DEFAULTS[field]:
            continue
        elif field in LEGACY_DEFAULTS or any(field in k.model_fields for k in known.values()):
            raise ValueError(
                f"field 'training.{field}' is not read by kind {name!r} "
                f"(its fields: {', '.join(read) or 'none'})"
            )
        else:
            valid = ", ".join(["kind", *read])
            raise ValueError(f"field 'training.{field}' is not a config field; valid: {valid}")
    return kind.model_validate(fields)
