"""The choice of a candidate without the held-out task, on a hand-made results table of
three tasks (A, B, C) and two candidates, whose inner and outer scores are set by hand."""

from __future__ import annotations

import itertools
import typing

import numpy as np
import pandas as pd
import pytest

from exogen.analysis.choice import (
    RULES,
    chosen_by,
    chosen_summary,
    paired_median_difference,
    training_domain_choice,
)
from exogen.config.choice import ChoiceRule
from exogen.config.parts import StatisticsConfig
from exogen.results import RESULT_COLUMNS

TASKS = ("A", "B", "C")


def skill(candidate: str, train: tuple[str, ...], test: str) -> float:
    """The skill a candidate's model has, trained on ``train``, on the unseen ``test``:
    ``steady`` scores 0.2 everywhere; ``lucky`` 0.1 on inner sets (one task) but 0.9 on
    the held-out task after training on two, so an honest choice never picks it."""
    if candidate == "steady":
        return 0.2
    return 0.9 if len(train) == 2 else 0.1


def table(values=skill, folds: int = 2) -> pd.DataFrame:
    rows = []
    for candidate, size in itertools.product(("steady", "lucky"), (1, 2)):
        for train in itertools.combinations(TASKS, size):
            for test in TASKS:
                seen = test in train
                for fold in range(folds):
                    value = 0.5 if seen else values(candidate, train, test)
                    name = "+".join(train)
                    where = (1, candidate, "1", name, name, fold, test, 0, 5, "direct")
                    rows.append((*where, "all", "skill_vs_same_step", value))
    return pd.DataFrame(rows, columns=list(RESULT_COLUMNS))


def test_the_candidate_with_the_best_inner_score_is_chosen_and_scored_once():
    choice = training_domain_choice(table())
    assert set(choice["chosen_by"]) == {chosen_by("median")}
    chosen = choice[choice["chosen"]]
    assert sorted(chosen["held_out"]) == ["A", "B", "C"]
    assert set(chosen["candidate"]) == {"steady"}  # inner 0.2 against lucky's 0.1
    assert np.allclose(chosen["score"], 0.2)
    lucky = choice[choice["candidate"] == "lucky"]
    assert np.allclose(lucky["inner_score"], 0.1) and np.allclose(lucky["score"], 0.9)
    assert set(choice["inner_tasks"]) == {2}  # the two training tasks of each held-out task


def test_changing_everything_of_the_held_out_task_leaves_its_choice_unchanged():
    def rigged(candidate, train, test):
        # lucky made far better wherever task C is involved: scored on C, or trained on it
        involved = test == "C" or "C" in train
        return 5.0 if candidate == "lucky" and involved else skill(candidate, train, test)

    before = training_domain_choice(table())
    after = training_domain_choice(table(rigged))
    for frame in (before, after):
        assert frame.loc[frame["chosen"] & (frame["held_out"] == "C"), "candidate"].item() == (
            "steady"
        )
    # the held-out task's own outer score does change: it is measured, not chosen on
    lucky_c = after[(after["candidate"] == "lucky") & (after["held_out"] == "C")]
    assert lucky_c["score"].item() == 5.0


def test_a_candidate_without_every_inner_cell_cannot_be_chosen():
    partial = table()
    missing = (partial["algorithm"] == "steady") & (partial["train_tasks"] == "A")
    choice = training_domain_choice(partial[~missing])
    row = choice[(choice["candidate"] == "steady") & (choice["held_out"] == "C")]
    assert np.isnan(row["inner_score"].item()) and row["inner_tasks"].item() == 1
    assert choice.loc[choice["chosen"] & (choice["held_out"] == "C"), "candidate"].item() == (
        "lucky"
    )


def test_the_summary_compares_the_choice_with_a_baseline_on_the_same_cells():
    summary = chosen_summary(training_domain_choice(table()), baseline="lucky")
    (row,) = summary.to_dict(orient="records")
    assert row["cells"] == 3 and row["chosen_median"] == pytest.approx(0.2)
    assert row["baseline_median"] == pytest.approx(0.9)
    assert row["difference_median"] == pytest.approx(-0.7)
    assert row["better_share"] == 0.0
    assert row["chosen_counts"] == "steady 3"


FIVE = ("A", "B", "C", "D", "E")


def one_bad_cell(candidate: str, train: tuple[str, ...], test: str) -> float:
    """Five tasks. ``robust`` scores 0.3 on every unseen task but -40 on task E (a task
    whose states barely move, where constant velocity's error is tiny); ``timid`` scores
    0.05 everywhere. The four inner cells of a held-out task other than E hold one -40
    and three 0.3: the mean (-9.775) prefers ``timid``, the median and the trimmed mean
    (0.3: the -40 and one 0.3 trimmed) ``robust``."""
    if candidate == "timid":
        return 0.05
    return -40.0 if test == "E" else 0.3


def five_task_table(values) -> pd.DataFrame:
    rows = []
    for candidate, size in itertools.product(("robust", "timid"), (3, 4)):
        for train in itertools.combinations(FIVE, size):
            for test in (t for t in FIVE if t not in train):
                name = "+".join(train)
                where = (1, candidate, "1", name, name, 0, test, 0, 5, "direct")
                rows.append((*where, "all", "skill_vs_same_step", values(candidate, train, test)))
    return pd.DataFrame(rows, columns=list(RESULT_COLUMNS))


@pytest.mark.parametrize(
    ("rule", "expected"), [("mean", "timid"), ("median", "robust"), ("trimmed_mean", "robust")]
)
def test_one_catastrophic_inner_cell_decides_the_mean_but_not_the_median(rule, expected):
    choice = training_domain_choice(five_task_table(one_bad_cell), rule=rule)
    held_out_a = choice[choice["held_out"] == "A"]
    inner = held_out_a.set_index("candidate")["inner_score"]
    by_hand = {"mean": (3 * 0.3 - 40) / 4, "median": 0.3, "trimmed_mean": 0.3}[rule]
    assert inner["robust"] == pytest.approx(by_hand)
    assert held_out_a.loc[held_out_a["chosen"], "candidate"].item() == expected
    assert set(choice["chosen_by"]) == {chosen_by(rule)}


def test_every_rule_the_config_offers_is_implemented():
    assert set(RULES) == set(typing.get_args(ChoiceRule))


def test_the_interval_of_a_choice_equal_to_the_baseline_on_most_cells_is_not_degenerate():
    # 18 cells in 3 participants; the choice equals the baseline on 15 of them and beats
    # it by 0.1 on 3: the per-cell differences are mostly exactly 0
    rng = np.random.default_rng(1)
    base = rng.normal(0.1, 0.05, 18)
    chosen = base.copy()
    chosen[[2, 8, 14]] += 0.1
    index = pd.MultiIndex.from_product([[1, 2, 3], list("HVLREP")[:6]])
    paired = pd.DataFrame({"chosen": chosen, "base": base}, index=index)
    statistics = StatisticsConfig(bootstrap=500)
    estimate, low, high = paired_median_difference(paired, statistics)
    assert estimate == pytest.approx(np.median(chosen) - np.median(base))
    assert low < high  # the median of the differences would give [0, 0]
    assert np.median(chosen - base) == 0.0
    identical = paired.assign(chosen=paired["base"])
    assert paired_median_difference(identical, statistics) == (0.0, 0.0, 0.0)
