"""While the fork server gets ready, the study's process computes units itself; then the
workers take the rest, and every unit is computed once. The workers are kept for the
next call, which they compute with its own arguments, and end when idle."""

from __future__ import annotations

import os
import time
from concurrent.futures import Future
from typing import NamedTuple

import pytest

from exogen.execution import pool
from exogen.execution.pool import queued, run_units, while_server_starts


class ReadyAfter:
    """A fork server that is ready after ``checks`` looks at it."""

    def __init__(self, checks: int) -> None:
        self.checks = checks

    def wait(self, timeout=None) -> bool:
        return self.is_set()

    def is_set(self) -> bool:
        self.checks -= 1
        return self.checks < 0


def _here(unit: int) -> dict:
    return {"unit": unit, "where": "here"}


def _submit(unit: int) -> Future:
    future: Future = Future()
    future.set_result({"unit": unit, "where": "worker"})
    return future


def _both(n_units: int, checks: int) -> list[dict]:
    waiting = iter(range(n_units))
    first = list(while_server_starts(waiting, _here, ReadyAfter(checks)))
    return first + list(queued(waiting, _submit, 4))


def test_units_run_here_until_the_server_is_ready_then_in_the_workers():
    # the first look is the wait, each later one comes before a unit here
    records = _both(12, checks=4)
    assert sorted(r["unit"] for r in records) == list(range(12))
    assert [r["unit"] for r in records if r["where"] == "here"] == [0, 1, 2]


def test_a_ready_server_gets_every_unit():
    records = _both(12, checks=0)
    assert sorted(r["unit"] for r in records) == list(range(12))
    assert all(r["where"] == "worker" for r in records)


def test_a_study_smaller_than_the_wait_is_computed_here():
    records = _both(2, checks=10)
    assert [(r["unit"], r["where"]) for r in records] == [(0, "here"), (1, "here")]


def test_at_most_the_queue_is_submitted_and_not_yet_yielded():
    submitted: list[int] = []
    yielded: list[dict] = []

    def submit(unit: int) -> Future:
        assert len(submitted) - len(yielded) < 3
        submitted.append(unit)
        return _submit(unit)

    for record in queued(iter(range(10)), submit, 3):
        yielded.append(record)
    assert sorted(r["unit"] for r in yielded) == list(range(10))


class Unit(NamedTuple):
    number: int
    payload: str


def _record(unit: Unit, payload: int, offset: int) -> dict:
    time.sleep(0.05)  # long enough for every worker to take units
    return {"value": unit.number * payload + offset, "pid": os.getpid()}


def _run(payload: int, offset: int, n_workers: int = 2) -> list[dict]:
    # a fork server an earlier test started may still be starting: these tests are
    # about the workers, not about the units run here meanwhile
    assert pool._SERVER_READY.wait(120)
    units = [Unit(number, "p") for number in range(8)]
    return list(run_units(_record, units, {"p": payload}, (offset,), n_workers))


def _gone(pids: set[int]) -> bool:
    for _ in range(100):
        alive = set()
        for pid in pids:
            try:
                os.kill(pid, 0)
                alive.add(pid)
            except ProcessLookupError:
                pass
        if not alive:
            return True
        time.sleep(0.05)
    return False


def test_the_next_call_reuses_the_workers_with_its_own_arguments():
    first = _run(payload=3, offset=1)
    second = _run(payload=10, offset=5)
    assert sorted(r["value"] for r in first) == [3 * n + 1 for n in range(8)]
    assert sorted(r["value"] for r in second) == [10 * n + 5 for n in range(8)]
    assert {r["pid"] for r in second} <= {r["pid"] for r in first}
    assert os.getpid() not in {r["pid"] for r in first + second}


def test_idle_workers_end(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(pool, "IDLE_SECONDS", 0.1)
    pids = {r["pid"] for r in _run(payload=1, offset=0)}
    assert _gone(pids)
    assert not pool._KEPT


def test_another_number_of_workers_ends_the_kept_ones():
    pids = {r["pid"] for r in _run(payload=1, offset=0, n_workers=2)}
    again = {r["pid"] for r in _run(payload=1, offset=0, n_workers=1)}
    assert not pids & again
    assert _gone(pids)


def test_a_failing_call_ends_its_workers():
    pids = {r["pid"] for r in _run(payload=1, offset=0)}
    with pytest.raises(TypeError):
        _run(payload=None, offset=0)  # None * 0 in a worker
    assert _gone(pids)
    assert not pool._KEPT
