"""``exogen plan`` end to end on a dataset whose coverage is known: tasks A and B cover
the same region, C a region far away (``study_fakes.PairsSource``), so a nearest-neighbour
model recorded on C and on A or B predicts the last task well, and recorded on one task
predicts at most one of the others."""

from __future__ import annotations

import json

import pytest

from exogen.config.planning import PlanQuestion
from exogen.experiments.planning import run_plan, subset_sizes
from tests.evaluation.study_fakes import FakeRegistry
from tests.experiments.plan_configs import SOURCE, plan_config


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    return out, run_plan(plan_config(out), dataset=SOURCE, registry=FakeRegistry())


def test_the_plan_records_the_far_task_and_its_score_rises_with_k(planned):
    _, outcome = planned
    table = outcome.table
    pooled = table[(table["scope"] == "pooled") & (table["objective"] == "mean")]
    chosen = dict(zip(pooled["budget"], pooled["chosen"], strict=True))
    assert chosen[1] in ("A", "B")  # one task covers at most one other: A or B covers B or A
    assert "C" in chosen[2].split("+")  # C and one of A, B cover the remaining one
    scores = dict(zip(pooled["budget"], pooled["score"], strict=True))
    assert scores[2] > scores[1] + 50  # a covered task is predicted well, R² in percent
    held = table[(table["scope"] == "held_out") & (table["objective"] == "mean")]
    assert set(held["participant"]) == {1, 2}
    assert all("C" in c.split("+") for c in held[held["budget"] == 2]["chosen"])


def test_the_plan_folder_holds_the_record_table_and_figure(planned):
    out, outcome = planned
    folder = outcome.folder
    assert folder.path == out / "plan"
    record = json.loads(folder.record.read_text(encoding="utf-8"))
    assert record["tasks"] == ["A", "B", "C"]
    assert [p["budget"] for p in record["plans"]] == [1, 2, 1, 2]
    assert record["held_out"] is True
    assert (folder.path / "figures" / "plan_scores.svg").is_file()
    assert (out / "results.parquet").is_file()  # OUT is the study's folder


def test_a_rerun_computes_no_unit(planned):
    out, first = planned
    again = run_plan(plan_config(out), dataset=SOURCE, registry=FakeRegistry())
    assert again.record["units"]["computed"] == 0
    assert again.table.equals(first.table)


def test_greedy_needs_every_size_up_to_the_budget_exhaustive_only_the_budget():
    question = PlanQuestion("r2", 1, (1, 3), search="exhaustive")
    assert subset_sizes(question, 6) == [1, 3]
    assert subset_sizes(PlanQuestion("r2", 1, (3,), search="greedy"), 6) == [1, 2, 3]
    # auto: C(6, 1) = 6 subsets enumerated, C(6, 4) = 15 > 10 grown greedily
    assert subset_sizes(PlanQuestion("r2", 1, (1, 4), max_exhaustive=10), 6) == [1, 2, 3, 4]
    assert subset_sizes(PlanQuestion("r2", 1, (4,), max_exhaustive=15), 6) == [4]
