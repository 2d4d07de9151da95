"""What every exogen config model shares: strict fields, and one-line error messages.

A config error must name the field, what was given and what is valid, in one line (the
CLI prints it and exits 2); pydantic's own multi-line report does not, so every config
model derives from ``Strict`` and every loader turns a ``ValidationError`` into phrases
with ``describe_errors``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import get_args, get_origin

from pydantic import BaseModel, ConfigDict, ValidationError


class Strict(BaseModel):
    """A frozen model that refuses unknown fields (a typo must not be ignored)."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def describe_errors(
    exc: ValidationError, valid_fields: Callable[[Sequence[str]], Sequence[str]]
) -> list[str]:
    """One phrase per pydantic error: the field, what was wrong, what is valid.

    ``valid_fields(location)`` lists the fields of the (nested) model at ``location``, for
    the message about a field that does not exist."""
    messages = []
    for error in exc.errors():
        loc = [str(part) for part in error["loc"]]
        field = ".".join(loc) if loc else "config"
        if error["type"] == "extra_forbidden":
            valid = ", ".join(valid_fields(loc[:-1]))
            messages.append(f"field {field!r} is not a config field; valid: {valid}")
            continue
        given = error.get("input")
        reason = error["msg"].removeprefix("Value error, ")
        # a check across fields (a model validator) names its fields in its own words
        # (a nested model's validator may name the nested field itself)
        message = (
            f"field {field!r}: {reason}" if loc and not reason.startswith("field '") else reason
        )
        if not isinstance(given, Mapping):
            message += f" (got {given!r})"
        messages.append(message)
    return messages


def nested_fields(model: type[BaseModel], location: Sequence[str]) -> list[str]:
    """The field names of the model nested in ``model`` at ``location`` (the innermost
    model reached; list and optional annotations are looked through)."""
    for part in location:
        field = model.model_fields.get(part)
        if field is None:
            break
        annotation = field.annotation
        candidates = [annotation, *get_args(annotation)] if get_origin(annotation) else [annotation]
        nested = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
        if not nested:
            break
        model = nested[0]
    return list(model.model_fields)
