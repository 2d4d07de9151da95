"""What a fitted model is trained as: a study config narrowed to one algorithm,
participant, set of tasks and horizon (``exogen.experiments.fitted.fit_model``).

Kept apart from the fitting so that a choice candidate's config file (``OUT/candidates/
NAME/config.yaml`` of ``exogen choose``) and a study's config resolve to a fitted model's
config by one rule, checked before any data is read.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from exogen.config.study import StudyConfig, build_config
from exogen.errors import ConfigError
from exogen.evaluation.resolved import sample_horizons
from exogen.experiments.entry_checks import checked_fit_arguments


def fit_config(
    config: StudyConfig | None,
    algorithm: str,
    params: Mapping[str, Any] | None,
    participant: int,
    tasks: Sequence[str],
) -> StudyConfig:
    """``config`` restricted to one algorithm, participant and tasks: the algorithm's
    parameters are the config's for it (``algorithms: {name: {...}}``), ``params`` over
    them, so that a study's or a choice candidate's config file (``OUT/candidates/NAME/
    config.yaml`` of ``exogen choose``) fits the model it scored. A fitted model pools its
    tasks, so the config's ``training`` (which training sets a study runs) is left out."""
    listed = checked_fit_arguments(config, params, tasks)
    base = config if config is not None else build_config()
    raw = base.model_dump(mode="json")
    own = (raw.pop("algorithms") or {}).get(algorithm) or {}
    raw.pop("training")
    raw |= {
        "algorithms": {algorithm: {**own, **(params or {})}},
        "participants": [participant],
        "tasks": listed,
    }
    return build_config(raw, source="fit")


def fit_horizon(config: StudyConfig, horizon: int | None) -> int:
    """The one horizon a fitted model predicts: ``horizon``, or the config's only one."""
    valid = sample_horizons(config)
    if horizon is None:
        if len(config.horizons) > 1:
            raise ConfigError(
                f"field 'horizons': the config has horizons {config.horizons} and a fitted "
                "model predicts one: choose one (--horizon)"
            )
        return config.horizons[0]
    if horizon not in valid:
        raise ConfigError(
            f"field 'horizon': {horizon} is not a horizon of the config; valid: "
            f"{', '.join(map(str, valid))}"
        )
    return horizon
