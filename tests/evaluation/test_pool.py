"""While no worker has started, the study's process computes units itself; every unit is
computed once, wherever it ran."""

from __future__ import annotations

import threading
from concurrent.futures import Future

import pytest

from exogen.evaluation.pool import schedule


class SlowStart:
    """A pool whose workers start after ``checks`` looks at them, or after ``seconds``
    whatever the scheduler does: the units submitted before then finish when they do;
    those submitted after, at once."""

    def __init__(self, checks: int, seconds: float = 30.0) -> None:
        self.checks = checks
        self.pending: list[tuple[Future, int]] = []
        self.lock = threading.Lock()
        self.up = checks <= 0
        timer = threading.Timer(seconds, self.start)
        timer.daemon = True
        timer.start()

    def start(self) -> None:
        with self.lock:
            self.up = True
            for future, unit in self.pending:
                future.set_result({"unit": unit, "where": "worker"})
            self.pending.clear()

    def submit(self, _function, unit: int) -> Future:
        future: Future = Future()
        with self.lock:
            if self.up:
                future.set_result({"unit": unit, "where": "worker"})
            else:
                self.pending.append((future, unit))
        return future

    def wait(self, timeout=None) -> bool:
        self.checks -= 1
        if self.checks < 0:
            self.start()
        return self.up

    def set(self) -> None:
        raise AssertionError("only workers set it")


def _here(unit: int) -> dict:
    return {"unit": unit, "where": "here"}


def _run(pool: SlowStart, n_units: int, queued: int = 4) -> list[dict]:
    return list(schedule(iter(range(n_units)), pool.submit, _here, pool, queued))


def test_units_after_the_queue_run_here_until_a_worker_starts():
    records = _run(SlowStart(checks=2), n_units=12)
    assert sorted(r["unit"] for r in records) == list(range(12))
    # four queued for the workers (0-3), two computed here while they started (4, 5)
    assert [r["unit"] for r in records if r["where"] == "here"] == [4, 5]


def test_a_warm_pool_gets_every_unit():
    records = _run(SlowStart(checks=0), n_units=12)
    assert sorted(r["unit"] for r in records) == list(range(12))
    assert all(r["where"] == "worker" for r in records)


def test_fewer_units_than_the_queue_run_in_the_workers():
    records = _run(SlowStart(checks=10**6, seconds=0.2), n_units=3)
    assert sorted((r["unit"], r["where"]) for r in records) == [(u, "worker") for u in range(3)]


def test_a_pool_that_cannot_start_fails_before_the_study_is_computed_here():
    computed_here = []

    def here(unit: int) -> dict:
        computed_here.append(unit)
        return _here(unit)

    class Broken(SlowStart):
        def submit(self, _function, unit: int) -> Future:
            future: Future = Future()
            future.set_exception(RuntimeError("worker could not start"))
            return future

    pool = Broken(checks=10**6)
    with pytest.raises(RuntimeError, match="could not start"):
        list(schedule(iter(range(50)), pool.submit, here, pool, 4))
    assert computed_here == []
