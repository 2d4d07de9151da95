"""Worker processes for the units of a study on this machine (``backend: processes``).

Why not joblib's loky workers (``backend: joblib``): each loky worker is a fresh
interpreter that imports scikit-learn, xgboost and exogen itself (about 2 s of CPU on
the reference machine) before its first unit, and every unit ships its participant's
samples to the worker again. On 2 cores that start-up costs as much as a dozen small
units, and every process that runs a study pays it. Here the workers are forked from a
*fork server* (the standard library's ``forkserver`` start method) that imported those
modules once, so a new worker starts in milliseconds, already warm, and the process that
forks it never ran a model (forking a process that did, with its OpenMP and BLAS
threads, can hang). Each worker reads the study's unit_data (``UnitData``) once; a unit
is then sent as its description alone. Where the fork server does not exist (Windows),
the workers are spawned, which is what loky does.

A worker limits its BLAS/OpenMP pools to one thread, so that ``n_jobs`` workers use
``n_jobs`` cores and the timings stay comparable.

A cold fork server spends seconds importing before it can fork the first worker; until
it is ready, the study's own process computes the next units itself (one thread, as a
worker would), so that its core does not wait, and creates the workers after the unit in
hand.

The workers outlive the study: the next study of the same process (a grid's next
variant, a plan's, a notebook's next cell) reuses them, as joblib reuses loky's, and they
end after ``IDLE_SECONDS`` without work. So each study's shared arguments go to them
through a temporary file, read once per worker and study, rather than when the worker
starts.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import pickle
import tempfile
import threading
import uuid
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NamedTuple

from threadpoolctl import threadpool_limits

#: what a worker imports before its first unit: the fork server imports it once, and
#: every worker forked from it starts with it imported
PRELOAD = ("__main__", "exogen.evaluation.work", "exogen.models.registry")

#: what a worker holds: its thread limits, and the work function and what every unit
#: reads for the study whose file it read last
_WORKER: dict[str, Any] = {}
#: how long workers wait for the next study before they end (loky's default too)
IDLE_SECONDS = 300.0
#: how long the study's process waits for the fork server before computing a unit
#: itself
SERVER_WAIT_SECONDS = 0.25
#: set once the fork server ``prestart`` started can fork workers (and while none was
#: started: the pool then starts the server itself, waiting for it)
_SERVER_READY = threading.Event()
_SERVER_READY.set()
#: whether ``prestart`` started the server already
_PRESTARTED = False


class _Kept(NamedTuple):
    """The workers kept for the next study, and the timer that ends them."""

    executor: ProcessPoolExecutor
    n_workers: int
    timer: threading.Timer


#: the kept workers (at most one pool), under ``_KEPT_LOCK``
_KEPT: list[_Kept] = []
_KEPT_LOCK = threading.Lock()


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


def _start_worker() -> None:
    """One BLAS/OpenMP thread for the life of the worker."""
    _WORKER["limits"] = threadpool_limits(limits=1)


def _run_unit(shared: str, unit: Any) -> dict[str, Any]:
    """The unit's record; ``shared`` names the file of the study's work function and
    shared arguments, read at the worker's first unit of that study."""
    if _WORKER.get("file") != shared:
        _WORKER.pop("shared", None)  # the previous study's, before reading the next
        with open(shared, "rb") as file:
            _WORKER["shared"] = pickle.load(file)
        _WORKER["file"] = shared
    work, unit_data, *rest = _WORKER["shared"]
    return work(unit, unit_data[unit.data_key], *rest)


def run_units(
    work: Callable[..., dict[str, Any]],
    units: Sequence[Any],
    unit_data: Mapping[Any, Any],
    rest: tuple[Any, ...],
    n_workers: int,
) -> Iterator[dict[str, Any]]:
    """``work(unit, unit_data[unit.data_key], *rest)`` for every unit in ``n_workers``
    processes (and in this one while the fork server gets ready), yielded as each
    finishes.

    At most ``2 * n_workers`` units are queued at a time, in the order given, so that the
    store's units are computed roughly in table order and a stopped run has no backlog.
    If the caller stops early (an error, an interrupt), the queued units are dropped, the
    ones running finish and store themselves before the error goes on (a Ctrl-C reaches
    the workers too, and ends them at once), and the workers end; otherwise they are kept
    for the next call."""

    def here(unit: Any) -> dict[str, Any]:
        with threadpool_limits(limits=1):
            return work(unit, unit_data[unit.data_key], *rest)

    waiting = iter(units)
    executor = _take_kept(n_workers)
    if executor is None:
        yield from while_server_starts(waiting, here, _SERVER_READY)
        first = next(waiting, None)
        if first is None:  # all done here: no workers, no file
            return
        waiting = itertools.chain([first], waiting)
        executor = ProcessPoolExecutor(
            max_workers=n_workers, mp_context=_context(), initializer=_start_worker
        )
    with _shared_file((work, dict(unit_data), *rest)) as shared:

        def submit(unit: Any) -> Future[dict[str, Any]]:
            return executor.submit(_run_unit, shared, unit)

        try:
            yield from queued(waiting, submit, 2 * n_workers)
        except BaseException:
            executor.shutdown(wait=True, cancel_futures=True)
            raise
    _keep(executor, n_workers)


@contextmanager
def _shared_file(shared: tuple[Any, ...]) -> Iterator[str]:
    """A private temporary file holding ``shared``, removed when the study is done; its
    name is never reused (a worker takes a name it read before for the same study)."""
    descriptor, name = tempfile.mkstemp(prefix=f"exogen-study-{uuid.uuid4().hex}-")
    try:
        with os.fdopen(descriptor, "wb") as file:
            pickle.dump(shared, file, protocol=pickle.HIGHEST_PROTOCOL)
        yield name
    finally:
        Path(name).unlink(missing_ok=True)


def _take_kept(n_workers: int) -> ProcessPoolExecutor | None:
    """The kept workers if there are ``n_workers`` of them (others end); none kept, none."""
    with _KEPT_LOCK:
        kept = _KEPT.pop() if _KEPT else None
    if kept is None:
        return None
    kept.timer.cancel()
    if kept.n_workers == n_workers:
        return kept.executor
    kept.executor.shutdown(wait=True)
    return None


def _keep(executor: ProcessPoolExecutor, n_workers: int) -> None:
    """Keep the workers for the next study; they end after ``IDLE_SECONDS`` without one."""
    timer = threading.Timer(IDLE_SECONDS, _end_kept, args=(executor,))
    timer.daemon = True
    with _KEPT_LOCK:
        _KEPT.append(_Kept(executor, n_workers, timer))
    timer.start()


def _end_kept(executor: ProcessPoolExecutor) -> None:
    """End the kept workers, unless a study took them in the meantime."""
    with _KEPT_LOCK:
        if not (_KEPT and _KEPT[0].executor is executor):
            return
        _KEPT.clear()
    executor.shutdown(wait=True)


def while_server_starts(
    waiting: Iterator[Any], here: Callable[[Any], dict[str, Any]], ready: threading.Event
) -> Iterator[dict[str, Any]]:
    """The records of units computed ``here``, one by one, until ``ready`` is set or no
    unit is left; after waiting ``SERVER_WAIT_SECONDS`` for it once, not between units,
    so that this core never idles."""
    if ready.wait(SERVER_WAIT_SECONDS):
        return
    while not ready.is_set():
        unit = next(waiting, None)
        if unit is None:
            return
        yield here(unit)


def queued(
    waiting: Iterator[Any],
    submit: Callable[[Any], Future[dict[str, Any]]],
    most: int,
) -> Iterator[dict[str, Any]]:
    """The records of the units ``submit(unit)`` computes, at most ``most`` submitted at a
    time, yielded as each finishes."""
    running: set[Future[dict[str, Any]]] = set()
    while True:
        while len(running) < most and (unit := next(waiting, None)) is not None:
            running.add(submit(unit))
        if not running:
            return
        done, running = wait(running, return_when=FIRST_COMPLETED)
        for future in done:
            yield future.result()
