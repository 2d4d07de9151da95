"""The report's few-shot section: present with a few-shot study, absent without one, and
its counts follow the results table."""

from __future__ import annotations

import pandas as pd
import pytest

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from exogen.parquet import read_parquet
from exogen.report import build_report

SYNTHETIC = {"participants": 1, "blocks": 4, "seed": 0}
HEADING = "How much of the new task? Few-shot curves"


def _study(folder, training: dict | None):
    raw = {
        "dataset": {"name": "synthetic", "params": SYNTHETIC},
        "tasks": ["H", "V", "E"],
        "selection": {"kind": "subsample", "n": 200},
        "algorithms": ["knn"],
        "n_folds": 2,
        "n_jobs": 1,
        "out": folder,
        **({"training": training} if training else {}),
    }
    run_study(build_config(raw), build_run_options(raw))
    build_report(folder)
    return (folder / "report" / "report.md").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def few_shot(tmp_path_factory):
    folder = tmp_path_factory.mktemp("few") / "study"
    training = {"kind": "few_shot", "shots": [0, 20, 60], "target": 40.0, "adapt": []}
    return folder, _study(folder, training)


def test_a_few_shot_study_has_the_section_with_a_row_per_task_pair(few_shot):
    folder, markdown = few_shot
    assert f"## {HEADING}" in markdown
    reach = pd.read_csv(folder / "report" / "tables" / "shots_to_reach.csv")
    assert len(reach) == 3 * 2  # 3 home tasks x 2 other tasks, one participant, knn
    results = read_parquet(folder / "results.parquet")
    r2 = results[(results["metric"] == "r2") & (results["output"] == "all")]
    transfer = r2[r2["test_task"] != r2["home_task"]]
    means = transfer.groupby(["home_task", "test_task", "shots"])["value"].mean()
    for row in reach.itertuples():
        reached = [n for n in (0, 20, 60) if means[row.home_task, row.test_task, n] >= 40.0]
        if reached:
            assert row.shots == min(reached)
        else:
            assert pd.isna(row.shots)
    assert f"{int(reach['reached'].sum())} of 6 task pairs reach the target" in markdown


def test_a_study_without_shots_has_no_few_shot_section(tmp_path):
    assert HEADING not in _study(tmp_path / "plain", None)
