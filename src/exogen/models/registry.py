"""The study's regressors by name: name -> defaults + factory of an unfitted pipeline.

Every model is ``Pipeline([("scale", GuardedStandardScaler), ("model", regressor)])`` so
that inputs are standardized on the training data only (``docs/protocol.md``); outputs
are not scaled. The defaults are the paper's settings, or ours where the paper leaves a
value open (then ``docs/protocol.md`` says so). Adding a regressor means adding one
``ModelSpec`` to ``MODELS`` below; nothing else names a model, and ``display_name`` is the
one place that spells a name for people (tables, figures, the paper's comparison). A
user's own regressor joins them in ``REGISTRY`` with ``register_model``
(``exogen.register_model``; ``exogen.registry`` has the pattern every registry shares).

Threads: ``thread_param`` names the parameter that sets a model's own threads, and
``build_model(n_threads=...)`` sets it, so a runner that parallelises over fits can keep
each fit single-threaded. Models without one (SVR, MLP, GPR) spend their time in BLAS or
libsvm; limit BLAS threads with ``threadpoolctl`` in the runner if needed.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from sklearn.base import BaseEstimator
from sklearn.linear_model import Ridge
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import Pipeline
from xgboost import XGBRegressor

from exogen.errors import ConfigError, UnknownNameError
from exogen.models.constraints import XGBOOST_CONSTRAINTS
from exogen.models.gpr import GaussianProcess
from exogen.models.kernels import paper_kernel
from exogen.models.knn import WeightedKNNRegressor
from exogen.models.lwpr import LWPR
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor
from exogen.models.scalable import NystroemSVR, SparseGPR
from exogen.models.scaling import GuardedStandardScaler
from exogen.models.svr import MultiOutputKernelSVR
from exogen.registry import Registry


@dataclass(frozen=True)
class ModelSpec:
    """A registered regressor: its defaults, how to build it, and what a study may vary.

    ``name`` is the registry's key (lower case, as results tables store it);
    ``display_name`` is how people read it, spelled as the paper does."""

    name: str
    display_name: str
    summary: str
    defaults: Mapping[str, Any]
    factory: Callable[..., BaseEstimator]
    tune_grid: Mapping[str, Sequence[Any]] = field(default_factory=dict)
    thread_param: str | None = None
    seed_param: str | None = None
    #: ``regressor`` (the paper's six) or ``reference`` (what a learned model must beat;
    #: run only when a study asks for them or measures skill)
    kind: Literal["regressor", "reference"] = "regressor"
    #: what the model reads: the study's inputs, or the last step of each output
    #: (constant-velocity extrapolation; ``exogen.models.recipe``)
    reads: Literal["inputs", "last_step"] = "inputs"
    #: whether inputs are standardized first (a naive reference reads them as they are)
    scaled: bool = True
    #: the parameter that receives the prediction horizon, if the model uses it
    horizon_param: str | None = None
    #: what each parameter accepts, for a library estimator that declares no
    #: ``_parameter_constraints`` of its own (``exogen.models.constraints``)
    constraints: Mapping[str, Sequence[Any]] | None = None
    #: the exact model this one is a scalable approximation of (run only when a study
    #: names it, or its ``approximations`` put it in the exact model's place)
    approximates: str | None = None

    def parameter_names(self) -> tuple[str, ...]:
        """Every parameter the regressor accepts (its ``get_params``), sorted."""
        regressor = self.factory(**copy.deepcopy(dict(self.defaults)))
        return tuple(sorted(regressor.get_params(deep=False)))


MODELS: dict[str, ModelSpec] = {
    spec.name: spec
    for spec in (
        ModelSpec(
            name="lwpr",
            display_name="LWPR",
            summary="locally weighted projection regression (Vijayakumar et al. 2005), D = r * I",
            defaults=LWPR().get_params(deep=False),
            factory=LWPR,
            # a scalar init_D means r * I; wider fields (smaller init_D) than the library's 25:
            # on 250 averaged samples, 2 and above leave most inner-fold points outside every
            # field (no prediction), and on some tasks 0.1 and 0.5 do too
            tune_grid={"init_D": [0.01, 0.03, 0.1, 0.5, 2.0]},
            seed_param="random_state",
        ),
        ModelSpec(
            name="knn",
            display_name="KNN",
            summary="k nearest neighbours weighted (1/(1+d))^p, Euclidean on standardized inputs",
            defaults={"n_neighbors": 5, "weight_power": 1.0},
            factory=WeightedKNNRegressor,
            thread_param="n_jobs",
        ),
        ModelSpec(
            name="svr",
            display_name="SVR",
            summary="epsilon-SVR per output, kernel 1^2 + Matern(2, 1.5) + White(1), shared Gram",
            defaults={"kernel": paper_kernel(), "C": 1.0, "epsilon": 0.1},
            factory=MultiOutputKernelSVR,
        ),
        ModelSpec(
            name="xgboost",
            display_name="XGBoost",
            summary="gradient-boosted trees (xgboost), library defaults, multi-output",
            defaults={},
            factory=XGBRegressor,
            thread_param="n_jobs",
            seed_param="random_state",
            constraints=XGBOOST_CONSTRAINTS,
        ),
        ModelSpec(
            name="mlp",
            display_name="MLP",
            summary="multilayer perceptron, ReLU, one hidden layer of 100, L-BFGS",
            defaults={
                "hidden_layer_sizes": (100,),
                "activation": "relu",
                "solver": "lbfgs",
                "max_iter": 500,
            },
            factory=MLPRegressor,
            seed_param="random_state",
        ),
        ModelSpec(
            name="gpr",
            display_name="GPR",
            summary="Gaussian process, SVR's kernel optimised by marginal likelihood",
            # normalize_y: the outputs (deltas of angles and velocities) differ in scale by
            # a factor of about 30 while the kernel's hyperparameters are shared by all
            # outputs; standardizing each output makes the shared kernel and its starting
            # values (signal 1, noise 1) fit every output. Predictions and standard
            # deviations are returned in the original units.
            defaults={"kernel": paper_kernel(), "normalize_y": True, "n_restarts_optimizer": 0},
            factory=GaussianProcess,
            seed_param="random_state",
        ),
    )
}


#: the naive references of ``exogen.references`` run as algorithms, and ridge
REFERENCES: tuple[ModelSpec, ...] = (
    ModelSpec(
        name="zero_delta",
        display_name="zero_delta",
        summary=f"reference: {ZeroDeltaRegressor.reference.summary}",
        defaults={},
        factory=ZeroDeltaRegressor,
        kind="reference",
        scaled=False,
    ),
    ModelSpec(
        name="same_step",
        display_name="same_step",
        summary=f"reference: {SameStepRegressor.reference.summary}",
        defaults={"horizon": 1},
        factory=SameStepRegressor,
        kind="reference",
        reads="last_step",
        scaled=False,
        horizon_param="horizon",
    ),
    ModelSpec(
        name="ridge",
        display_name="Ridge",
        summary="reference: linear model (scikit-learn Ridge), alpha by inner CV",
        defaults={"alpha": 1.0},
        factory=Ridge,
        tune_grid={"alpha": [0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]},
        kind="reference",
    ),
)
#: scalable twins of the exact kernel models, for every valid sample (``full`` preset)
APPROXIMATIONS: tuple[ModelSpec, ...] = (
    ModelSpec(
        name="svr_nystroem",
        display_name="SVR (Nystroem)",
        summary="SVR's loss per output on Nystroem features of its kernel (1000 inducing points)",
        defaults={"kernel": paper_kernel(), "C": 1.0, "epsilon": 0.1, "n_components": 1000},
        factory=NystroemSVR,
        seed_param="random_state",
        approximates="svr",
    ),
    ModelSpec(
        name="gpr_sparse",
        display_name="GPR (sparse)",
        summary="subset-of-regressors GP, 1000 inducing points, kernel learnt on 1000 samples",
        defaults={
            "kernel": paper_kernel(),
            "n_inducing": 1000,
            "n_hyperparameter_samples": 1000,
            "normalize_y": True,
        },
        factory=SparseGPR,
        seed_param="random_state",
        approximates="gpr",
    ),
)
MODELS.update({spec.name: spec for spec in REFERENCES})
MODELS.update({spec.name: spec for spec in APPROXIMATIONS})
NAIVE_REFERENCES = (ZeroDeltaRegressor, SameStepRegressor)
#: every model by name: the built-in ones (``MODELS``) and those a user registers
#: (``register_model``)
REGISTRY: Registry[ModelSpec] = Registry("model", MODELS)


def model_names() -> tuple[str, ...]:
    """Every registered name, in the study's order (the built-in ones, then the user's).

    Examples
    --------
    >>> import exogen
    >>> exogen.model_names()[:6]
    ('lwpr', 'knn', 'svr', 'xgboost', 'mlp', 'gpr')
    """
    return tuple(REGISTRY)


def learned_names() -> tuple[str, ...]:
    """The models that learn from their inputs: the regressors and ridge, not the naive
    references (which read only the last step, or nothing)."""
    return tuple(n for n, spec in REGISTRY.items() if spec.factory not in NAIVE_REFERENCES)


def get_spec(name: str) -> ModelSpec:
    """The spec of ``name``; ``UnknownNameError`` lists the registered names."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownNameError("algorithm", name, model_names()) from None


#: what joins a residual model's algorithm and its reference in the results
#: (``xgboost_res_same_step``: XGBoost learning what constant velocity misses;
#: ``exogen.models.recipe.ModelRecipe.result_name``)
RESIDUAL_INFIX = "_res_"


def display_name(name: str) -> str:
    """How ``name`` is spelled for people (``xgboost`` -> ``XGBoost``), as in the paper;
    a residual model as ``XGBoost (residual of same_step)``.

    A name that is not registered (a results table made with another registry) is shown
    as it is."""
    spec = REGISTRY.get(name)
    if spec is not None:
        return spec.display_name
    base, infix, reference = name.rpartition(RESIDUAL_INFIX)
    if infix and base in REGISTRY and reference in REGISTRY:
        return f"{REGISTRY[base].display_name} (residual of {REGISTRY[reference].display_name})"
    return name


def build_model(
    name: str,
    params: Mapping[str, Any] | None = None,
    *,
    n_threads: int = 1,
    random_state: int | None = None,
    scaler_min_std: float = 0.5,
) -> Pipeline:
    """An unfitted ``Pipeline([("scale", GuardedStandardScaler), ("model", regressor)])``
    (without the scaler for a model whose spec is not ``scaled``).

    ``params`` override the defaults; ``n_threads`` and ``random_state`` go to the spec's
    thread and seed parameters unless ``params`` sets those explicitly.

    Examples
    --------
    >>> import numpy as np
    >>> import exogen
    >>> model = exogen.build_model("knn", {"n_neighbors": 1})
    >>> list(model.named_steps)
    ['scale', 'model']
    >>> X = np.arange(10.0).reshape(5, 2)
    >>> model.fit(X, X[:, 0]).predict(X[:2])
    array([0., 2.])
    """
    spec = get_spec(name)
    params = dict(params or {})
    valid = spec.parameter_names()
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) {', '.join(map(repr, unknown))} for algorithm {name!r}; "
            f"valid: {', '.join(valid)}"
        )
    merged = {**spec.defaults, **params}
    if spec.thread_param is not None and spec.thread_param not in params:
        merged[spec.thread_param] = n_threads
    if spec.seed_param is not None and random_state is not None and spec.seed_param not in params:
        merged[spec.seed_param] = random_state
    regressor = spec.factory(**copy.deepcopy(merged))
    if not spec.scaled:
        return Pipeline([("model", regressor)])
    return Pipeline(
        [("scale", GuardedStandardScaler(min_std=scaler_min_std)), ("model", regressor)]
    )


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
    """Make one's own scikit-learn regressor a model like the built-in ones, under ``name``.

    A config names it under ``algorithms`` (a study that names none runs it too),
    ``exogen.fit_model`` and ``exogen.build_model`` build it, a study tunes its
    ``tune_grid``, and the results and the report show its ``display_name``. It lives in
    this process; a study hands it to its workers (``evaluation.resolved.DefaultRegistry``),
    so the factory must be picklable (a class defined in a module or a notebook). The unit
    store keys it by name and parameters, not by its code: after changing the estimator,
    give it a new name or a new unit store, or earlier results are reused.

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
    >>> exogen.register_model("knn", Lasso)
    Traceback (most recent call last):
    ...
    exogen.errors.ConfigError: model name 'knn' is a built-in model's; choose another ...
    >>> exogen.unregister_model("lasso")  # registered for this process only; gone now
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
    return REGISTRY.register(name, spec)


def unregister_model(name: str) -> None:
    """Forget one's own model: configs, ``fit_model``, ``build_model`` and the studies
    started afterwards no longer find it. A built-in model's name, or one never registered,
    changes nothing.

    Parameters
    ----------
    name : str
        The name given to ``register_model``.

    Examples
    --------
    >>> import exogen
    >>> from sklearn.linear_model import Lasso
    >>> _ = exogen.register_model("my_lasso", Lasso)
    >>> exogen.unregister_model("my_lasso")
    >>> "my_lasso" in exogen.model_names(), "knn" in exogen.model_names()
    (False, True)
    """
    REGISTRY.unregister(name)


def _check_name(name: str) -> None:
    """A name the results and the model file can carry, and not a built-in model's."""
    if not isinstance(name, str) or not _NAME.fullmatch(name) or RESIDUAL_INFIX in name:
        raise ConfigError(
            f"model name {name!r}: use lower case letters, digits and '_', starting with a "
            f"letter, without {RESIDUAL_INFIX!r}"
        )
    REGISTRY.check_new(name)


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
