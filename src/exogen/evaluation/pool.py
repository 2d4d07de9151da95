"""Worker processes for the units of a study on this machine (``backend: processes``).

Why not joblib's loky workers (``backend: joblib``): each loky worker is a fresh
interpreter that imports scikit-learn, xgboost and exogen itself (about 2 s of CPU on
the reference machine) before its first unit, and every unit ships its participant's
samples to the worker again. On 2 cores that start-up costs as much as a dozen small
units, and it is paid in every study. Here the workers are forked from a *fork server*
(the standard library's ``forkserver`` start method) that imported those modules once, so
a new worker starts in milliseconds, already warm, and the process that forks it never
ran a model (forking a process that did, with its OpenMP and BLAS threads, can hang).
Each worker receives the study's payloads (``UnitData``) once, when it starts; a unit is
then sent as its description alone. Where the fork server does not exist (Windows), the
workers are spawned, which is what loky does.

A worker limits its BLAS/OpenMP pools to one thread, so that ``n_jobs`` workers use
``n_jobs`` cores and the timings stay comparable.

A cold fork server spends seconds importing before it can fork the first worker; until
it is ready, the study's own process computes the next units itself (one thread, as a
worker would), so that its core does not wait, and creates the workers after the unit in
hand.
"""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from threadpoolctl import threadpool_limits

#: what a worker imports before its first unit: the fork server imports it once, and
#: every worker forked from it starts with it imported
PRELOAD = ("__main__", "exogen.evaluation.work", "exogen.models.registry")

#: what a worker holds for the life of the pool: the work function and what every unit
#: reads (set by ``_start_worker``)
_WORKER: dict[str, Any] = {}
#: how long the study's process waits for the fork server before computing a unit
#: itself
SERVER_WAIT_SECONDS = 0.25
#: set once the fork server ``prestart`` started can fork workers (and while none was
#: started: the pool then starts the server itself, waiting for it)
_SERVER_READY = threading.Event()
_SERVER_READY.set()
#: whether ``prestart`` started the server already
_PRESTARTED = False


def start_method() -> str:
    """``forkserver`` where the platform has it, else ``spawn``."""
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def _context() -> Any:
    context = multiprocessing.get_context(start_method())
    if start_method() == "forkserver":
        # only read when the fork server starts: a server already running keeps its own
        context.set_forkserver_preload(list(PRELOAD))
    return context


def prestart() -> None:
    """Start the fork server in the background, so that its imports overlap what the
    study does before its first unit (loading the data, building the samples); a server
    this process started before is left as it is."""
    global _PRESTARTED
    if start_method() == "forkserver" and not _PRESTARTED:
        _PRESTARTED = True
        _SERVER_READY.clear()
        threading.Thread(target=_start_server, name="exogen-forkserver", daemon=True).start()


def _start_server() -> None:
    # starting any process of the context starts the server first (the standard
    # library's only public way to start it); the process starts once the server has
    # imported what it preloads
    try:
        process = _context().Process(target=_nothing)
        process.start()
        process.join()
    finally:
        _SERVER_READY.set()


def _nothing() -> None:
    """The work of the process that starts the fork server."""


def _start_worker(work: Callable[..., dict[str, Any]], shared: tuple[Any, ...]) -> None:
    """Keep the work function and the shared arguments; one BLAS/OpenMP thread."""
    _WORKER["work"] = work
    _WORKER["shared"] = shared
    _WORKER["limits"] = threadpool_limits(limits=1)


def _run_unit(unit: Any) -> dict[str, Any]:
    payloads, *rest = _WORKER["shared"]
    return _WORKER["work"](unit, payloads[unit.payload], *rest)


def run_units(
    work: Callable[..., dict[str, Any]],
    units: Sequence[Any],
    payloads: Mapping[Any, Any],
    rest: tuple[Any, ...],
    n_workers: int,
) -> Iterator[dict[str, Any]]:
    """``work(unit, payloads[unit.payload], *rest)`` for every unit in ``n_workers``
    processes (and in this one while the fork server gets ready), yielded as each
    finishes.

    At most ``2 * n_workers`` units are queued at a time, in the order given, so that the
    store's units are computed roughly in table order and a stopped run has no backlog.
    If the caller stops early (an error, an interrupt), the queued units are dropped and
    the ones running finish and store themselves before the error goes on (a Ctrl-C
    reaches the workers too, and ends them at once)."""

    def here(unit: Any) -> dict[str, Any]:
        with threadpool_limits(limits=1):
            return work(unit, payloads[unit.payload], *rest)

    waiting = iter(units)
    yield from while_server_starts(waiting, here, _SERVER_READY)
    executor = ProcessPoolExecutor(
        max_workers=n_workers,
        mp_context=_context(),
        initializer=_start_worker,
        initargs=(work, (dict(payloads), *rest)),
    )
    try:
        yield from queued(waiting, executor.submit, 2 * n_workers)
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


def while_server_starts(
    waiting: Iterator[Any], here: Callable[[Any], dict[str, Any]], ready: threading.Event
) -> Iterator[dict[str, Any]]:
    """The records of units computed ``here``, one by one, until ``ready`` is set (each
    after waiting ``SERVER_WAIT_SECONDS`` for it) or no unit is left."""
    while not ready.wait(SERVER_WAIT_SECONDS):
        unit = next(waiting, None)
        if unit is None:
            return
        yield here(unit)


def queued(
    waiting: Iterator[Any],
    submit: Callable[[Callable[[Any], dict[str, Any]], Any], Future[dict[str, Any]]],
    most: int,
) -> Iterator[dict[str, Any]]:
    """The records of the units ``submit(_run_unit, unit)`` computes, at most ``most``
    submitted at a time, yielded as each finishes."""
    running: set[Future[dict[str, Any]]] = set()
    while True:
        while len(running) < most and (unit := next(waiting, None)) is not None:
            running.add(submit(_run_unit, unit))
        if not running:
            return
        done, running = wait(running, return_when=FIRST_COMPLETED)
        for future in done:
            yield future.result()
