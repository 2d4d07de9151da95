"""The task-subset planner on hand-made tables whose best subsets follow by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.planner import (
    best_subset,
    model_objectives,
    plan_table,
    search_used,
)
from exogen.config.planning import PlanQuestion
from exogen.errors import DataError
from tests.analysis.planner_tables import COVERS, TASKS, coverage_score, subsets_table

QUESTION = PlanQuestion(metric="r2", horizon=1, budgets=(1, 2, 3), bootstrap=200)


def rows(table: pd.DataFrame, **where: object) -> pd.DataFrame:
    mask = np.ones(len(table), dtype=bool)
    for column, value in where.items():
        mask &= table[column] == value
    return table[mask]


def test_objectives_are_the_mean_and_the_worst_unrecorded_task_by_hand():
    table = subsets_table(coverage_score(COVERS), participants=(1,), sizes=(1,))
    objectives = model_objectives(table, "r2", 1).set_index(["train_tasks", "fold"])
    # A recorded: B and C covered (90), D not (10); fold 0 offset -1
    assert objectives.loc[("A", 0), "mean"] == pytest.approx((89 + 89 + 9) / 3)
    assert objectives.loc[("A", 0), "worst"] == pytest.approx(9)
    assert objectives.loc[("C", 2), "mean"] == pytest.approx(11)
    assert objectives.loc[("A", 0), "tasks"] == 3


def test_the_planner_picks_the_covering_tasks_and_the_score_rises_with_k():
    table = plan_table(subsets_table(coverage_score(COVERS)), TASKS, QUESTION)
    pooled = rows(table, scope="pooled", objective="mean").set_index("budget")
    assert pooled.loc[1, "chosen"] == "A"
    assert pooled.loc[2, "chosen"] == "A+B"
    # by hand: A leaves B, C covered and D not; A+B leaves C and D, both covered
    assert pooled.loc[1, "score"] == pytest.approx((90 + 90 + 10) / 3)
    assert pooled.loc[2, "score"] == pytest.approx(90)
    assert pooled.loc[1, "score"] < pooled.loc[2, "score"] <= pooled.loc[3, "score"]
    worst = rows(table, scope="pooled", objective="worst").set_index("budget")
    assert worst.loc[1, "score"] == pytest.approx(10)  # D is never covered by one task
    assert worst.loc[2, "chosen"] == "A+B"
    assert worst.loc[2, "score"] == pytest.approx(90)


def test_every_participant_and_every_held_out_one_gets_the_covering_choice():
    table = plan_table(subsets_table(coverage_score(COVERS)), TASKS, QUESTION)
    for scope in ("participant", "held_out"):
        chosen = rows(table, scope=scope, objective="mean", budget=2)
        assert list(chosen["participant"]) == [1, 2, 3]
        assert set(chosen["chosen"]) == {"A+B"}
    held = rows(table, scope="held_out", objective="mean", budget=1)
    assert list(held["chosen_on"]) == ["participants 2+3", "participants 1+3", "participants 1+2"]
    assert held["oracle"].to_numpy() == pytest.approx(held["score"].to_numpy())
    summary = rows(table, scope="held_out_pooled", objective="mean", budget=1).iloc[0]
    assert summary["chosen"] == "A"
    assert summary["models"] == 9  # 3 held-out participants x 3 folds


def test_intervals_hold_the_score_and_come_from_the_fold_spread():
    table = plan_table(subsets_table(coverage_score(COVERS)), TASKS, QUESTION)
    pooled = rows(table, scope="pooled", objective="mean", budget=2).iloc[0]
    # the fold offsets -1, 0, 1: the mean of 9 models lies within [89, 91]
    assert 89 <= pooled["low"] < pooled["score"] < pooled["high"] <= 91
    again = plan_table(subsets_table(coverage_score(COVERS)), TASKS, QUESTION)
    pd.testing.assert_frame_equal(table, again)  # seeded


def test_held_out_choice_ignores_the_held_out_participant():
    """Participant 3's scores turned upside down (C covers everything for them) move
    participant 3's own choice, never the choice made for them while held out."""
    upside_down = {"A": set(), "B": set(), "C": {"A", "B", "D"}, "D": set()}
    usual, theirs = coverage_score(COVERS), coverage_score(upside_down)

    def mixed(participant, subset, test, fold):
        return (theirs if participant == 3 else usual)(participant, subset, test, fold)

    before = plan_table(subsets_table(usual), TASKS, QUESTION)
    after = plan_table(subsets_table(mixed), TASKS, QUESTION)
    key = {"scope": "held_out", "participant": 3, "objective": "mean"}
    assert list(rows(after, **key)["chosen"]) == list(rows(before, **key)["chosen"])
    assert (
        rows(after, **key, budget=1)["score"].iloc[0]
        != rows(before, **key, budget=1)["score"].iloc[0]
    )
    own = {"scope": "participant", "participant": 3, "objective": "mean", "budget": 1}
    assert rows(after, **own)["chosen"].iloc[0] == "C"
    assert (
        rows(after, **key, budget=1)["oracle"].iloc[0]
        > rows(after, **key, budget=1)["score"].iloc[0]
    )


def test_exhaustive_and_greedy_agree_when_growing_is_optimal():
    table = subsets_table(coverage_score(COVERS))
    chosen = {
        search: plan_table(
            table, TASKS, PlanQuestion("r2", 1, (1, 2, 3), search=search, bootstrap=50)
        ).set_index(["objective", "budget", "scope", "participant"])["chosen"]
        for search in ("exhaustive", "greedy")
    }
    pd.testing.assert_series_equal(chosen["exhaustive"], chosen["greedy"])


def test_auto_enumerates_up_to_the_threshold():
    assert search_used("auto", 6, 3, 20) == "exhaustive"
    assert search_used("auto", 6, 3, 19) == "greedy"
    assert search_used("greedy", 6, 1, 1000) == "greedy"


def test_greedy_differs_from_exhaustive_on_a_non_additive_score():
    """Scores given per subset: A is the best single task, but B+C the best pair."""
    values = {("A",): 5, ("B",): 4, ("C",): 3, ("A", "B"): 6, ("A", "C"): 6, ("B", "C"): 9}
    tasks = ("A", "B", "C")
    assert best_subset(lambda s: values[s], tasks, 2, "exhaustive") == ("B", "C")
    assert best_subset(lambda s: values[s], tasks, 2, "greedy") == ("A", "B")


def test_a_missing_subset_a_short_model_and_a_single_task_table_are_data_errors():
    table = subsets_table(coverage_score(COVERS), sizes=(1,))
    with pytest.raises(DataError, match="no scores of training set 'A\\+B'"):
        plan_table(table, TASKS, PlanQuestion("r2", 1, (2,), bootstrap=10))
    short = table.drop(table.index[(table["train_tasks"] == "B") & (table["test_task"] == "C")])
    with pytest.raises(DataError, match="training set B, fold 0: scored on 2 unrecorded"):
        model_objectives(short, "r2", 1)
    with pytest.raises(DataError, match="train_tasks"):
        model_objectives(table.drop(columns="train_tasks"), "r2", 1)
    with pytest.raises(DataError, match="skill_vs_same_step"):
        model_objectives(table, "skill_vs_same_step", 1)


def test_a_missing_score_is_a_data_error_naming_the_model():
    table = subsets_table(coverage_score(COVERS), sizes=(1,))
    cell = (table["train_tasks"] == "C") & (table["test_task"] == "D") & (table["fold"] == 2)
    table.loc[cell & (table["participant"] == 2), "value"] = float("nan")
    with pytest.raises(DataError, match="participant 2, knn, training set C, fold 2, test task D"):
        model_objectives(table, "r2", 1)


def test_one_participant_has_no_held_out_rows():
    table = plan_table(subsets_table(coverage_score(COVERS), participants=(2,)), TASKS, QUESTION)
    assert set(table["scope"]) == {"pooled", "participant"}
