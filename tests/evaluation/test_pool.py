"""While the fork server gets ready, the study's process computes units itself; then the
workers take the rest, and every unit is computed once."""

from __future__ import annotations

from concurrent.futures import Future

from exogen.evaluation.pool import queued, while_server_starts


class ReadyAfter:
    """A fork server that is ready after ``checks`` looks at it."""

    def __init__(self, checks: int) -> None:
        self.checks = checks

    def wait(self, timeout=None) -> bool:
        self.checks -= 1
        return self.checks < 0


def _here(unit: int) -> dict:
    return {"unit": unit, "where": "here"}


def _submit(_function, unit: int) -> Future:
    future: Future = Future()
    future.set_result({"unit": unit, "where": "worker"})
    return future


def _both(n_units: int, checks: int) -> list[dict]:
    waiting = iter(range(n_units))
    first = list(while_server_starts(waiting, _here, ReadyAfter(checks)))
    return first + list(queued(waiting, _submit, 4))


def test_units_run_here_until_the_server_is_ready_then_in_the_workers():
    records = _both(12, checks=3)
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

    def submit(function, unit: int) -> Future:
        assert len(submitted) - len(yielded) < 3
        submitted.append(unit)
        return _submit(function, unit)

    for record in queued(iter(range(10)), submit, 3):
        yielded.append(record)
    assert sorted(r["unit"] for r in yielded) == list(range(10))
