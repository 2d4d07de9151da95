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
from typing import Any

import numpy as np

from exogen.evaluation.folds import fold_indices
from exogen.evaluation.metrics import ErrorStats
from exogen.evaluation.plan import ModelRegistry
from exogen.evaluation.store import UnitStore, canonical
from exogen.evaluation.units import FitUnit, TuneUnit
from exogen.samples import Samples, subsample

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

    def __exit__(self, *exc: Any) -> None:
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
    candidates: list[dict[str, Any]] = []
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
