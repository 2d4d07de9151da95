"""On the real PeARL recordings: ridge trained on five tasks, scored on the sixth.

The issue's study at reduced size (participant 1, horizons 5 and 20, history 2, every
sample, leave-one-task-out training, skill against both references): ``summary.json``'s
``unseen_task_skill`` for ridge equals the median over the unseen cells computed here
from ``results.parquet`` with pandas alone, and the report's first finding quotes it.
About 20 s of CPU.
"""

from __future__ import annotations

import json

import pytest

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from exogen.report import build_report
from exogen.results import read_results


@pytest.fixture(scope="module")
def study(pearl, tmp_path_factory):
    out = tmp_path_factory.mktemp("pearl-loto")
    raw = {
        "participants": [1],
        "selection": {"kind": "all"},
        "history": 2,
        "horizons": [5, 20],
        "algorithms": ["ridge"],
        "references": ["zero_delta", "same_step"],
        "training": {"kind": "leave_one_task_out"},
        "n_jobs": 1,
        "out": str(out / "study"),
        "unit_store": str(out / "store"),
    }
    run_study(build_config(raw), build_run_options(raw), dataset=pearl)
    return out / "study"


def test_the_summary_and_the_first_finding_are_the_median_of_the_unseen_cells(study):
    results = read_results(study / "results.parquet")
    rows = results[(results["metric"] == "skill_vs_same_step") & (results["output"] == "all")]
    pairs = zip(rows["test_task"], rows["train_tasks"], strict=True)
    rows = rows[[test not in train.split("+") for test, train in pairs]]
    cells = rows.groupby(["participant", "train_tasks", "test_task", "horizon"])["value"].mean()
    summary = json.loads((study / "summary.json").read_text())
    ridge = {
        r["horizon"]: r
        for r in summary["unseen_task_skill"]
        if r["algorithm"] == "ridge" and r["reference"] == "same_step"
    }
    assert sorted(ridge) == [5, 20]
    for horizon, record in ridge.items():
        own = cells.xs(horizon, level="horizon")
        assert record["training"] == "5 tasks" and record["cells"] == len(own) == 6
        assert record["median"] == pytest.approx(own.median(), abs=1e-12)
        assert record["positive_share"] == pytest.approx((own > 0).mean())
    report = (build_report(study).parent / "report.md").read_text("utf-8")
    findings = report[report.index("## What this study found") :].splitlines()
    first = next(line for line in findings if line.startswith("- "))
    assert first.startswith("- Trained on 5 tasks, Ridge")
    for record in ridge.values():
        assert f"{record['median']:+.2f}" in first
    assert "most generalizable task to train on" not in report
