"""Forecast skill: a results table whose cell skills are constructed, so that every mean,
median and share of ``skill_table`` is computed by hand here, and a conclusion that
follows the numbers when they are doctored."""

from __future__ import annotations

import statistics

import pandas as pd
import pytest

from exogen.analysis.forecast import (
    SKILL_TABLE_COLUMNS,
    forecast_conclusion,
    skill_cells,
    skill_table,
)
from tests.analysis.forecast_skills import (
    FOLD_OFFSETS,
    LEVELS,
    PARTICIPANTS,
    TASKS,
    cell_skill,
    skill_results,
)


def hand_row(key: tuple[str, str, int, str]) -> dict[str, float]:
    """What ``skill_table`` must say for one key, from the constructed cells."""
    within = [cell_skill(key, p, t, t) for p in PARTICIPANTS for t in TASKS]
    cross = [
        cell_skill(key, p, home, test)
        for p in PARTICIPANTS
        for home in TASKS
        for test in TASKS
        if home != test
    ]
    return {
        "within_mean": statistics.mean(within),
        "within_median": statistics.median(within),
        "within_cells": len(within),
        "cross_mean": statistics.mean(cross),
        "cross_median": statistics.median(cross),
        "cross_positive_share": sum(v > 0 for v in cross) / len(cross),
        "cross_cells": len(cross),
    }


def row_of(table: pd.DataFrame, key: tuple[object, ...]) -> pd.Series:
    """The one row of ``skill_table`` with that (algorithm, prediction, horizon, reference)."""
    indexed = table.set_index(["algorithm", "prediction", "horizon", "reference"])
    assert indexed.index.is_unique
    return indexed.loc[key]


@pytest.fixture(scope="module")
def table() -> pd.DataFrame:
    return skill_table(skill_results())


def test_skill_cells_are_fold_means_of_the_all_rows():
    cells = skill_cells(skill_results(), "same_step")
    # same_step skill: 4 direct learned + 1 rollout + zero_delta's 2 horizons = 7 keys
    assert len(cells) == 7 * len(PARTICIPANTS) * len(TASKS) ** 2
    assert (cells["folds"] == len(FOLD_OFFSETS)).all()
    one = cells[
        (cells["algorithm"] == "ridge")
        & (cells["horizon"] == 1)
        & (cells["participant"] == 3)
        & (cells["home_task"] == "LR")
        & (cells["test_task"] == "H")
    ]
    assert one["value"].item() == pytest.approx(0.12 + 0.03 - 0.2)


def test_skill_table_equals_the_hand_computation(table):
    assert list(table.columns) == SKILL_TABLE_COLUMNS
    assert len(table) == len(LEVELS)
    for key, expected in ((k, hand_row(k)) for k in LEVELS):
        row = row_of(table, key)
        for column, value in expected.items():
            assert row[column] == pytest.approx(value, abs=1e-12), (key, column)


def test_counts_medians_and_shares_by_hand(table):
    knn_h1 = row_of(table, ("knn", "direct", 1, "same_step"))
    # 3 participants x 6 pairs; pair offsets -2,-1,-1,+1,+1,+2 tenths cancel in the mean
    assert knn_h1["cross_cells"] == 18 and knn_h1["within_cells"] == 9
    assert knn_h1["cross_mean"] == pytest.approx(0.05 + 0.02)
    # 9th and 10th of 18: the largest negative (-0.05 + 0.03) and smallest positive (0.16)
    assert knn_h1["cross_median"] == pytest.approx((-0.02 + 0.16) / 2)
    assert knn_h1["cross_positive_share"] == pytest.approx(9 / 18)
    assert row_of(table, ("ridge", "direct", 1, "same_step"))[
        "cross_positive_share"
    ] == pytest.approx(15 / 18)
    knn_h5 = row_of(table, ("knn", "direct", 5, "same_step"))
    assert knn_h5["cross_mean"] < -500 < 0 < knn_h5["cross_median"]  # the outlier's effect
    assert knn_h5["cross_positive_share"] == pytest.approx(17 / 18)


def test_rows_follow_the_algorithm_order_and_an_empty_table_keeps_the_columns(table):
    assert list(pd.unique(table["algorithm"])) == ["knn", "ridge", "same_step", "zero_delta"]
    knn = table[table["algorithm"] == "knn"]
    assert list(knn["prediction"]) == ["direct"] * 4 + ["rollout"]
    assert list(knn["horizon"])[:4] == [1, 1, 5, 5]
    assert list(knn["reference"])[:2] == ["same_step", "zero_delta"]
    without = skill_results().query("metric == 'r2'")
    empty = skill_table(without)
    assert empty.empty and list(empty.columns) == SKILL_TABLE_COLUMNS
    assert forecast_conclusion(empty) == []


def sentence(sentences: list[str], start: str, contains: str = "") -> str:
    """The one sentence that starts with ``start`` and contains ``contains``."""
    found = [s for s in sentences if s.startswith(start) and contains in s]
    assert len(found) == 1, (start, sentences)
    return found[0]


def test_conclusion_names_the_best_learned_algorithm_and_the_majorities(table):
    text = forecast_conclusion(table)
    h1 = sentence(text, "Horizon 1 (50 ms ahead, direct")
    assert "constant velocity (same_step) the best learned algorithm across tasks is Ridge" in h1
    assert "median cross-task skill +0.14" in h1
    assert "persistence (zero_delta) the best learned algorithm across tasks is Ridge" in h1
    h5 = sentence(text, "Horizon 5 (250 ms ahead, direct")
    assert "(same_step) the best learned algorithm across tasks is KNN" in h5
    assert "above zero on 94% of its 18 cells" in h5
    majority = sentence(text, "A learned model beats constant velocity (same_step)")
    assert "at 2 of the tested horizons (horizons 1, 5, direct prediction)" in majority
    assert "Ridge (83%) at horizon 1, KNN (94%) at horizon 5" in majority
    rollout = sentence(text, "No learned model beats constant velocity (same_step)", "rollout")
    assert (
        "tested horizon (horizon 5, rollout prediction); the highest share is 0% (KNN, horizon 5)"
        in rollout
    )
    references = sentence(text, "Constant velocity against persistence (direct")
    assert "+0.42 at horizon 1, -0.48 at horizon 5" in references
    assert "constant velocity at horizon 1, persistence at horizon 5" in references
    gap = sentence(text, "Within against across tasks (direct prediction, skill against constant")
    assert "horizon 1: +0.62 within, +0.14 across (gap +0.48)" in gap


def doctored(table: pd.DataFrame) -> pd.DataFrame:
    """KNN best at horizon 1 and no learned model above half the cells against same_step."""
    out = table.copy()
    learned = out["algorithm"].isin(["knn", "ridge"])
    same_step = learned & (out["reference"] == "same_step") & (out["prediction"] == "direct")
    knn_h1 = same_step & (out["algorithm"] == "knn") & (out["horizon"] == 1)
    out.loc[knn_h1, "cross_median"] = 0.25
    out.loc[same_step, "cross_positive_share"] = 0.5
    return out


def test_conclusion_flips_with_the_numbers(table):
    text = forecast_conclusion(doctored(table))
    h1 = sentence(text, "Horizon 1 (50 ms ahead, direct")
    assert "(same_step) the best learned algorithm across tasks is KNN" in h1
    assert "median cross-task skill +0.25" in h1
    flipped = sentence(text, "No learned model beats constant velocity (same_step)", "direct")
    assert (
        "at any tested horizon (horizons 1, 5, direct prediction); the highest share is 50%"
        in flipped
    )
    assert not [s for s in text if s.startswith("A learned model beats constant velocity")]


def test_every_sentence_moves_with_the_numbers(table):
    skills = [c for c in SKILL_TABLE_COLUMNS if c.endswith(("_mean", "_median", "_share"))]
    nudged = table.copy()
    nudged[skills] = nudged[skills] - 0.07
    before, after = forecast_conclusion(table), forecast_conclusion(nudged)
    assert len(before) == len(after)
    assert all(a != b for a, b in zip(before, after, strict=True))


def test_without_a_learned_algorithm_the_conclusion_says_so(table):
    references = table[table["algorithm"].isin(["same_step", "zero_delta"])]
    text = forecast_conclusion(references)
    assert text[0] == "The table holds no learned algorithm, only the references."
    assert any(s.startswith("Constant velocity against persistence") for s in text)


def test_one_reference_alone_gives_numbers_for_it_only():
    results = skill_results()
    table = skill_table(results[results["metric"] != "skill_vs_zero_delta"])
    assert set(table["reference"]) == {"same_step"}
    assert len(table) == sum(key[3] == "same_step" for key in LEVELS)
    assert all(pd.api.types.is_float_dtype(table[c]) for c in ("within_mean", "cross_median"))
    row = row_of(table, ("ridge", "direct", 1, "same_step"))
    assert row["cross_median"] == pytest.approx(0.14)
