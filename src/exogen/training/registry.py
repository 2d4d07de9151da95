"""Training-set kinds by name: the built-in ones (the modules of
``exogen.training.kinds``, found when first asked for) and those a user registers.

``parse_training`` turns the config's ``training`` mapping into its kind's model, with the
one-line errors of every config field. A config written by an earlier version holds every
kind's fields at their defaults (``config.yaml``): those are dropped, so that it still reads.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from collections.abc import Mapping
from typing import Any

from exogen.errors import ConfigError
from exogen.training import kinds
from exogen.training.kind import TrainingKind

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
_registered: dict[str, type[TrainingKind]] = {}


@functools.cache
def _builtin_kinds() -> dict[str, type[TrainingKind]]:
    """The ``KIND`` of every module of ``exogen.training.kinds``, by its name."""
    found: dict[str, type[TrainingKind]] = {}
    for module in pkgutil.iter_modules(kinds.__path__):
        kind = importlib.import_module(f"{kinds.__name__}.{module.name}").KIND
        found[kind.model_fields["kind"].default] = kind
    return found


def training_kinds() -> dict[str, type[TrainingKind]]:
    """Every kind by name: the built-in ones in the documented order, then the user's."""
    builtin = _builtin_kinds()
    order = ("single", "subsets", "leave_one_task_out", "cross_participant", "few_shot")
    return {**{n: builtin[n] for n in order if n in builtin}, **builtin, **_registered}


def register_training_kind(kind: type[TrainingKind]) -> type[TrainingKind]:
    """Make ``kind`` (a ``TrainingKind`` whose ``kind`` field defaults to its name)
    available to configs; usable as a class decorator."""
    name = kind.model_fields["kind"].default
    if not isinstance(name, str) or name in _builtin_kinds():
        raise ConfigError(f"training kind {name!r}: a new kind needs a name of its own")
    _registered[name] = kind
    return kind


def unregister_training_kind(name: str) -> None:
    """Remove a kind registered with ``register_training_kind``."""
    _registered.pop(name, None)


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
