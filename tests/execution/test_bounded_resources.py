"""Bounded resources: ``-j`` is capped at the CPUs available (one line says so; ``-j
100000`` started 21 workers, 5 GB, on 2 cores); a study whose samples would not fit in the
memory available is refused before they are built, with the estimate (warned above half
of it); a subsets study or a plan whose training sets run into the hundreds of thousands
is refused before any is built."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import exogen
import exogen.evaluation.memory as memory
import exogen.execution.execute as execute
from exogen.cli.main import app
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study, sample_horizons, study_samples
from exogen.experiments.planning import run_plan
from exogen.training.kind import StudyScope
from exogen.training.kinds.subsets import Subsets
from tests.evaluation.study_fakes import FakeRegistry, PairsSource
from tests.experiments.plan_configs import plan_config


@pytest.fixture
def two_cpus(monkeypatch):
    monkeypatch.setattr(execute, "cpu_count", lambda: 2)
    monkeypatch.setattr(execute, "_CAPPED", set())


@pytest.mark.parametrize(("n_jobs", "workers"), [(-1, 2), (1, 1), (2, 2), (3, 2), (100000, 2)])
def test_workers_are_capped_at_the_cpus(two_cpus, n_jobs, workers):
    assert execute.worker_count(n_jobs) == workers


def test_the_cap_is_said_once(two_cpus, caplog):
    with caplog.at_level(logging.WARNING, logger="exogen"):
        execute.worker_count(100000)
        execute.worker_count(100000)
    (record,) = caplog.records
    assert record.getMessage() == "n_jobs 100000 is more than the 2 CPU(s) available: 2 workers"


def test_a_study_at_j_100000_runs_two_workers_and_says_so_in_one_line(
    two_cpus, monkeypatch, tmp_path
):
    started: list[int] = []

    def in_this_process(n_jobs: int, return_as: str) -> Any:
        started.append(n_jobs)
        return lambda calls: (function(*args, **kwargs) for function, args, kwargs in calls)

    monkeypatch.setattr(execute, "Parallel", in_this_process)
    config = tmp_path / "study.yaml"
    config.write_text(
        "dataset: {name: synthetic, params: {participants: 1, blocks: 2}}\n"
        "algorithms: [ridge]\ntasks: [H, V]\n"
    )
    arguments = ["study", "-c", str(config), "--out", str(tmp_path / "s"), "-j", "100000"]
    result = CliRunner().invoke(app, [*arguments, "--no-progress"])
    assert result.exit_code == 0, result.output
    assert started and set(started) == {2}
    said = [line for line in result.stderr.splitlines() if "n_jobs" in line]
    assert len(said) == 1 and "n_jobs 100000 is more than the 2 CPU(s) available" in said[0]


# ---- memory -----------------------------------------------------------------------------


def _plan(**fields):
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1}},
            "selection": {"kind": "all"},
            "algorithms": ["ridge"],
            **fields,
        }
    )
    plan = resolve_study(config)
    return plan, {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}


def _nbytes(samples) -> int:
    arrays = {id(a): a for s in samples.values() for a in (s.X, s.Y, s.segment, s.row)}
    return sum(a.nbytes for a in arrays.values())


def test_the_estimate_bounds_the_samples_built_within_a_fifth():
    plan, frames = _plan(history=10, horizons=[1, 5, 10])
    rows = {key: len(frame) for key, frame in frames.items()}
    estimate = memory.samples_bytes(plan.config, rows, len(sample_horizons(plan.config)))
    built = _nbytes(study_samples(plan, frames))
    assert built <= estimate <= 1.25 * built, (built, estimate)


def test_samples_beyond_the_memory_available_are_refused_before_they_are_built(monkeypatch):
    plan, frames = _plan(history=1000)
    monkeypatch.setattr(memory, "available_memory", lambda: 4 * 10**9)
    with pytest.raises(ConfigError) as caught:
        study_samples(plan, frames)
    message = str(caught.value)
    rows = sum(len(f) for f in frames.values())
    gigabytes = 8 * (12 * 1001 + 10) * (rows + max(len(f) for f in frames.values())) / 1e9
    assert message.startswith(
        f"field 'history': the samples of this study take about {gigabytes:.1f} GB ({rows:,} "
        "rows of 12,012 input values (history 1000) at 1 horizon(s), 8 bytes each), of the "
        "4.0 GB of memory available; choose a shorter history"
    )


def test_samples_above_half_the_memory_are_warned_of(monkeypatch, caplog):
    plan, frames = _plan(history=2)
    rows = {key: len(frame) for key, frame in frames.items()}
    needed = memory.samples_bytes(plan.config, rows, 1)
    monkeypatch.setattr(memory, "available_memory", lambda: int(1.5 * needed))
    with caplog.at_level(logging.WARNING, logger="exogen"):
        samples = study_samples(plan, frames)
    assert len(samples) == 6
    (record,) = [r for r in caplog.records if "GB of memory available" in r.getMessage()]
    assert record.getMessage().endswith("the machine may start to swap")
    monkeypatch.setattr(memory, "available_memory", lambda: 3 * needed)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="exogen"):
        study_samples(plan, frames)
    assert not caplog.records


def test_the_memory_available_is_read_from_the_system():
    available = memory.available_memory()
    assert available is None or available > 0


# ---- training subsets -------------------------------------------------------------------


def test_subsets_by_the_hundred_thousand_are_refused():
    tasks = tuple(f"T{i}" for i in range(20))
    scope = StudyScope(participants=(1,), tasks=tasks)
    Subsets(sizes=[1, 2, 3]).check(scope)  # 20 + 190 + 1140 sets
    with pytest.raises(ConfigError) as caught:
        Subsets(sizes=[9, 10]).check(scope)
    count = 167960 + 184756  # C(20, 9) + C(20, 10)
    assert str(caught.value) == (
        f"field 'training.sizes': subsets of size(s) [9, 10] of 20 tasks are {count:,} "
        "training sets per participant, above the bound of 10,000; choose fewer or smaller "
        "sizes, or fewer tasks"
    )


class ManyTasks(PairsSource):
    """PairsSource with 20 task names (a plan is refused before any is loaded)."""

    def tasks(self) -> tuple[str, ...]:
        return tuple(f"T{i}" for i in range(20))


def test_a_plan_whose_budgets_need_too_many_subsets_names_its_budget(tmp_path):
    config = plan_config(tmp_path / "plan", plan={"budget": [10], "search": "greedy"})
    with pytest.raises(ConfigError) as caught:
        run_plan(config, dataset=ManyTasks(), registry=FakeRegistry())
    count = sum(int(np.round(_comb(20, k))) for k in range(1, 11))
    assert str(caught.value).startswith(
        "field 'plan.budget': budget(s) [10] of 20 tasks (search greedy) need a study of "
        f"every subset of size(s) [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]: {count:,} training sets"
    )
    assert not (tmp_path / "plan").exists()


def _comb(n: int, k: int) -> float:
    """n choose k by the product formula (not math.comb, which the code uses)."""
    return float(np.prod([(n - i) / (k - i) for i in range(k)]))
