"""A report of a study that pools tasks: the pooled set ``V+LR`` is named as a training
set, never shown as a task, and the one-task analyses keep the one-task numbers.

The pooled rows score 99% R^2 everywhere: were the set a node of the graphs or a row of
the transfer matrices, it would be the most generalizable "task" to train on.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from exogen.analysis.scores import headline_scores, task_generalizability, task_ranking
from exogen.report import build_report
from exogen.report.contents import SECTIONS
from exogen.report.sections import unseen
from tests.analysis.synthetic_study import PARTICIPANTS, TASKS, results_table, write_study

ALGORITHMS = ("knn", "svr")
POOLED = "V+LR"


def pooled_rows() -> pd.DataFrame:
    """Models of every participant trained on V+LR: 99% R^2 on every task, skill against
    constant velocity 0.6 on the tasks of the set and -0.2 + 0.1 p on the others."""
    records = []
    for algorithm in ALGORITHMS:
        for p in PARTICIPANTS:
            for fold in range(5):
                key = {"participant": p, "algorithm": algorithm, "home_task": POOLED}
                key |= {"train_tasks": POOLED, "train_participants": str(p), "fold": fold}
                records.append(
                    key
                    | {"test_task": POOLED, "output": "all", "metric": "fit_seconds"}
                    | {"value": 0.01}
                )
                for test in TASKS:
                    skill = 0.6 if test in ("V", "LR") else -0.2 + 0.1 * p
                    cell = key | {"test_task": test, "output": "all"}
                    records.append(cell | {"metric": "r2", "value": 99.0})
                    records.append(cell | {"metric": "skill_vs_same_step", "value": skill})
    return pd.DataFrame.from_records(records)


def one_task() -> pd.DataFrame:
    base = results_table(ALGORITHMS)
    return base.assign(train_tasks=base["home_task"], train_participants=base["participant"])


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    table = pd.concat([one_task(), pooled_rows()], ignore_index=True)
    table["train_participants"] = table["train_participants"].astype(str)
    study = write_study(tmp_path_factory.mktemp("pooled"), table)
    return build_report(study).parent


def test_the_unseen_section_opens_the_findings():
    assert SECTIONS[0].build is unseen.build


def test_no_pooled_set_is_a_task_of_the_one_task_analyses(report: Path):
    ranking = pd.read_csv(report / "tables" / "task_ranking.csv")
    assert set(ranking["task"]) == set(TASKS)
    threshold = pd.read_csv(report / "tables" / "threshold_G.csv")
    assert POOLED not in threshold.columns
    text = (report / "report.md").read_text("utf-8")
    assert f"task to train on is {POOLED}" not in text
    assert f"Tasks: {', '.join(TASKS)}." in text


def test_the_one_task_numbers_are_those_of_the_one_task_table_alone():
    mixed = pd.concat([one_task(), pooled_rows()], ignore_index=True)
    mixed["train_participants"] = mixed["train_participants"].astype(str)
    alone = results_table(ALGORITHMS)
    pd.testing.assert_frame_equal(headline_scores(mixed), headline_scores(alone))
    pd.testing.assert_frame_equal(
        task_ranking(task_generalizability(mixed)),
        task_ranking(task_generalizability(alone)),
    )


def test_the_first_finding_names_the_training_set_and_its_unseen_cells(report: Path):
    text = (report / "report.md").read_text("utf-8")
    findings = text[text.index("## What this study found") : text.index("# The paper's")]
    first = next(line for line in findings.splitlines() if line.startswith("- "))
    # the 4 unseen tasks H, RL, E, P of 3 participants: -0.1, 0.0, 0.1 each; median 0.0
    assert first.startswith("- Trained on 2 tasks, no learned model beats constant velocity")
    assert "models trained on one task; on 2 tasks (training sets, not tasks)" in findings
    table = pd.read_csv(report / "tables" / "unseen_task_skill.csv")
    pooled = table[table["training"] == "2 tasks"]
    assert set(pooled["cells"]) == {4 * len(PARTICIPANTS)}
    assert pooled["median"].tolist() == pytest.approx([0.0, 0.0])
