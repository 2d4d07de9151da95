"""Compute the missing work units, in this process or in parallel workers.

Units run in this process (``n_jobs`` 1), in joblib's loky workers (``backend: joblib``,
the default) or on a dask.distributed cluster (``backend: dask``, optional extra
``cluster``). loky starts its workers as fresh interpreters that never run the caller's
script, so a script without a main guard runs its top level once; they are kept for the
next study of the process (ended after loky's idle timeout), and joblib hands large arrays
to them through shared memory maps. An own fork-server pool was measured at 1.69x against
loky's 1.66x median speed-up on the study bench (docs/performance.md): under the 10% that
would justify keeping it. Every fit is single-threaded (``n_threads=1`` to the model, BLAS
limited by threadpoolctl in the worker), so that ``n_jobs`` workers use ``n_jobs`` cores
and timings are comparable.
A worker writes its unit to the store as soon as it is done, so a run killed at any
moment loses only the units in flight.
"""

from __future__ import annotations

import logging
import os
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

from joblib import Parallel, cpu_count, delayed, parallel_config
from threadpoolctl import threadpool_limits

from exogen.config.run_options import RunOptions
from exogen.errors import ConfigError, ExogenError
from exogen.evaluation.resolved import ModelRegistry
from exogen.evaluation.units import FitUnit, TuneUnit, UnitData
from exogen.execution.orphans import watch_parent
from exogen.store.identity import change_reason
from exogen.store.unit_store import UnitStore

Work = Callable[..., dict[str, Any]]
_log = logging.getLogger(__name__)


#: the steps of a study, in order, as its progress events name them
STEPS: tuple[str, ...] = ("loading", "tuning", "fitting", "analysing", "writing")


@dataclass(frozen=True)
class Progress:
    """How far a run is. ``stage`` names what is running (a study, one variant of a grid,
    one candidate of a choice) and ``step`` which of its ``STEPS``; in ``tuning`` and
    ``fitting``, ``done`` of ``total`` units are finished, ``reused`` of those taken from
    the unit store without computing (``total`` 0: a step without units)."""

    stage: str
    done: int
    total: int
    reused: int
    step: str = "fitting"


#: called when a step starts and after every unit; the CLI draws a progress bar from it
ProgressCallback = Callable[[Progress], None]


class UnitCounter:
    """Counts finished units and reports each to an optional progress callback; of the
    computed ones, also those recomputed because the code that computed them changed, by
    reason (``exogen.store.identity.change_reason``). ``step`` announces a step before
    any of its units is done, so that a display shows it from its first second."""

    def __init__(self, stage: str, total: int, callback: ProgressCallback | None) -> None:
        self.stage, self.total, self.callback = stage, total, callback
        self.computed = 0
        self.reused = 0
        self.current = STEPS[0]
        self._done = self._reused = 0  # in the current step
        self.recomputed_because: Counter[str] = Counter()

    def step(self, name: str, total: int = 0) -> None:
        """Step ``name`` starts, with ``total`` units to finish (0: none to count)."""
        self.current, self.total, self._done, self._reused = name, total, 0, 0
        self._report()

    def __call__(self, reused: bool) -> None:
        if reused:
            self.reused += 1
            self._reused += 1
        else:
            self.computed += 1
        self._done += 1
        self._report()

    def _report(self) -> None:
        if self.callback is not None:
            event = Progress(self.stage, self._done, self.total, self._reused, self.current)
            self.callback(event)

    def counts(self) -> dict[str, Any]:
        return {
            "computed": self.computed,
            "reused": self.reused,
            "recomputed": sum(self.recomputed_because.values()),
            "recomputed_because": dict(self.recomputed_because.most_common()),
        }


def execute(
    work: Work,
    units: Sequence[TuneUnit | FitUnit],
    unit_data: Mapping[tuple[int, int], UnitData],
    registry: ModelRegistry,
    store: UnitStore,
    options: RunOptions,
    tally: UnitCounter,
) -> dict[str, dict[str, Any]]:
    """Records of ``units``: loaded from the store where done, computed otherwise.

    ``unit_data`` maps a unit's ``data_key`` (participant, horizon) to what it reads."""
    records: dict[str, dict[str, Any]] = {}
    missing = []
    for unit in units:
        record = store.load(unit.key)
        if record is None:
            missing.append(unit)
            previous = store.previous_code(unit.key, unit.description)
            if previous is not None:
                tally.recomputed_because[change_reason(previous, unit.description["code"])] += 1
        else:
            records[unit.key] = record
            tally(True)
    if not missing:
        return records
    for record in _records(_Batch(work, missing, unit_data, registry, store), options):
        records[record["key"]] = record
        tally(False)
    return records


class _Batch(NamedTuple):
    """The units to compute and what each needs."""

    work: Work
    units: Sequence[Any]
    unit_data: Mapping[tuple[int, int], UnitData]
    registry: ModelRegistry
    store: UnitStore


#: the thread limit of a worker process, set by its first unit
_WORKER_LIMITS: threadpool_limits | None = None


def _single_threaded(work: Work, *args: Any) -> dict[str, Any]:
    """``work(*args)`` in a worker process whose BLAS/OpenMP pools are limited to one
    thread (set once per process: the limit stays for the worker's life)."""
    global _WORKER_LIMITS
    if _WORKER_LIMITS is None:
        _WORKER_LIMITS = threadpool_limits(limits=1)
    return work(*args)


def _in_this_process(batch: _Batch) -> Iterator[dict[str, Any]]:
    """No pickling, no workers, tracebacks as they are (``n_jobs`` 1)."""
    work, units, unit_data, registry, store = batch
    with threadpool_limits(limits=1):
        for unit in units:
            yield work(unit, unit_data[unit.data_key], registry, store)


def _records(batch: _Batch, options: RunOptions) -> Iterator[dict[str, Any]]:
    """The batch's records as they finish: on the dask cluster, else in this process
    (``n_jobs`` 1) or in the backend's worker processes."""
    if options.backend == "dask":
        return _dask_map(batch, options)
    if options.n_jobs == 1:
        return _in_this_process(batch)
    return _joblib_map(batch, options)


def worker_count(n_jobs: int) -> int:
    """The workers of ``n_jobs`` (-1: one per CPU), at most one per CPU this process may
    use (its affinity and container quota, as joblib counts them): more only share the
    CPUs, each with its own memory (``-j 100000`` started 21 workers, 5 GB, on 2 cores,
    and took ten times longer than ``-j 2``). Capping is said once per process."""
    available = cpu_count()
    if n_jobs == -1 or n_jobs <= available:
        return available if n_jobs == -1 else n_jobs
    if n_jobs not in _CAPPED:
        _CAPPED.add(n_jobs)
        _log.warning(
            "n_jobs %d is more than the %d CPU(s) available: %d workers",
            n_jobs,
            available,
            available,
        )
    return available


#: the ``n_jobs`` values already said to be capped
_CAPPED: set[int] = set()


def _joblib_map(batch: _Batch, options: RunOptions) -> Iterator[dict[str, Any]]:
    work, units, unit_data, registry, store = batch
    workers = worker_count(options.n_jobs)
    # every worker watches this process from its start (exogen.execution.orphans)
    with parallel_config(backend="loky", initializer=watch_parent, initargs=(os.getpid(),)):
        parallel = Parallel(n_jobs=min(workers, len(units)), return_as="generator_unordered")
        yield from parallel(
            delayed(_single_threaded)(work, u, unit_data[u.data_key], registry, store)
            for u in units
        )


def _killed(unit: TuneUnit | FitUnit) -> str:
    """What to say when every worker that computed ``unit`` died (dask gives up after
    ``distributed.scheduler.allowed-failures`` of them): most often the memory."""
    fold = f", fold {unit.fold}" if isinstance(unit, FitUnit) else ""
    return (
        f"dask: the workers computing {unit.algorithm} for participant {unit.participant}, "
        f"home task {unit.home_task}{fold} died each time (out of memory? a crash in the "
        "model's library?); the units finished before are stored: rerun with fewer "
        "workers (-j) or a smaller max_train_samples to resume"
    )


def _dask_map(batch: _Batch, options: RunOptions) -> Iterator[dict[str, Any]]:
    work, units, unit_data, registry, store = batch
    try:
        from dask.distributed import Client, KilledWorker, LocalCluster, as_completed
    except ImportError:
        raise ConfigError(
            "field 'backend': 'dask' needs dask.distributed, which is not installed; "
            "install the extra: pip install 'exogen[cluster]' (or use backend: joblib)"
        ) from None
    if options.dask_address:
        client = Client(options.dask_address)
    else:
        workers = worker_count(options.n_jobs)
        # the dashboard on a free port: on dask's fixed 8787, a second study running at
        # once (or a cluster of the user's) would make dask warn on stderr, even under -q
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
        client = Client(cluster)
    try:
        # a list of one: scattering a mapping would name the data by its keys, and every
        # participant's tasks would share one name
        shared = {p: client.scatter([data], broadcast=True)[0] for p, data in unit_data.items()}
        futures = {
            client.submit(
                _single_threaded, work, u, shared[u.data_key], registry, store, pure=False
            ): u
            for u in units
        }
        for future in as_completed(futures):
            try:
                yield future.result()
            except KilledWorker:
                raise ExogenError(_killed(futures[future])) from None
    finally:
        client.close()
        if not options.dask_address:
            cluster.close()
