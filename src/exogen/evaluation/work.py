"""Computing one work unit (in a worker process): fit, predict, reduce to statistics.

A unit reads only the participant's selected samples and returns (and stores) a record
of sufficient statistics, never predictions, so that every score is recomputed from the
store without a refit (``exogen.evaluation.metrics``).
"""

from __future__ import annotations

import hashlib
import itertools
import time
import warnings
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from exogen.errors import NoPredictionWarning
from exogen.evaluation.conformal import Calibration, IntervalStats, calibration_split
from exogen.evaluation.cross_task import CrossCalibration
from exogen.evaluation.folds import pooled_fold_indices, sample_folds
from exogen.evaluation.metrics import ErrorStats, reference_sse
from exogen.evaluation.resolved import ModelRegistry
from exogen.evaluation.rollout import roll_out, rollout_targets
from exogen.evaluation.trust import Trust
from exogen.evaluation.units import FitUnit, Forecast, ModelBuild, TuneUnit, Tuning, UnitData
from exogen.samples import Samples, Windows, pool, subsample
from exogen.store.unit_store import UnitStore, canonical

#: how many distinct warning messages a unit keeps (with their counts)
MAX_WARNINGS = 5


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


def build_unit_model(registry: ModelRegistry, build: ModelBuild, tuned: Mapping[str, Any]) -> Any:
    """The model of ``build`` (a unit's, or a fitted model's), single-threaded, with its
    tuned parameters, its horizon and its recipe's scaler floors; learning what the
    recipe's residual base misses, if it has one (``exogen.models.residual``)."""
    recipe = build.recipe
    model = registry.build_model(
        build.algorithm, build.params, n_threads=1, random_state=build.seed
    )
    values = {f"model__{name}": value for name, value in tuned.items()}
    if build.forecast.horizon_param is not None:
        values[f"model__{build.forecast.horizon_param}"] = recipe.horizon
    scaler = model.named_steps.get("scale")
    if recipe.scale_floor is not None and "column_min_std" in _params(scaler):
        values["scale__column_min_std"] = recipe.scale_floor
    if values:
        model.set_params(**values)
    return recipe.estimator(model)


def _params(step: Any) -> dict[str, Any]:
    """A pipeline step's parameters (none for a missing step): an injected registry's
    scaler need not take a floor per column."""
    return step.get_params() if step is not None else {}


def features(samples: Samples, forecast: Forecast) -> np.ndarray:
    """What the unit's model reads of ``samples`` (``ModelRecipe.sample_features``)."""
    return forecast.recipe.sample_features(samples)


class _WarningLog:
    """Warnings raised during a unit, kept (not printed) as message -> count."""

    def __init__(self) -> None:
        self._context = warnings.catch_warnings(record=True)
        self.counts: Counter[str] = Counter()

    def __enter__(self) -> _WarningLog:
        self._caught = self._context.__enter__()
        warnings.simplefilter("always")
        return self

    def __exit__(self, *exc: Any) -> None:
        self._context.__exit__(*exc)
        for item in self._caught:
            message = " ".join(str(item.message).split())  # one line, kept whole
            self.counts[f"{item.category.__name__}: {message}"] += 1

    def top(self) -> dict[str, int]:
        return dict(self.counts.most_common(MAX_WARNINGS))


def run_tune_unit(
    unit: TuneUnit, data: UnitData, registry: ModelRegistry, store: UnitStore
) -> dict[str, Any]:
    """Score every grid candidate by inner contiguous CV on the training set (and only on
    it: ``data`` holds the participant's tasks, the others are never read), each inner
    fold cut per member task; keep the best."""
    parts = [data.member(unit.participant, member) for member in unit.members]
    started = time.perf_counter()
    with _WarningLog() as log:
        candidates = tune_candidates(
            (unit.build, unit.tuning), pool(parts), registry, [len(p) for p in parts]
        )
    record = {
        "key": unit.key,
        "kind": "tune",
        "description": unit.description,
        "candidates": candidates,
        "chosen": best_candidate(candidates),
        "seconds": time.perf_counter() - started,
        "warnings": log.top(),
    }
    store.save(record)
    return canonical(record)


def tune_candidates(
    model: tuple[ModelBuild, Tuning],
    home: Samples,
    registry: ModelRegistry,
    lengths: Sequence[int] | None = None,
) -> list[dict[str, Any]]:
    """Every candidate of the tuning's grid with its mean R^2 over the inner contiguous
    folds of ``home`` (``params``, ``inner_r2``), each fold cut per part of ``lengths``
    samples when ``home`` pools several tasks (None: one block)."""
    build, tuning = model
    X = build.recipe.sample_features(home)
    inner = pooled_fold_indices(lengths or [len(home)], tuning.inner_folds, "contiguous")
    names = list(tuning.grid)
    candidates: list[dict[str, Any]] = []
    for values in itertools.product(*(tuning.grid[name] for name in names)):
        chosen = dict(zip(names, values, strict=True))
        scores, silent = [], False
        for index, (train, test) in enumerate(inner):
            seed = derived_seed(*tuning.seed_parts, "inner", index)
            training = restrict(home.take(train), tuning.max_train, seed)
            fitted = build_unit_model(registry, build, chosen)
            fitted.fit(build.recipe.sample_features(training), training.Y)
            predicted, no_prediction = _predicted(fitted, X[test])
            silent |= no_prediction
            scores.append(ErrorStats.of(home.Y[test], predicted).r2_average("uniform"))
        candidate = {"params": chosen, "inner_r2": float(np.mean(scores))}
        if silent:  # scored as what it is: no prediction, never the best candidate
            candidate |= {"inner_r2": float("nan"), "no_prediction": True}
        candidates.append(candidate)
    return candidates


def _predicted(model: Any, X: np.ndarray) -> tuple[np.ndarray, bool]:
    """The model's prediction and whether it warned that it predicted nothing at most of
    the points (``NoPredictionWarning``; the warning is passed on to the unit's log)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        predicted = model.predict(X)
    for item in caught:
        warnings.warn_explicit(item.message, item.category, item.filename, item.lineno)
    return predicted, any(issubclass(item.category, NoPredictionWarning) for item in caught)


def best_candidate(candidates: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The parameters of the candidate with the best finite inner R^2 (the first one if
    none is finite)."""
    finite = [c for c in candidates if np.isfinite(c["inner_r2"])]
    best = max(finite, key=lambda c: c["inner_r2"]) if finite else candidates[0]
    return dict(best["params"])


def run_fit_unit(
    unit: FitUnit, data: UnitData, registry: ModelRegistry, store: UnitStore
) -> dict[str, Any]:
    """Fit one fold of the training set and score it on its held-out parts and on every
    other task (directly at its horizon, and by rollout if the unit rolls out); with
    shots, refit on them (and update online if the unit adapts) and score the rest."""
    training, tests, available = fold_sets(unit, data)
    record: dict[str, Any] = {"key": unit.key, "kind": "fit", "description": unit.description}
    with _WarningLog() as log:
        model = build_unit_model(registry, unit.build, unit.tuned)
        started = time.perf_counter()
        model.fit(features(training, unit.forecast), training.Y)
        record["fit_seconds"] = time.perf_counter() - started
        if unit.forecast.direct:
            record["tests"] = {task: _score(unit, model, task, tests[task]) for task in tests}
            if unit.forecast.intervals:
                record["trust"] = _trust_scores(unit, model, (data, registry), (training, tests))
        if unit.adapt:
            record["adapted"] = _adapted_scores(unit, (data, registry), tests)
        if unit.forecast.rollout_horizons:
            record["rollout"] = {
                task: _roll_out(unit, model, _test_windows(data, task, tests[task]))
                for task in tests
            }
            if unit.forecast.intervals:
                record["rollout_trust"] = _rollout_trust(unit, model, data, tests)
    record |= {
        "outputs": list(training.output_names),
        "n_train": len(training),
        "n_train_available": available,
        "unscaled_inputs": _unscaled_inputs(model, training.input_names),
        "warnings": log.top(),
    }
    store.save(record)
    return canonical(record)


def member_folds(unit: FitUnit, data: UnitData) -> list[tuple[Samples, np.ndarray, np.ndarray]]:
    """Per member of the unit's training set: its samples and the (train, test) indices of
    the unit's fold, cut in the member alone (no fold spans two recordings)."""
    members = [data.member(unit.participant, member) for member in unit.members]
    return [
        (samples, *sample_folds(samples, unit.n_folds, unit.fold_mode, unit.seed)[unit.fold])
        for samples in members
    ]


class FoldSets(NamedTuple):
    """What a fit unit trains on, what it scores by task, and how many training samples
    its fold held before ``max_train_samples``."""

    training: Samples
    tests: dict[str, Samples]
    available: int


def fold_sets(unit: FitUnit, data: UnitData) -> FoldSets:
    """The unit's training samples (every member's training part of the fold, pooled,
    restricted to ``max_train``; then its shots) and its test sets by task: the scored
    participant's member tasks on their held-out fold, the others whole, a few-shot
    destination after its shots."""
    parts = member_folds(unit, data)
    pooled = _named(unit, pool([samples.take(train) for samples, train, _ in parts]))
    seed = derived_seed(unit.seed, unit.participant, unit.home_task, unit.fold)
    training = restrict(pooled, unit.max_train, seed)
    held_out = {
        samples.task: samples.take(test)
        for (owner, _), (samples, _, test) in zip(unit.members, parts, strict=True)
        if owner == unit.participant
    }
    tests = {task: held_out.get(task, data.samples[task]) for task in unit.test_tasks}
    if unit.shots:
        shots, rest = split_shots(data.samples[unit.test_tasks[0]], unit.shots)
        training = _named(unit, pool([training, shots]))
        tests = {rest.task: rest}
    return FoldSets(training, tests, len(pooled) + unit.shots)


def _halves(unit: FitUnit, data: UnitData) -> list[tuple[int, Samples, np.ndarray, np.ndarray]]:
    """Per member of the unit's training set: its owner, its samples, and the first
    (calibration) and second half of its held-out fold (``calibration_split``)."""
    return [
        (owner, samples, *calibration_split(test))
        for (owner, _), (samples, _, test) in zip(
            unit.members, member_folds(unit, data), strict=True
        )
    ]


def trust_sets(
    unit: FitUnit, data: UnitData, tests: Mapping[str, Samples]
) -> tuple[Samples, dict[str, Samples]]:
    """The calibration samples of a fit unit (the first half of every member's held-out
    fold, pooled; ``exogen.evaluation.conformal``) and, per test task, where its trust is
    measured: the second half of a member's held-out fold, the test set of another task;
    each cut to ``max_test`` as ``_score`` cuts it."""
    halves = _halves(unit, data)
    calibration = pool([samples.take(first) for _, samples, first, _ in halves])
    held_out = {
        samples.task: samples.take(second)
        for owner, samples, _, second in halves
        if owner == unit.participant
    }
    evaluation = {
        task: restrict(
            held_out.get(task, target),
            unit.max_test,
            derived_seed(unit.seed, unit.participant, task, "test"),
        )
        for task, target in tests.items()
    }
    return calibration, evaluation


def _rollout_trust(
    unit: FitUnit, model: Any, data: UnitData, tests: Mapping[str, Samples]
) -> dict[str, Any]:
    """Per test task and rollout horizon, the interval statistics of the rollouts,
    calibrated per horizon on the rollouts within the first half of the held-out folds
    of the participant's own member tasks, measured within the second half of a member's
    fold and on every window of another task; none for a training set of other
    participants' tasks only (their rollout windows are not read)."""
    own = [h for h in _halves(unit, data) if h[0] == unit.participant]
    calibrating = [data.windows[s.task].within(s.row[first]) for _, s, first, _ in own]
    pairs = [_rollout_pairs(unit, model, windows) for windows in calibrating if len(windows)]
    if not pairs:
        return {}
    horizons = unit.forecast.rollout_horizons
    calibration = {
        h: Calibration.of(
            np.concatenate([p[h][0] for p in pairs]),
            np.concatenate([p[h][1] for p in pairs]),
            unit.forecast.intervals,
        )
        for h in horizons
    }
    second = {s.task: s.row[rest] for _, s, _, rest in own}
    scores = {}
    for task, target in tests.items():
        windows = _test_windows(data, task, target)
        if task in second:
            windows = data.windows[task].within(second[task])
        measured = _rollout_pairs(unit, model, windows)
        scores[task] = {
            str(h): IntervalStats.of(*measured[h], calibration[h]).to_dict() for h in horizons
        }
    return scores


def _trust_scores(
    unit: FitUnit,
    model: Any,
    context: tuple[UnitData, ModelRegistry],
    fold: tuple[Samples, Mapping[str, Samples]],
) -> dict[str, Any]:
    """The unit's calibration size and, per test task, its interval and OOD statistics
    (``exogen.evaluation.trust``); the direct predictions at the unit's horizon. Its
    intervals are calibrated across the members of its training set when its forecast
    says so (``inner_residuals``), the OOD flag always on the calibration samples."""
    data, registry = context
    training, tests = fold
    calibration, evaluation = trust_sets(unit, data, tests)
    forecast = unit.forecast
    X = features(calibration, forecast)
    trust = Trust.of(
        features(training, forecast), (X, calibration.Y, model.predict(X)), forecast.intervals
    )
    record: dict[str, Any] = {"calibration_n": len(calibration)}
    if forecast.cross_task is not None:
        inner = inner_residuals(unit, data, registry)
        seed = derived_seed(unit.seed, unit.participant, unit.home_task, unit.fold, "sigma")
        trust = replace(
            trust, across=CrossCalibration.of(inner, forecast.intervals, forecast.cross_task, seed)
        )
        record["cross_task_n"] = [len(residuals) for _, residuals in inner]
    scores = {}
    for task, target in evaluation.items():
        X = features(target, forecast)
        scores[task] = trust.scores(X, target.Y, model.predict(X))
    return record | {"tests": scores}


def inner_residuals(
    unit: FitUnit, data: UnitData, registry: ModelRegistry
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per member of the unit's training set, in turn: the unit's model (its recipe,
    parameters and ``max_train``) fitted on the other members' training parts of the
    fold, and its inputs and residuals on the member's rows outside the second half of
    its held-out fold (where a seen cell is measured), cut to ``max_test``. No test task
    outside the training set is read (``exogen.evaluation.cross_task``)."""
    parts = member_folds(unit, data)
    where = (unit.seed, unit.participant, unit.home_task, unit.fold)
    inner = []
    for index, (samples, _, test) in enumerate(parts):
        others = [s.take(train) for j, (s, train, _) in enumerate(parts) if j != index]
        training = restrict(_named(unit, pool(others)), unit.max_train, derived_seed(*where, index))
        model = build_unit_model(registry, unit.build, unit.tuned)
        model.fit(features(training, unit.forecast), training.Y)
        rows = np.setdiff1d(np.arange(len(samples)), calibration_split(test)[1])
        scored = restrict(samples.take(rows), unit.max_test, derived_seed(*where, index, "test"))
        X = features(scored, unit.forecast)
        inner.append((X, scored.Y - model.predict(X)))
    return inner


def _named(unit: FitUnit, samples: Samples) -> Samples:
    """Pooled samples named as the unit's training set (for messages): the participant
    scored and the training set's name."""
    return replace(samples, participant=unit.participant, task=unit.home_task)


def _test_windows(data: UnitData, task: str, target: Samples) -> Windows:
    """The rollout windows of a test set: every one of a task scored whole, those within
    the rows of a part (a held-out fold, the samples after the shots)."""
    windows = data.windows[task]
    return windows if target is data.samples[task] else windows.within(target.row)


def split_shots(samples: Samples, shots: int) -> tuple[Samples, Samples]:
    """The first ``shots`` samples of a task (in time order) and the rest."""
    index = np.arange(len(samples))
    return samples.take(index[:shots]), samples.take(index[shots:])


def _adapted_scores(
    unit: FitUnit, context: tuple[UnitData, ModelRegistry], tests: Mapping[str, Samples]
) -> dict[str, Any]:
    """The scores of the model trained on the training set without the shots, then
    updated online (``partial_fit`` of its last step, after the fitted scaling) on them."""
    data, registry = context
    without = replace(unit, shots=0, test_tasks=())
    training = fold_sets(without, data).training
    shots, _ = split_shots(data.samples[unit.test_tasks[0]], unit.shots)
    model = build_unit_model(registry, unit.build, unit.tuned)
    model.fit(features(training, unit.forecast), training.Y)
    X = features(shots, unit.forecast)
    model[-1].partial_fit(model[:-1].transform(X) if len(model) > 1 else X, shots.Y)
    return {task: _score(unit, model, task, target) for task, target in tests.items()}


def _score(unit: FitUnit, model: Any, task: str, target: Samples) -> dict[str, Any]:
    """The sufficient statistics of the model's direct predictions of one test set."""
    target = restrict(
        target, unit.max_test, derived_seed(unit.seed, unit.participant, task, "test")
    )
    started = time.perf_counter()
    predicted = model.predict(features(target, unit.forecast))
    scores: dict[str, Any] = {
        **ErrorStats.of(target.Y, predicted).to_dict(),
        "predict_seconds": time.perf_counter() - started,
    }
    if unit.forecast.references:
        scores["reference_sse"] = reference_sse(
            unit.forecast.references, target.Y, target.last_step, unit.forecast.horizon
        )
    return scores


def _trajectory(unit: FitUnit, model: Any, windows: Windows) -> np.ndarray:
    """The model's rollouts from ``windows`` (``exogen.evaluation.rollout``)."""
    return roll_out(model, windows, unit.forecast.recipe)


def _rollout_pairs(
    unit: FitUnit, model: Any, windows: Windows
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per rollout horizon, the truth and the rollouts' prediction of it."""
    trajectory = _trajectory(unit, model, windows)
    return {h: rollout_targets(windows, trajectory, h)[:2] for h in unit.forecast.rollout_horizons}


def _roll_out(unit: FitUnit, model: Any, windows: Windows) -> dict[str, Any]:
    """The statistics of the rollouts from ``windows`` (on the home task, those within its
    held-out block; on another task, every one) at each rollout horizon, keyed by the
    horizon as text, as JSON stores it."""
    forecast = unit.forecast
    started = time.perf_counter()
    trajectory = _trajectory(unit, model, windows)
    scores: dict[str, Any] = {"predict_seconds": time.perf_counter() - started}
    for horizon in forecast.rollout_horizons:
        truth, guess, last = rollout_targets(windows, trajectory, horizon)
        stats: dict[str, Any] = ErrorStats.of(truth, guess).to_dict()
        if forecast.references:
            stats["reference_sse"] = reference_sse(forecast.references, truth, last, horizon)
        scores[str(horizon)] = stats
    return scores


def _unscaled_inputs(model: Any, input_names: Sequence[str]) -> list[str]:
    """The input channels the pipeline's guarded scaler only centred (none for a model
    without one; a residual model's: its correction's)."""
    steps = getattr(getattr(model, "estimator_", model), "named_steps", {})
    columns = getattr(steps.get("scale"), "unscaled_columns_", ())
    return [input_names[int(index)] for index in columns]
