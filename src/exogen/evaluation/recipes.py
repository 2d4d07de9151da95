"""The model recipes of a study, one per algorithm and horizon, and the rows its samples
need: built once when a study is resolved (``exogen.evaluation.resolved``).

A regressor learns the residual of the config's ``residual_of`` (a base of
``exogen.models.residual``); a reference (zero_delta, same_step, ridge) stays what it is,
the yardstick a residual model is measured by. The samples' margin follows from the
recipes and the references: a row before wherever the last step is read.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from exogen.config.study import StudyConfig
from exogen.errors import ConfigError, UnknownNameError
from exogen.models.recipe import ModelRecipe
from exogen.models.residual import ResidualBase, residual_base
from exogen.references import REFERENCES
from exogen.samples import DELTA_TARGETS, RowMargin, default_margin


def study_recipes(
    config: StudyConfig, specs: Mapping[str, Any], horizons: Sequence[int]
) -> dict[tuple[str, int], ModelRecipe]:
    """The recipe of every algorithm (``specs``: its registry spec by name) at every
    horizon."""
    base = residual_base_of(config)
    return {
        (name, horizon): recipe_of(config, spec, horizon, base)
        for name, spec in specs.items()
        for horizon in horizons
    }


def recipe_of(
    config: StudyConfig, spec: Any, horizon: int, base: ResidualBase | None
) -> ModelRecipe:
    """How the models of a registry ``spec`` are fed at ``horizon``: the config's inputs,
    history and target, the last step where the model or its residual ``base`` reads it
    (a regressor learns the residual of ``base``; a reference stays what it is)."""
    reads = getattr(spec, "reads", "inputs")
    base = base if getattr(spec, "kind", "regressor") == "regressor" else None
    return ModelRecipe(
        inputs=config.input_columns,
        target=config.target,
        horizon=horizon,
        history=config.history,
        history_form=config.history_form,
        reads_inputs=reads == "inputs",
        reads_last_step=reads == "last_step" or (base is not None and base.needs_last_step),
        residual_of=base,
    )


def residual_base_of(config: StudyConfig) -> ResidualBase | None:
    """The config's ``residual_of`` (None: none); a base that extrapolates the last step
    needs a target of changes."""
    if config.residual_of is None:
        return None
    try:
        base = residual_base(config.residual_of)
    except UnknownNameError as exc:
        raise ConfigError(f"field 'residual_of': {exc}") from None
    if base.needs_last_step and config.target not in DELTA_TARGETS:
        raise ConfigError(
            f"field 'residual_of': {base.name!r} extrapolates forward deltas: target must "
            f"be one of {', '.join(DELTA_TARGETS)} (got {config.target!r})"
        )
    return base


def check_residual_adapt(config: StudyConfig, adapted: Sequence[str]) -> None:
    """A residual model is not updated online (its correction would need the reference's
    prediction of every shot): a study cannot ask for both (``adapted``: the regressors
    the training updates online)."""
    if config.residual_of and adapted:
        raise ConfigError(
            f"field 'training.adapt': {', '.join(map(repr, adapted))} learn(s) the residual "
            f"of {config.residual_of!r} (field 'residual_of') and cannot be updated online; "
            "valid: adapt [] or residual_of null"
        )


def study_margin(config: StudyConfig, recipes: Iterable[ModelRecipe]) -> RowMargin:
    """The rows every sample of a study needs around it in its segment: the target's
    history and longest horizon, and a row before wherever the last step is read: by a
    model that learns the residual of a base reading it (a real step), or by a naive
    reference extrapolating it, as an algorithm or a yardstick (a real step unless
    ``reference_start`` is ``at_rest``: a step of 0 at a segment's first row; a rollout
    always reads real steps, since it extrapolates from the recorded stretch before its
    start). The same for every horizon and algorithm, so that all are scored on the same
    samples."""
    least = default_margin(config.target, config.history, max(config.horizons))
    base = residual_base_of(config)
    real = base is not None and base.needs_last_step
    extrapolates = any(REFERENCES[name].needs_last_step for name in config.references) or any(
        recipe.reads_last_step and recipe.residual_of is None for recipe in recipes
    )
    at_rest = config.reference_start == "at_rest" and "rollout" not in config.prediction
    needs = real or (extrapolates and not at_rest)
    return RowMargin(before=max(least.before, int(needs)), after=least.after)
