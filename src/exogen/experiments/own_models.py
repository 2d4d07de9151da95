"""One's own regressor in exogen: ``register_model`` adds a ``ModelSpec`` to the registry.

A registered model is a model like the built-in ones: a config names it under
``algorithms``, ``exogen.fit_model`` and ``exogen.build_model`` build it (standardized
inputs first, unless ``scaled=False``), a study tunes its ``tune_grid``, and the results
and the report show its ``display_name``. The registration lives in this process:
``run_study`` hands the registered specs to its workers with the registry
(``CarryingRegistry``), so a study with ``n_jobs`` > 1 finds them too (the factory must
be picklable: a class defined in a module or a notebook).

The unit store keys a unit by the model's name and parameters, not by its code (exogen
cannot see a user's source): after changing the estimator, give it a new name or a new
unit store (``RunOptions(unit_store=...)``), or earlier results are reused.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from exogen.errors import ConfigError
from exogen.evaluation.resolved import DefaultRegistry, ModelRegistry
from exogen.models import registry
from exogen.models.registry import RESIDUAL_INFIX, ModelSpec

#: the models registered in this process, by name
REGISTERED: dict[str, ModelSpec] = {}
_NAME = re.compile(r"[a-z][a-z0-9_]*")


def register_model(
    name: str,
    factory: Callable[..., Any],
    *,
    defaults: Mapping[str, Any] | None = None,
    display_name: str | None = None,
    summary: str = "a model registered by the user",
    tune_grid: Mapping[str, Sequence[Any]] | None = None,
    thread_param: str | None = None,
    seed_param: str | None = None,
    scaled: bool = True,
) -> ModelSpec:
    """Make one's own scikit-learn regressor available to configs, ``fit_model``,
    ``build_model`` and studies under ``name``.

    Parameters
    ----------
    name : str
        Lower case letters, digits and ``_``; not a built-in model's name
        (registering a name again replaces one's own earlier registration).
    factory : callable
        Builds the unfitted regressor from keyword parameters (a class is one); the
        regressor follows scikit-learn's contract (``fit``, ``predict``, ``get_params``)
        and predicts every output (2-D ``y``).
    defaults : mapping, optional
        The parameters it is built with unless a config sets them.
    display_name, summary : str, optional
        How tables, figures and ``exogen models`` name and describe it.
    tune_grid : mapping, optional
        Parameter -> candidates chosen by the study's inner cross-validation.
    thread_param, seed_param : str, optional
        The parameters that take the thread count (set to 1 in a study) and the seed.
    scaled : bool
        Whether inputs are standardized on the training data first.

    Returns
    -------
    ModelSpec
        The registry's entry.

    Examples
    --------
    >>> import exogen
    >>> from sklearn.linear_model import Lasso
    >>> spec = exogen.register_model(
    ...     "lasso", Lasso, defaults={"alpha": 0.01}, tune_grid={"alpha": [0.001, 0.01]}
    ... )
    >>> "lasso" in exogen.model_names(), spec.display_name
    (True, 'lasso')
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1}}}
    ... )
    >>> model = exogen.fit_model("lasso", participant=1, tasks=["H"], config=config)
    >>> model.metadata["resolved_params"]["alpha"] in (0.001, 0.01)
    True
    >>> from exogen.experiments.own_models import unregister_model
    >>> unregister_model("lasso")  # registered for this process only; gone now
    >>> "lasso" in exogen.model_names()
    False
    """
    _check_name(name)
    defaults = dict(defaults or {})
    _check_factory(name, factory, defaults, dict(tune_grid or {}), (thread_param, seed_param))
    spec = ModelSpec(
        name=name,
        display_name=display_name or name,
        summary=summary,
        defaults=defaults,
        factory=factory,
        tune_grid=dict(tune_grid or {}),
        thread_param=thread_param,
        seed_param=seed_param,
        scaled=scaled,
    )
    registry.MODELS[name] = spec
    REGISTERED[name] = spec
    return spec


def unregister_model(name: str) -> None:
    """Remove a model registered with ``register_model`` (a built-in one stays)."""
    if REGISTERED.pop(name, None) is not None:
        registry.MODELS.pop(name, None)


def _check_name(name: str) -> None:
    if not isinstance(name, str) or not _NAME.fullmatch(name) or RESIDUAL_INFIX in name:
        raise ConfigError(
            f"model name {name!r}: use lower case letters, digits and '_', starting with a "
            f"letter, without {RESIDUAL_INFIX!r}"
        )
    if name in registry.MODELS and name not in REGISTERED:
        raise ConfigError(
            f"model name {name!r} is a built-in model's; choose another (built-in: "
            f"{', '.join(n for n in registry.MODELS if n not in REGISTERED)})"
        )


def _check_factory(
    name: str,
    factory: Callable[..., Any],
    defaults: dict[str, Any],
    grid: dict[str, Any],
    named: tuple[str | None, ...],
) -> None:
    """The factory builds, with ``defaults``, an estimator whose parameters include every
    one the grid and the thread and seed names name."""
    try:
        estimator = factory(**defaults)
    except TypeError as exc:
        raise ConfigError(f"model {name!r}: the factory refuses the defaults ({exc})") from None
    missing = [m for m in ("fit", "predict", "get_params") if not hasattr(estimator, m)]
    if missing:
        raise ConfigError(
            f"model {name!r}: the factory's estimator lacks {', '.join(missing)} "
            "(a scikit-learn regressor is needed)"
        )
    known = set(estimator.get_params(deep=False))
    unknown = sorted({*grid, *(n for n in named if n is not None)} - known)
    if unknown:
        raise ConfigError(
            f"model {name!r}: unknown parameter(s) {', '.join(unknown)}; valid: "
            f"{', '.join(sorted(known))}"
        )


class CarryingRegistry(DefaultRegistry):
    """The default registry plus the registered ``specs``, which it installs wherever it
    is used (a worker process starts without them)."""

    def __init__(self, specs: Sequence[ModelSpec]):
        self.specs = tuple(specs)

    def _install(self) -> None:
        for spec in self.specs:
            registry.MODELS.setdefault(spec.name, spec)

    def model_names(self) -> tuple[str, ...]:
        self._install()
        return super().model_names()

    def get_spec(self, name: str) -> Any:
        self._install()
        return super().get_spec(name)

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Any:
        self._install()
        return super().build_model(name, params, n_threads=n_threads, random_state=random_state)


def study_registry() -> ModelRegistry:
    """What a study uses when none is injected: the default registry, carrying the
    registered models when there are some."""
    return CarryingRegistry(tuple(REGISTERED.values())) if REGISTERED else DefaultRegistry()
