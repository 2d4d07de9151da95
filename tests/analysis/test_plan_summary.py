"""The plan's record and conclusion, on a hand-made table whose answers follow by hand."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from exogen.analysis.plan_summary import _optimism, plan_conclusion, plan_curves, plan_record
from exogen.analysis.planner import plan_table
from exogen.config.planning import PlanQuestion
from tests.analysis.planner_tables import COVERS, TASKS, coverage_score, subsets_table

QUESTION = PlanQuestion(metric="r2", horizon=1, budgets=(1, 2, 3), bootstrap=100)


def covering_plan(**kwargs):
    return plan_table(subsets_table(coverage_score(COVERS), **kwargs), TASKS, QUESTION)


def test_the_record_names_the_choice_its_interval_and_the_held_out_scores():
    record = plan_record(covering_plan(), QUESTION, list(TASKS))
    json.dumps(record, allow_nan=False)  # plain JSON: no NaN
    first = record["plans"][0]
    assert (first["algorithm"], first["objective"], first["budget"]) == ("knn", "mean", 1)
    assert first["chosen"] == ["A"]
    assert first["search"] == "exhaustive"
    assert first["expected_score"] == pytest.approx(190 / 3)
    low, high = first["interval"]
    assert low < first["expected_score"] < high
    held = first["held_out"]
    assert [p["participant"] for p in held["participants"]] == [1, 2, 3]
    assert all(p["chosen"] == ["A"] for p in held["participants"])
    assert held["score"] == pytest.approx(190 / 3)
    assert [p["participant"] for p in first["per_participant"]] == [1, 2, 3]
    assert len(record["plans"]) == 2 * 3  # objectives x budgets


def test_curves_hold_both_scopes_per_budget():
    curves = plan_curves(covering_plan())
    assert set(curves["scope"]) == {"pooled", "held_out_pooled"}
    assert len(curves) == 2 * 3


def test_the_conclusion_is_computed_from_the_table():
    sentences = plan_conclusion(covering_plan(), "r2")
    assert sentences[0].startswith(
        "Recording 1 task(s), the best held-out plan is knn trained on A"
    )
    assert "63.3%" in sentences[0]
    assert [s.split(",")[0] for s in sentences[:3]] == [f"Recording {k} task(s)" for k in (1, 2, 3)]
    assert "rises for 1 of 1 algorithms (knn)" in sentences[3]
    # every participant scores alike: choosing without one costs nothing
    assert "by 0.0 points" in sentences[4]
    assert "in 9 of 9" in sentences[5]
    assert not any("constant velocity" in s or "optimistic by" in s for s in sentences)


def skill_plan(score_of):
    """A plan of the skill metric whose every fold model scores ``score_of(fold)`` on each
    unrecorded task: the held-out mean is the mean over the folds."""
    question = PlanQuestion("skill_vs_same_step", 1, (1, 2), bootstrap=200)
    table = subsets_table(
        lambda participant, subset, test, fold: score_of(fold),
        metric="skill_vs_same_step",
        sizes=(1, 2),
    )
    return plan_table(table, TASKS, question)


@pytest.mark.parametrize(
    ("score_of", "verdict"),
    [
        (lambda fold: 0.2 + 0.01 * fold, "It beats constant velocity there (interval above 0)."),
        (
            lambda fold: -0.2 - 0.01 * fold,
            "It loses to constant velocity there (interval below 0).",
        ),
        (lambda fold: (-1.0) ** fold * 0.3, "is not settled (interval includes 0)"),
    ],
    ids=["above", "below", "across"],
)
def test_a_skill_plan_says_whether_it_beats_constant_velocity(score_of, verdict):
    sentences = plan_conclusion(skill_plan(score_of), "skill_vs_same_step")
    assert all(verdict in sentence for sentence in sentences[:2])


def test_naming_the_best_of_several_algorithms_states_its_optimism():
    both = pd.concat(
        [
            subsets_table(coverage_score(COVERS)),
            subsets_table(coverage_score(COVERS), algorithm="ridge"),
        ]
    )
    sentences = plan_conclusion(plan_table(both, TASKS, QUESTION), "r2")
    assert "the best of 2: its score is optimistic by that choice" in sentences[3]


@pytest.mark.parametrize(
    ("pooled", "held_out", "expected"),
    [
        ([30.0, 10.0], [20.0, 0.0], "exceeds the held-out one by 10.0 points"),
        ([10.0, 0.0], [14.0, 2.0], "falls short of the held-out one by 3.0 points"),
    ],
)
def test_the_optimism_sentence_names_the_direction_of_the_gap(pooled, held_out, expected):
    """Gaps by hand: (30 - 20 + 10 - 0) / 2 = 10; (10 - 14 + 0 - 2) / 2 = -3."""
    curves = pd.DataFrame(
        {
            "algorithm": ["knn"] * 4,
            "budget": [1, 2, 1, 2],
            "scope": ["pooled", "pooled", "held_out_pooled", "held_out_pooled"],
            "score": pooled + held_out,
        }
    )
    assert expected in _optimism(curves, "{:.1f} points")


def test_differing_held_out_choices_are_named_as_such():
    """For participant 3 alone C covers every other task. By hand, at k = 1 (mean over the
    three unrecorded tasks): usually A 63.3, B 36.7, C and D 10; for participant 3 C 90,
    the others 10. Without participant 1 (or 2): A (63.3 + 10) / 2 = 36.7 < C (10 + 90)
    / 2 = 50, so C; without participant 3: A."""
    upside_down = {"A": set(), "B": set(), "C": {"A", "B", "D"}, "D": set()}
    usual, theirs = coverage_score(COVERS), coverage_score(upside_down)

    def mixed(participant, subset, test, fold):
        return (theirs if participant == 3 else usual)(participant, subset, test, fold)

    table = plan_table(subsets_table(mixed), TASKS, QUESTION)
    mean = table[(table["objective"] == "mean") & (table["budget"] == 1)]
    assert list(mean[mean["scope"] == "held_out"]["chosen"]) == ["C", "C", "A"]
    assert mean[mean["scope"] == "held_out_pooled"]["chosen"].iloc[0] == "C | A"
    first = plan_conclusion(table, "r2")[0]
    assert "the subsets chosen without each held-out participant (C | A)" in first


def test_one_participant_concludes_that_there_is_no_held_out_evaluation():
    sentences = plan_conclusion(covering_plan(participants=(1,)), "r2")
    assert len(sentences) == 1
    assert "no held-out evaluation" in sentences[0]
    record = plan_record(covering_plan(participants=(1,)), QUESTION, list(TASKS))
    assert "held_out" not in record["plans"][0]
    assert not any(math.isnan(v) for v in record["plans"][0]["interval"] if v is not None)
