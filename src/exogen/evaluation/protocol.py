"""What is fitted on what: the study's work units, and how one unit is computed.

For each participant, algorithm and home task, the home task's selected samples are cut
into ``n_folds`` folds. A *fit unit* is one fold: the model is fitted on the other folds,
scored on its held-out fold (the diagonal of the transfer matrix) and on the whole of
every other task of the participant (the off-diagonal cells), each test task selected
like the home task. A *tuning unit* comes first where a model's registry entry has a
``tune_grid`` (LWPR's ``init_D``): it chooses those parameters once per participant and
home task by inner contiguous cross-validation on the home task only (scored by uniform
R^2), and the fit units of that home task use the choice for every fold and test task.

A unit's key hashes everything that decides its numbers (dataset provenance, participant,
algorithm and resolved parameters, home task, fold, folds, selection, target, inputs,
seed, training restriction, tuned parameters, test tasks, test-set cap if any, exogen
version) and nothing else: the output directory and the R^2 averaging are not in it,
since a unit stores sufficient statistics from which every score is computed
(``exogen.evaluation.metrics``).
"""

from __future__ import annotations

import hashlib
import itertools
import time
import warnings
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pandas as pd

import exogen
from exogen.data.registry import DatasetSource, dataset_names, get_dataset
from exogen.errors import ConfigError, ExogenError, UnknownNameError
from exogen.evaluation.config import SelectionConfig, StudyConfig
from exogen.evaluation.folds import fold_indices
from exogen.evaluation.metrics import ErrorStats
from exogen.evaluation.store import UnitStore, canonical, unit_key
from exogen.results import ALL_OUTPUTS, RESULT_COLUMNS
from exogen.samples import Samples, averaged_trials, build_samples, subsample

#: how many distinct warning messages a unit keeps (with their counts)
MAX_WARNINGS = 5


class ModelRegistry(Protocol):
    """What the study needs from a model registry (``exogen.models.registry``)."""

    def model_names(self, *, available_only: bool = False) -> tuple[str, ...]: ...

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
    """``exogen.models.registry``, imported on first use. An object (a module cannot be
    pickled) so that it travels to parallel workers like an injected registry."""

    def model_names(self, *, available_only: bool = False) -> tuple[str, ...]:
        from exogen.models import registry

        return registry.model_names(available_only=available_only)

    def get_spec(self, name: str) -> Any:
        from exogen.models import registry

        return registry.get_spec(name)

    def build_model(
        self,
        name: str,
        params: Mapping[str, Any] | None = None,
        *,
        n_threads: int = 1,
        random_state: int | None = None,
    ) -> Any:
        from exogen.models import registry

        return registry.build_model(name, params, n_threads=n_threads, random_state=random_state)


@dataclass(frozen=True)
class StudyPlan:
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
    #: algorithms registered but not available, with the reason
    pending: dict[str, str]
    provenance: dict[str, Any]

    @property
    def algorithms(self) -> tuple[str, ...]:
        return tuple(self.params)

    def max_train(self, algorithm: str) -> int | None:
        return self.config.max_train_samples.get(algorithm)


@dataclass(frozen=True)
class TuneUnit:
    key: str
    participant: int
    algorithm: str
    home_task: str
    params: dict[str, Any]
    grid: dict[str, list[Any]]
    inner_folds: int
    seed: int
    max_train: int | None
    description: dict[str, Any] = field(repr=False)


@dataclass(frozen=True)
class FitUnit:
    key: str
    participant: int
    algorithm: str
    home_task: str
    fold: int
    n_folds: int
    fold_mode: str
    params: dict[str, Any]
    tuned: dict[str, Any]
    test_tasks: tuple[str, ...]
    seed: int
    max_train: int | None
    max_test: int | None
    description: dict[str, Any] = field(repr=False)


# ---- resolving a config ---------------------------------------------------------------


def make_plan(
    config: StudyConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
) -> StudyPlan:
    """Resolve names against the dataset and the registry; every error names its field."""
    registry = registry if registry is not None else DefaultRegistry()
    if dataset is None:
        if config.dataset.name not in dataset_names():
            raise ConfigError(
                f"field 'dataset.name': unknown dataset {config.dataset.name!r}; "
                f"valid: {', '.join(dataset_names())}"
            )
        dataset = get_dataset(config.dataset.name, **config.dataset.params)
    participants = _subset("participants", config.participants, dataset.participants())
    tasks = _subset("tasks", config.tasks, dataset.tasks())

    pending = {
        name: registry.get_spec(name).pending_reason
        for name in registry.model_names()
        if name not in registry.model_names(available_only=True)
    }
    available = registry.model_names(available_only=True)
    requested = config.algorithms or {name: {} for name in available}
    params: dict[str, dict[str, Any]] = {}
    resolved: dict[str, dict[str, Any]] = {}
    grids: dict[str, dict[str, list[Any]]] = {}
    for name, given in requested.items():
        spec = _spec("algorithms", registry, name)
        if name in pending:
            raise ConfigError(
                f"field 'algorithms': algorithm {name!r} is pending ({pending[name]}); "
                f"available: {', '.join(available)}"
            )
        grid = dict(config.tuning.grids.get(name, spec.tune_grid))
        grid = {param: list(values) for param, values in grid.items() if param not in given}
        _check_params(registry, name, given, grid)
        params[name] = dict(given)
        resolved[name] = {**dict(spec.defaults), **given}
        grids[name] = grid
    for field_name, names in (
        ("max_train_samples", config.max_train_samples),
        ("tuning.grids", config.tuning.grids),
    ):
        for name in names:
            _spec(field_name, registry, name)
    return StudyPlan(
        config=config,
        dataset=dataset,
        registry=registry,
        participants=participants,
        tasks=tasks,
        params=params,
        resolved_params=resolved,
        grids=grids,
        pending=pending,
        provenance=dataset.provenance(),
    )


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
    registry: ModelRegistry, name: str, given: Mapping[str, Any], grid: Mapping[str, list]
) -> None:
    """Build the model once so that a bad parameter fails now, naming its field."""
    try:
        model = registry.build_model(name, given)
        if grid:
            model.set_params(**{f"model__{p}": values[0] for p, values in grid.items()})
    except ExogenError as exc:
        raise ConfigError(f"field 'algorithms.{name}': {exc}") from None
    except ValueError as exc:  # set_params on an unknown tuned parameter
        raise ConfigError(f"field 'tuning.grids.{name}': {exc}") from None


# ---- samples ----------------------------------------------------------------------------


def select(samples: Samples, selection: SelectionConfig, seed: int) -> Samples:
    """The samples a study uses from one task (the same rule for home and test tasks)."""
    if selection.kind == "averaged_trials":
        return averaged_trials(samples, selection.n_trials, selection.length)
    if selection.kind == "subsample":
        assert selection.n is not None  # guaranteed by SelectionConfig
        return subsample(samples, selection.n, seed)
    return samples


def study_samples(plan: StudyPlan, frames: Mapping[tuple[int, str], pd.DataFrame]) -> dict:
    """``(participant, task) -> Samples`` as the study trains and tests on them."""
    config = plan.config
    return {
        key: select(
            build_samples(frame, inputs=config.input_columns, target=config.target),
            config.selection,
            config.seed,
        )
        for key, frame in frames.items()
    }


# ---- units ------------------------------------------------------------------------------


def _base_description(plan: StudyPlan, participant: int, algorithm: str, home: str) -> dict:
    config = plan.config
    return {
        "exogen": exogen.__version__,
        "dataset": {
            "name": config.dataset.name,
            "params": config.dataset.params,
            "provenance": unit_key(plan.provenance),
        },
        "participant": participant,
        "algorithm": algorithm,
        "params": plan.resolved_params[algorithm],
        "home_task": home,
        "selection": config.selection.key_params(),
        "target": config.target,
        "inputs": list(config.input_columns),
        "seed": config.seed,
        "max_train_samples": plan.max_train(algorithm),
    }


def tuning_units(plan: StudyPlan) -> list[TuneUnit]:
    """One unit per participant, home task and algorithm that has parameters to tune."""
    units = []
    inner = plan.config.tuning.inner_folds
    for participant, algorithm, home in itertools.product(
        plan.participants, plan.algorithms, plan.tasks
    ):
        grid = plan.grids[algorithm]
        if not grid:
            continue
        description = {
            **_base_description(plan, participant, algorithm, home),
            "kind": "tune",
            "grid": grid,
            "inner_folds": inner,
        }
        units.append(
            TuneUnit(
                key=unit_key(description),
                participant=participant,
                algorithm=algorithm,
                home_task=home,
                params=plan.params[algorithm],
                grid=grid,
                inner_folds=inner,
                seed=plan.config.seed,
                max_train=plan.max_train(algorithm),
                description=description,
            )
        )
    return units


def fit_units(plan: StudyPlan, tuned: Mapping[tuple[int, str, str], Mapping[str, Any]]) -> list:
    """Every fold of every (participant, algorithm, home task), in table order.

    ``tuned`` maps (participant, algorithm, home task) to the parameters chosen by its
    tuning unit; combinations without tuning are absent."""
    config = plan.config
    units = []
    for participant, algorithm, home in itertools.product(
        plan.participants, plan.algorithms, plan.tasks
    ):
        chosen = dict(tuned.get((participant, algorithm, home), {}))
        for fold in range(config.n_folds):
            description = {
                **_base_description(plan, participant, algorithm, home),
                "kind": "fit",
                "fold": fold,
                "n_folds": config.n_folds,
                "folds": config.folds,
                "tuned": chosen,
                "test_tasks": sorted(plan.tasks),
            }
            if config.max_test_samples is not None:
                # only when set: keys of uncapped units (stores written before the field
                # existed) stay what they were
                description["max_test_samples"] = config.max_test_samples
            units.append(
                FitUnit(
                    key=unit_key(description),
                    participant=participant,
                    algorithm=algorithm,
                    home_task=home,
                    fold=fold,
                    n_folds=config.n_folds,
                    fold_mode=config.folds,
                    params=plan.params[algorithm],
                    tuned=chosen,
                    test_tasks=plan.tasks,
                    seed=config.seed,
                    max_train=plan.max_train(algorithm),
                    max_test=config.max_test_samples,
                    description=description,
                )
            )
    return units


# ---- computing a unit (runs in a worker) ------------------------------------------------


def derived_seed(*parts: Any) -> int:
    """A 32-bit seed from the study seed and a unit's coordinates (stable across runs)."""
    digest = hashlib.sha256(repr(parts).encode("utf-8")).digest()
    return int.from_bytes(digest[:4], "little")


def restrict(samples: Samples, limit: int | None, seed: int) -> Samples:
    """A training (``max_train_samples``) or test set (``max_test_samples``) cut to
    ``limit`` samples by a seeded subsample in time order, if it is larger."""
    if limit is None or len(samples) <= limit:
        return samples
    return subsample(samples, limit, seed)


def _build(registry: ModelRegistry, algorithm: str, params: Mapping, tuned: Mapping, seed: int):
    model = registry.build_model(algorithm, params, n_threads=1, random_state=seed)
    if tuned:
        model.set_params(**{f"model__{name}": value for name, value in tuned.items()})
    return model


class _WarningLog:
    """Warnings raised during a unit, kept (not printed) as message -> count."""

    def __init__(self) -> None:
        self._context = warnings.catch_warnings(record=True)
        self.counts: Counter[str] = Counter()

    def __enter__(self) -> _WarningLog:
        self._caught = self._context.__enter__()
        warnings.simplefilter("always")
        return self

    def __exit__(self, *exc: object) -> None:
        self._context.__exit__(*exc)
        for item in self._caught:
            message = " ".join(str(item.message).split())  # one line
            self.counts[f"{item.category.__name__}: {message[:200]}"] += 1

    def top(self) -> dict[str, int]:
        return dict(self.counts.most_common(MAX_WARNINGS))


def run_tune_unit(
    unit: TuneUnit, data: Mapping[str, Samples], registry: ModelRegistry, store: UnitStore
) -> dict[str, Any]:
    """Score every grid candidate by inner contiguous CV on the home task (and only on it:
    ``data`` holds the participant's tasks, the others are never read); keep the best."""
    home = data[unit.home_task]
    inner = fold_indices(len(home), unit.inner_folds, "contiguous")
    names = list(unit.grid)
    candidates = []
    started = time.perf_counter()
    with _WarningLog() as log:
        for values in itertools.product(*(unit.grid[name] for name in names)):
            chosen = dict(zip(names, values, strict=True))
            scores = []
            for index, (train, test) in enumerate(inner):
                seed = derived_seed(unit.seed, unit.participant, unit.home_task, "inner", index)
                training = restrict(home.take(train), unit.max_train, seed)
                model = _build(registry, unit.algorithm, unit.params, chosen, unit.seed)
                model.fit(training.X, training.Y)
                stats = ErrorStats.of(home.Y[test], model.predict(home.X[test]))
                scores.append(stats.r2_average("uniform"))
            candidates.append({"params": chosen, "inner_r2": float(np.mean(scores))})
    finite = [c for c in candidates if np.isfinite(c["inner_r2"])]
    best = max(finite, key=lambda c: c["inner_r2"]) if finite else candidates[0]
    record = {
        "key": unit.key,
        "kind": "tune",
        "description": unit.description,
        "candidates": candidates,
        "chosen": best["params"],
        "seconds": time.perf_counter() - started,
        "warnings": log.top(),
    }
    store.save(record)
    return canonical(record)


def run_fit_unit(
    unit: FitUnit, data: Mapping[str, Samples], registry: ModelRegistry, store: UnitStore
) -> dict[str, Any]:
    """Fit one fold and score it on its held-out fold and on every other task."""
    home = data[unit.home_task]
    train, test = fold_indices(len(home), unit.n_folds, unit.fold_mode, unit.seed)[unit.fold]
    seed = derived_seed(unit.seed, unit.participant, unit.home_task, unit.fold)
    training = restrict(home.take(train), unit.max_train, seed)
    tests: dict[str, Any] = {}
    with _WarningLog() as log:
        model = _build(registry, unit.algorithm, unit.params, unit.tuned, unit.seed)
        started = time.perf_counter()
        model.fit(training.X, training.Y)
        fit_seconds = time.perf_counter() - started
        for task in unit.test_tasks:
            target = home.take(test) if task == unit.home_task else data[task]
            test_seed = derived_seed(unit.seed, unit.participant, task, "test")
            target = restrict(target, unit.max_test, test_seed)
            started = time.perf_counter()
            predicted = model.predict(target.X)
            seconds = time.perf_counter() - started
            tests[task] = {
                **ErrorStats.of(target.Y, predicted).to_dict(),
                "predict_seconds": seconds,
            }
    record = {
        "key": unit.key,
        "kind": "fit",
        "description": unit.description,
        "outputs": list(home.output_names),
        "n_train": len(training),
        "n_train_available": len(train),
        "fit_seconds": fit_seconds,
        "unscaled_inputs": _unscaled_inputs(model, home.input_names),
        "tests": tests,
        "warnings": log.top(),
    }
    store.save(record)
    return canonical(record)


def _unscaled_inputs(model: Any, input_names: Sequence[str]) -> list[str]:
    """The input channels the pipeline's guarded scaler only centred (none for a model
    without one)."""
    steps = getattr(model, "named_steps", {})
    columns = getattr(steps.get("scale"), "unscaled_columns_", ())
    return [input_names[int(index)] for index in columns]


# ---- records -> rows of the results table -----------------------------------------------


def unit_rows(unit: FitUnit, record: Mapping[str, Any], averaging: str) -> list[tuple]:
    """The results-table rows (``RESULT_COLUMNS``) of one finished fit unit."""
    head = (unit.participant, unit.algorithm, unit.home_task, unit.fold)
    outputs = record["outputs"]
    rows: list[tuple] = [(*head, unit.home_task, ALL_OUTPUTS, "fit_seconds", record["fit_seconds"])]
    for task in unit.test_tasks:
        scores = record["tests"][task]
        stats = ErrorStats.from_dict(scores)
        r2, rmse, mae = stats.r2(), stats.rmse(), stats.mae()
        for j, output in enumerate(outputs):
            rows.append((*head, task, output, "r2", float(r2[j])))
            rows.append((*head, task, output, "rmse", float(rmse[j])))
            rows.append((*head, task, output, "mae", float(mae[j])))
        rows.append((*head, task, ALL_OUTPUTS, "r2", stats.r2_average(averaging)))
        rows.append((*head, task, ALL_OUTPUTS, "rmse", float(np.mean(rmse))))
        rows.append((*head, task, ALL_OUTPUTS, "mae", float(np.mean(mae))))
        rows.append((*head, task, ALL_OUTPUTS, "predict_seconds", scores["predict_seconds"]))
    return rows


def results_table(units: Sequence[FitUnit], records: Mapping[str, Mapping], averaging: str):
    """The tidy long table of every unit, in plan order."""
    rows = [row for unit in units for row in unit_rows(unit, records[unit.key], averaging)]
    table = pd.DataFrame.from_records(rows, columns=list(RESULT_COLUMNS))
    table["participant"] = table["participant"].astype("int64")
    table["fold"] = table["fold"].astype("int64")
    table["value"] = table["value"].astype("float64")
    return table
