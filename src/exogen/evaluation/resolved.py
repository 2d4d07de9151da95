"""A study config resolved against its dataset and model registry, and the samples it
uses.

Resolving checks every name (dataset, participants, tasks, algorithms, parameters, tuning
grids) before anything is computed, so a bad config fails at once with the field named.
The registry is injectable (``ModelRegistry``): tests run the protocol on small models.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pandas as pd

from exogen.config.folds import FoldSplitter
from exogen.config.model_params import check_model_params
from exogen.config.parts import MIN_SCORED, SelectionConfig
from exogen.config.study import StudyConfig
from exogen.data.registry import DatasetSource
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError, DataError, ExogenError, UnknownNameError
from exogen.evaluation.conformal import calibration_split, level_name, min_calibration
from exogen.evaluation.folds import check_splits, sample_folds
from exogen.evaluation.memory import check_samples_memory
from exogen.evaluation.ood import FLAG_LEVEL
from exogen.evaluation.recipes import check_residual_adapt, study_margin, study_recipes
from exogen.models import registry as model_registry
from exogen.models.recipe import ModelRecipe
from exogen.samples import (
    RowMargin,
    Samples,
    Windows,
    averaged_trials,
    build_samples,
    rollout_windows,
    subsample,
)
from exogen.store.unit_store import canonical
from exogen.training.kind import DEFAULT_ADAPT, StudyScope, check_shots
from exogen.training.sets import TrainingSet


class ModelRegistry(Protocol):
    """What the study needs from a model registry (``exogen.models.registry``)."""

    def model_names(self) -> tuple[str, ...]: ...

    def get_spec(self, name: str) -> Any: ...

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Any: ...


class DefaultRegistry:
    """``exogen.models.registry``, carrying the models a user had registered in this
    process when it was made (``register_model``), which it registers again wherever it
    is used: a worker process starts without them. An object (a module cannot be
    pickled) so that it travels to parallel workers like an injected registry."""

    def __init__(self) -> None:
        self.own = tuple(model_registry.REGISTRY.own().values())

    def _install(self) -> None:
        for spec in self.own:
            if spec.name not in model_registry.REGISTRY:
                model_registry.REGISTRY.register(spec.name, spec)

    def model_names(self) -> tuple[str, ...]:
        self._install()
        return model_registry.model_names()

    def get_spec(self, name: str) -> Any:
        self._install()
        return model_registry.get_spec(name)

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Any:
        self._install()
        return model_registry.build_model(
            name, params, n_threads=n_threads, random_state=random_state
        )


@dataclass(frozen=True)
class ResolvedStudy:
    """A config resolved against its dataset and model registry."""

    config: StudyConfig
    dataset: DatasetSource
    registry: ModelRegistry
    participants: tuple[int, ...]
    tasks: tuple[str, ...]
    #: algorithm -> parameters given in the config (what ``build_model`` receives)
    params: dict[str, dict[str, Any]]
    #: algorithm -> registry defaults updated with the config's parameters
    resolved_params: dict[str, dict[str, Any]]
    #: algorithm -> parameter -> candidates chosen by inner CV (empty: nothing tuned)
    grids: dict[str, dict[str, list[Any]]]
    provenance: dict[str, Any]
    #: scored participant -> its training sets, in table order (``exogen.training``)
    training_sets: dict[int, list[TrainingSet]]
    #: (algorithm, horizon) -> how its models are fed and what they predict, for every
    #: horizon samples are built for (``sample_horizons``)
    recipes: dict[tuple[str, int], ModelRecipe]

    @property
    def algorithms(self) -> tuple[str, ...]:
        return tuple(self.params)

    def reads_other_participants(self) -> bool:
        """Whether a unit trains on recordings of participants it does not score."""
        return any(s.participants != (p,) for p, sets in self.training_sets.items() for s in sets)

    def max_train(self, algorithm: str) -> int | None:
        return self.config.max_train_samples.get(algorithm)

    def result_name(self, algorithm: str) -> str:
        """How the results name ``algorithm``'s rows (``xgboost_res_same_step`` for a
        residual model, ``ModelRecipe.result_name``)."""
        return self.recipes[(algorithm, self.config.horizons[0])].result_name(algorithm)

    @property
    def margin(self) -> RowMargin:
        """The rows every sample of the study needs around it in its segment, the same
        for every horizon and algorithm (``evaluation.recipes.study_margin``)."""
        return study_margin(self.config, self.recipes.values())


# ---- resolving a config ---------------------------------------------------------------


def resolve_study(
    config: StudyConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
) -> ResolvedStudy:
    """Resolve names against the dataset and the registry; every error names its field."""
    registry = registry if registry is not None else DefaultRegistry()
    if dataset is None:
        dataset = resolve_dataset(config.dataset.name, config.dataset.params)
    participants = _subset("participants", config.participants, dataset.participants())
    tasks = _subset("tasks", config.tasks, dataset.tasks())

    requested = config.algorithms or {name: {} for name in default_algorithms(config, registry)}
    requested = approximated(requested, config, registry)
    params: dict[str, dict[str, Any]] = {}
    resolved: dict[str, dict[str, Any]] = {}
    grids: dict[str, dict[str, list[Any]]] = {}
    for name, given in requested.items():
        spec = _spec("algorithms", registry, name)
        grid = dict(config.tuning.grids.get(name, spec.tune_grid))
        grid = {param: list(values) for param, values in grid.items() if param not in given}
        _check_params(registry, spec, name, given, grid)
        params[name] = dict(given)
        resolved[name] = {**dict(spec.defaults), **given}
        # the unit keys describe these exactly: a value that cannot be fails now
        canonical(resolved[name], f"algorithms.{name}")
        canonical(grid, f"tuning.grids.{name}")
        grids[name] = grid
    for field_name, names in (
        ("max_train_samples", config.max_train_samples),
        ("tuning.grids", config.tuning.grids),
    ):
        for name in names:
            _spec(field_name, registry, name)
    _check_neighbours(config, resolved, grids)
    for name in set(config.training.adapt_algorithms()) - set(DEFAULT_ADAPT):
        _spec("training.adapt", registry, name)  # a misspelt name must not be ignored
    adapt = config.training.adapt_algorithms()
    adaptable = [n for n in params if adapt and _adapts(registry, n, params[n])]
    scope = StudyScope(participants, tasks, tuple(params), tuple(adaptable))
    config.training.check(scope)
    check_residual_adapt(config, [n for n in adaptable if _is_regressor(registry, n)])
    return ResolvedStudy(
        config=config,
        dataset=dataset,
        registry=registry,
        participants=participants,
        tasks=tasks,
        params=params,
        resolved_params=resolved,
        grids=grids,
        provenance=dataset.provenance(),
        training_sets={
            p: config.training.training_sets(p, StudyScope(participants, tasks))
            for p in participants
        },
        recipes=study_recipes(
            config, {name: registry.get_spec(name) for name in params}, sample_horizons(config)
        ),
    )


def _is_regressor(registry: ModelRegistry, name: str) -> bool:
    """Whether ``name`` is a regressor, not a reference (a spec without a kind is one)."""
    return getattr(registry.get_spec(name), "kind", "regressor") == "regressor"


def _adapts(registry: ModelRegistry, name: str, params: Mapping[str, Any]) -> bool:
    """Whether the model of ``name`` can be updated online (its last step has
    ``partial_fit``)."""
    model = registry.build_model(name, params)
    last = model.steps[-1][1] if hasattr(model, "steps") else model
    return hasattr(last, "partial_fit")


def default_algorithms(config: StudyConfig, registry: ModelRegistry) -> list[str]:
    """Every registered regressor that is not an approximation of another; the reference
    predictors too when the study measures skill against references (a config that names
    its algorithms chooses itself)."""
    names = []
    for name in registry.model_names():
        spec = registry.get_spec(name)
        if getattr(spec, "approximates", None) is not None:
            continue
        if config.references or getattr(spec, "kind", "") != "reference":
            names.append(name)
    return names


def approximated(
    requested: dict[str, dict[str, Any]], config: StudyConfig, registry: ModelRegistry
) -> dict[str, dict[str, Any]]:
    """The requested algorithms with each exact model named in ``approximations`` replaced
    by its twin (which must be registered as approximating it), parameters kept."""
    for exact, twin in config.approximations.items():
        _spec("approximations", registry, exact)
        if getattr(_spec("approximations", registry, twin), "approximates", None) != exact:
            twins = [
                name
                for name in registry.model_names()
                if getattr(registry.get_spec(name), "approximates", None) == exact
            ]
            raise ConfigError(
                f"field 'approximations.{exact}': {twin!r} is not an approximation of "
                f"{exact!r}; valid: {', '.join(twins) or 'none registered'}"
            )
    return {config.approximations.get(name, name): given for name, given in requested.items()}


def _subset(field_name: str, wanted: Sequence[Any] | None, valid: Sequence[Any]) -> tuple:
    if wanted is None:
        return tuple(valid)
    for value in wanted:
        if value not in valid:
            raise ConfigError(
                f"field {field_name!r}: {value!r} is not in the dataset; "
                f"valid: {', '.join(map(str, valid))}"
            )
    if len(set(wanted)) != len(wanted):
        raise ConfigError(f"field {field_name!r}: repeated values in {list(wanted)}")
    return tuple(wanted)


def _spec(field_name: str, registry: ModelRegistry, name: str) -> Any:
    try:
        return registry.get_spec(name)
    except UnknownNameError as exc:
        raise ConfigError(f"field {field_name!r}: {exc}") from None


def _check_params(
    registry: ModelRegistry,
    spec: Any,
    name: str,
    given: Mapping[str, Any],
    grid: Mapping[str, list],
) -> None:
    """Build the model once, and check every given value and tuning candidate against
    what the regressor accepts, so that a bad parameter fails now, naming its field."""
    try:
        model = registry.build_model(name, given)
        if grid:
            model.set_params(**{f"model__{p}": values[0] for p, values in grid.items()})
    except ExogenError as exc:
        raise ConfigError(f"field 'algorithms.{name}': {exc}") from None
    except ValueError as exc:  # set_params on an unknown tuned parameter
        raise ConfigError(f"field 'tuning.grids.{name}': {exc}") from None
    check_model_params(name, spec, model[-1], given, grid)


def _check_neighbours(
    config: StudyConfig,
    resolved: Mapping[str, Mapping[str, Any]],
    grids: Mapping[str, Mapping[str, list[Any]]],
) -> None:
    """A nearest-neighbour model cannot average more neighbours than it was trained on:
    ``max_train_samples`` (or ``tuning.max_train_samples``, for a tuned model) below its
    ``n_neighbors`` (or a tuning candidate's) would fail in every fit."""
    inner = config.tuning.max_train_samples
    limits = [("max_train_samples", name, n) for name, n in config.max_train_samples.items()]
    if inner is not None:
        limits += [("tuning.max_train_samples", name, inner) for name in grids if grids[name]]
    for field, name, limit in limits:
        if name not in resolved:
            continue
        wanted = [resolved[name].get("n_neighbors"), *grids[name].get("n_neighbors", [])]
        most = max((k for k in wanted if isinstance(k, int)), default=0)
        if limit < most:
            raise ConfigError(
                f"field '{field}': {name}: {limit} training samples are fewer than "
                f"n_neighbors={most}; valid: at least {most}"
            )


def select(samples: Samples, selection: SelectionConfig, seed: int) -> Samples:
    """The samples a study uses from one task (the same rule for home and test tasks)."""
    if selection.kind == "averaged_trials":
        return averaged_trials(samples, selection.n_trials, selection.length)
    if selection.kind == "subsample":
        assert selection.n is not None  # guaranteed by SelectionConfig
        return subsample(samples, selection.n, seed)
    return samples


def sample_horizons(config: StudyConfig) -> tuple[int, ...]:
    """The horizons samples are built for: the study's, and 1 for a rollout's model."""
    extra = {1} if "rollout" in config.prediction else set()
    return tuple(sorted(set(config.horizons) | extra))


def study_samples(
    plan: ResolvedStudy, frames: Mapping[tuple[int, str], pd.DataFrame]
) -> dict[tuple[int, str, int], Samples]:
    """``(participant, task, horizon) -> Samples`` as the study trains and tests on them:
    every horizon on the same rows (the study's margin). A task without a sample, or with
    fewer samples than folds, is a ``ConfigError`` naming the fields that decide it."""
    config = plan.config
    margin = plan.margin
    rows = {key: len(frame) for key, frame in frames.items()}
    check_samples_memory(config, rows, len(sample_horizons(config)))
    samples = {}
    for (participant, task), frame in frames.items():
        for horizon in sample_horizons(config):
            built = build_samples(
                frame,
                inputs=config.input_columns,
                target=config.target,
                history=config.history,
                history_form=config.history_form,
                horizon=horizon,
                margin=margin,
                step_at_rest=config.reference_start == "at_rest",
            )
            _check_feasible(plan, built, frame.attrs.get("source"))
            selected = select(built, config.selection, config.seed)
            if isinstance(config.folds, FoldSplitter):
                check_splits(selected, config.n_folds, config.folds)
            _check_scorable(config, selected, bool(any(plan.grids.values())))
            _check_calibrated(config, selected)
            samples[(participant, task, horizon)] = selected
    check_shots(config.training, {(p, t): len(s) for (p, t, _), s in samples.items()})
    return samples


def _check_feasible(plan: ResolvedStudy, samples: Samples, source: str | None) -> None:
    """A task with no sample, fewer than folds, or too few for its averaged trials: an
    error naming the fields that decide it, and the file (a ``DataError``) when the task
    comes from one."""
    config, margin = plan.config, plan.margin
    where = f"participant {samples.participant}, task {samples.task}"
    if len(samples) == 0:
        raise ConfigError(
            f"fields 'history', 'horizons': {where} has no row with {margin.before} row(s) "
            f"before and {margin.after} after it within one threshold block"
        )
    selection = config.selection
    if len(samples) < config.fold_models:
        message = (
            f"field 'n_folds': {where} has {len(samples)} sample(s), fewer than "
            f"{config.n_folds} folds"
        )
    elif selection.kind == "averaged_trials" and len(samples) < 2 * selection.n_trials:
        message = (
            f"field 'selection.n_trials': {where} has {len(samples)} sample(s), fewer than "
            f"2 per trial for {selection.n_trials} trials"
        )
    else:
        return
    if source is not None:
        raise DataError(f"too few rows: {message}", file=source)
    raise ConfigError(message)


def _check_scorable(config: StudyConfig, samples: Samples, tuned: bool) -> None:
    """Every held-out fold (and inner tuning fold, when a model is tuned) of the selected
    samples must hold at least ``MIN_SCORED`` samples: R^2 on one sample is no score."""
    inner = tuned and config.tuning.inner_folds > config.fold_models
    folds = config.tuning.inner_folds if inner else config.fold_models
    needed = MIN_SCORED * folds
    if len(samples) >= needed:
        return
    selection = config.selection
    field = {"averaged_trials": "selection.length", "subsample": "selection.n"}.get(
        selection.kind, "n_folds"
    )
    if selection.kind == "subsample" and selection.n is not None and selection.n > len(samples):
        field = "n_folds"  # the whole task is used: the folds ask too much of it
    if inner and folds > len(samples) // MIN_SCORED:  # the inner folds ask too much
        field = "tuning.inner_folds"
    kind = "inner tuning folds" if inner else "folds"
    raise ConfigError(
        f"field {field!r}: participant {samples.participant}, task {samples.task} gives "
        f"{len(samples)} sample(s), too few for {folds} {kind} of at least {MIN_SCORED} "
        f"samples each; valid: at least {needed}"
    )


def _check_calibrated(config: StudyConfig, samples: Samples) -> None:
    """Half of the smallest held-out fold of a task calibrates its intervals and the OOD
    flag (``exogen.evaluation.conformal``, ``exogen.evaluation.ood``): it must hold
    enough samples for every level and for the flag's."""
    if not config.intervals:
        return
    levels = [(v, f"level {level_name(v)}") for v in config.intervals]
    levels.append((FLAG_LEVEL, f"the OOD flag (level {level_name(FLAG_LEVEL)})"))
    held_out = len(samples) // config.n_folds  # KFold's smallest fold
    if isinstance(config.folds, FoldSplitter):
        folds = sample_folds(samples, config.n_folds, config.folds, config.seed)
        held_out = min(len(test) for _, test in folds)
    calibration = len(calibration_split(np.arange(held_out))[0])
    for level, what in levels:
        if calibration < min_calibration(level):
            raise ConfigError(
                f"field 'intervals': {what} needs at least {min_calibration(level)} "
                f"calibration samples; participant {samples.participant}, task "
                f"{samples.task} gives {calibration} (half of a held-out fold of {held_out}); "
                "valid: a lower level, fewer folds or more samples"
            )


def check_rollout_calibration(
    config: StudyConfig,
    samples: Mapping[tuple[int, str, int], Samples],
    windows: Mapping[tuple[int, str], Windows],
) -> None:
    """The rollouts' intervals are calibrated on the windows within the first half of a
    held-out fold: every fold of every task must hold enough of them for the highest
    level (a ``ConfigError`` naming the fields that decide it)."""
    if not config.intervals or not windows:
        return
    level = max(config.intervals)
    for (participant, task), task_windows in windows.items():
        one_step = samples[(participant, task, 1)]
        rows = one_step.row
        folds = sample_folds(one_step, config.n_folds, config.folds, config.seed)
        found = min(len(task_windows.within(rows[calibration_split(test)[0]])) for _, test in folds)
        if found < min_calibration(level):
            raise ConfigError(
                f"field 'intervals': level {level_name(level)} of the rollouts needs at "
                f"least {min_calibration(level)} calibration windows; participant "
                f"{participant}, task {task} has {found} in half a held-out fold (a window "
                f"every {config.rollout_stride} rows); valid: a lower level, a smaller "
                "'rollout_stride', fewer folds"
            )


def study_windows(
    plan: ResolvedStudy, frames: Mapping[tuple[int, str], pd.DataFrame]
) -> dict[tuple[int, str], Windows]:
    """``(participant, task) -> Windows`` of the rollouts (empty without rollouts)."""
    config = plan.config
    if "rollout" not in config.prediction:
        return {}
    before, steps = plan.margin.before, max(config.horizons)
    return {
        key: rollout_windows(frame, before=before, steps=steps, stride=config.rollout_stride)
        for key, frame in frames.items()
    }


def size_notes(config: StudyConfig, samples: Mapping[tuple[int, str, int], Samples]) -> list[str]:
    """What the study's sizes did not do, for its label: a subsample or cap at least as
    large as a task leaves it whole, and a study must not read as if it had been cut."""
    sizes = {(p, t): len(s) for (p, t, _), s in samples.items()}
    largest = max(sizes.values(), default=0)
    notes = []
    n = config.selection.n
    if config.selection.kind == "subsample" and n is not None:
        whole = sorted(key for key, size in sizes.items() if size < n)
        if whole:
            shown = ", ".join(f"participant {p} task {t} ({sizes[(p, t)]})" for p, t in whole[:3])
            notes.append(
                f"selection n={n} is larger than {len(whole)} of {len(sizes)} tasks, used "
                f"whole (every valid sample): {shown}" + (", ..." if len(whole) > 3 else "")
            )
    cap = config.max_test_samples
    if cap is not None and cap >= largest:
        notes.append(
            f"max_test_samples={cap} is at least every test set (the largest task has "
            f"{largest} samples): no test set was cut"
        )
    uncut = sorted(name for name, limit in config.max_train_samples.items() if limit >= largest)
    if uncut:
        notes.append(
            f"max_train_samples of {', '.join(uncut)} at least every task ({largest} samples): "
            "no training set was cut"
        )
    return notes


def interpolation_notes(config: StudyConfig, rows: Mapping[tuple[int, str], int]) -> list[str]:
    """For the label: the tasks whose averaged trials have more points than rows a trial
    (``rows``: each task's row count), so that most of their points are interpolated (a
    12-row file spread over 4 trials of 250 points); none for other selections."""
    selection = config.selection
    if selection.kind != "averaged_trials":
        return []
    n_trials, length = selection.n_trials, selection.length
    short = sorted(key for key, count in rows.items() if count // n_trials < length)
    if not short:
        return []
    shown = ", ".join(
        f"participant {p} task {t} ({rows[(p, t)]} rows: {rows[(p, t)] // n_trials} a trial)"
        for p, t in short[:3]
    )
    return [
        f"warning: averaged trials of {length} points made from fewer rows a trial, most "
        f"points interpolated, in {len(short)} of {len(rows)} tasks: {shown}"
        + (", ..." if len(short) > 3 else "")
    ]
