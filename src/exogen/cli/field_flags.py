"""Flags for the config fields users change most (``history``, ``horizons``,
``references``, ``training``, ``backend``), each checked by the config's own pydantic field.

A flag's value is validated against the very field of ``StudyConfig`` (or
``TrainingConfig``, ``RunOptions``) it sets, with that field's type and constraints, so a
flag accepts exactly what the config file accepts, and a bad value is refused with the
flag's name, pydantic's reason and the valid values, before anything runs (exit 2). The
checks across fields (e.g. references need a delta target) run when the whole config is
built, as for a file.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from exogen.cli.common import split_ints, split_list
from exogen.errors import ConfigError

_LIST = "comma-separated or repeated"
HISTORY_FLAG = typer.Option(
    None, "--history", metavar="N", help="Previous steps of every input a model reads (0: none)."
)
HORIZONS_FLAG = typer.Option(
    None,
    "--horizons",
    metavar="N,...",
    help=f"Steps ahead to predict, {_LIST}, e.g. 1,5,10,20 (default: 1).",
)
REFERENCES_FLAG = typer.Option(
    None,
    "--references",
    metavar="NAME,...",
    help=f"Naive references to score skill against, {_LIST}: zero_delta, same_step ('' for none).",
)
TRAINING_FLAG = typer.Option(
    None,
    "--training",
    metavar="KIND",
    help="What each model trains on: single, subsets, leave_one_task_out, "
    "cross_participant or few_shot, with that kind's defaults (replaces the config file's "
    "training; docs/protocol.md 5.5).",
)
BACKEND_FLAG = typer.Option(
    None,
    "--backend",
    metavar="joblib|dask",
    help="How the work units run: joblib (local workers) or dask.",
)


def field_overrides(
    history: int | None,
    horizons: list[str] | None,
    references: list[str] | None,
    training: str | None,
    backend: str | None,
) -> dict[str, Any]:
    """The config overrides these flags give (a flag left out gives none), each value
    checked by the field it sets."""
    from exogen.config.run_options import RunOptions
    from exogen.config.study import StudyConfig

    given = {  # config field -> (the model that holds it, the flag, the flag's value)
        "history": (StudyConfig, "--history", history),
        "horizons": (StudyConfig, "--horizons", split_ints(horizons, "--horizons")),
        "references": (StudyConfig, "--references", split_list(references)),
        "backend": (RunOptions, "--backend", backend),
    }
    checked = {
        name: checked_value(model, name, flag, value)
        for name, (model, flag, value) in given.items()
        if value is not None
    }
    if training is not None:
        checked["training"] = {"kind": checked_kind(training)}
    return checked


def checked_kind(name: str) -> str:
    """A training kind's name (``exogen.training``), or a ``ConfigError`` naming the flag
    and the valid kinds."""
    from exogen.training.registry import training_kinds

    kinds = training_kinds()
    if name not in kinds:
        raise ConfigError(
            f"--training: {name!r} is not a training kind; valid: {', '.join(kinds)} "
            "(config field 'training.kind')"
        )
    return name


def checked_value(model: Any, field: str, flag: str, value: Any) -> Any:
    """``value`` validated as the config ``field`` (dotted: its last part is ``model``'s
    field), with the field's type and constraints; a ``ConfigError`` naming ``flag`` and
    ``field`` if it is not one."""
    from pydantic import TypeAdapter, ValidationError

    info = model.model_fields[field.rsplit(".", 1)[-1]]
    try:
        # the field's type with its constraints (ge, strict, ...), built at run time
        adapter: TypeAdapter[Any] = TypeAdapter(Annotated[info.annotation, info])  # type: ignore[arg-type]
        return adapter.validate_python(value)
    except ValidationError as exc:
        reasons = "; ".join(_reason(error) for error in exc.errors())
        raise ConfigError(f"{flag}: {reasons} (config field {field!r})") from None


def _reason(error: Any) -> str:
    """One pydantic error as 'what is wrong (got what)'; pydantic names the valid values
    of a choice ("Input should be 'a' or 'b'")."""
    return f"{error['msg']} (got {error['input']!r})"
