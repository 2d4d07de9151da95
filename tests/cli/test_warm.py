"""The command line starts the workers' fork server first only for a command that will
run units in workers."""

from __future__ import annotations

import pytest

from exogen.cli import warm


@pytest.fixture
def started(monkeypatch):
    calls = []
    monkeypatch.setattr(warm, "prestart", lambda: calls.append(True))
    return calls


@pytest.mark.parametrize(
    "argv",
    [
        ["exogen", "study"],
        ["exogen", "study", "--out", "runs/x", "-j", "2"],
        ["exogen", "plan", "--config", "plan.yaml"],
        ["exogen", "sensitivity", "-j", "-1"],
    ],
)
def test_a_parallel_command_starts_the_fork_server(argv, started):
    assert warm.warm_start(argv) and started == [True]


@pytest.mark.parametrize(
    "argv",
    [
        ["exogen"],
        ["exogen", "--version"],
        ["exogen", "report", "runs/x"],
        ["exogen", "fit", "--out", "m.skops"],
        ["exogen", "study", "--help"],
        ["exogen", "study", "-j", "1"],
        ["exogen", "study", "-j1"],
        ["exogen", "plan", "--n-jobs", "1"],
        ["exogen", "plan", "--n-jobs=1"],
    ],
)
def test_anything_else_starts_nothing(argv, started):
    assert not warm.warm_start(argv) and started == []
