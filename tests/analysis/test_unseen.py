"""Seen and unseen cells, and the unseen-task headline, on tables whose answer is known.

The constructed table pools tasks (``V+LR``: V and LR seen, H unseen), trains on the
other participants (every cell unseen), on one task (the diagonal seen) and on one task
plus shots; each cell's fold mean is set here, so every median, mean, share and count
below is computed by hand from ``CELLS``, never by the code under test.
"""

from __future__ import annotations

import statistics

import pandas as pd
import pytest

from exogen.analysis.comparison import compare_algorithm_scores
from exogen.analysis.findings import reference_standing_finding
from exogen.analysis.forecast import skill_table
from exogen.analysis.uncertainty import Resampling
from exogen.analysis.unseen import unseen_task_skill
from exogen.analysis.unseen_text import NO_SKILL, unseen_findings, unseen_lines
from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from exogen.results import read_results, training_kind, unseen_rows

PARTICIPANTS = (1, 2, 3)
FOLD_OFFSETS = (-0.03, 0.0, 0.03)  # cancel in a fold mean


def others(p: int) -> str:
    return "+".join(str(q) for q in PARTICIPANTS if q != p)


#: (kind, participant, train_tasks, train_participants, shots, test task) -> ridge's fold-mean
#: skill against same_step; unseen by hand: H for V+LR, every other-participant cell,
#: V and LR for one task H, the shots' destination
CELLS: dict[tuple[str, int, str, str, int, str], float] = {}
for _p, _h in zip(PARTICIPANTS, (-0.3, 0.4, 0.5), strict=True):
    CELLS |= {
        ("2 tasks", _p, "V+LR", str(_p), 0, "V"): 0.9,
        ("2 tasks", _p, "V+LR", str(_p), 0, "LR"): 0.8,
        ("2 tasks", _p, "V+LR", str(_p), 0, "H"): _h,
        ("other participants, 1 task", _p, "H", others(_p), 0, "H"): 0.1 * _p,
        ("other participants, 1 task", _p, "H", others(_p), 0, "V"): -0.1,
        ("other participants, 1 task", _p, "H", others(_p), 0, "LR"): 0.2,
        ("one task", _p, "H", str(_p), 0, "H"): 0.7,
        ("one task", _p, "H", str(_p), 0, "V"): -2.0 + _p,
        ("one task", _p, "H", str(_p), 0, "LR"): -0.5,
        ("one task + 50 shots", _p, "H", str(_p), 50, "V"): 0.05 * _p,
    }
SEEN = {"V", "LR"}  # of V+LR; H of one task H


def is_unseen(key: tuple[str, int, str, str, int, str]) -> bool:
    kind, *_, test = key
    if kind.startswith("other"):
        return True
    if kind == "2 tasks":
        return test not in SEEN
    return not (kind == "one task" and test == "H")


def pooled_table() -> pd.DataFrame:
    """Ridge's skill against same_step (and, 0.5 higher, against zero_delta), and
    same_step's against itself (0: must be left out), over three folds per cell."""
    records = []
    for key, value in CELLS.items():
        _, p, train, people, shots, test = key
        row = {"participant": p, "train_participants": people, "train_tasks": train}
        row |= {"home_task": train, "test_task": test, "shots": shots, "horizon": 5}
        row |= {"prediction": "direct", "output": "all"}
        for fold, offset in enumerate(FOLD_OFFSETS):
            at = row | {"fold": fold}
            records += [
                at
                | {"algorithm": "ridge", "metric": "skill_vs_same_step", "value": value + offset},
                at | {"algorithm": "ridge", "metric": "skill_vs_zero_delta", "value": value + 0.5},
                at | {"algorithm": "same_step", "metric": "skill_vs_same_step", "value": 0.0},
            ]
    return pd.DataFrame.from_records(records)


def hand_cells(kind: str) -> list[float]:
    return [v for key, v in CELLS.items() if key[0] == kind and is_unseen(key)]


def test_seen_and_unseen_are_decided_as_by_hand():
    table = pooled_table()
    keys = list(
        zip(
            training_kind(table)["training"],
            table["participant"],
            table["train_tasks"],
            table["train_participants"],
            table["shots"],
            table["test_task"],
            strict=True,
        )
    )
    assert list(unseen_rows(table)) == [is_unseen(key) for key in keys]


def test_a_one_task_table_without_training_columns_is_unseen_off_the_diagonal():
    old = pd.DataFrame(
        {
            "participant": [1, 1, 2],
            "home_task": ["H", "H", "V"],
            "test_task": ["H", "V", "H"],
            "value": [1.0, 2.0, 3.0],
        }
    )
    assert list(unseen_rows(old)) == [False, True, True]
    assert list(training_kind(old)["training"]) == ["one task"] * 3


@pytest.mark.parametrize(
    "kind", ["2 tasks", "other participants, 1 task", "one task", "one task + 50 shots"]
)
def test_unseen_task_skill_is_the_median_mean_share_and_count_of_the_unseen_cells(kind):
    table = unseen_task_skill(pooled_table())
    row = table[(table["training"] == kind) & (table["reference"] == "same_step")]
    assert len(row) == 1
    cells = hand_cells(kind)
    assert row["median"].item() == pytest.approx(statistics.median(cells))
    assert row["mean"].item() == pytest.approx(statistics.mean(cells))
    assert row["positive_share"].item() == pytest.approx(sum(v > 0 for v in cells) / len(cells))
    assert row["cells"].item() == len(cells)
    against_zero_delta = table[(table["training"] == kind) & (table["reference"] == "zero_delta")]
    assert against_zero_delta["median"].item() == pytest.approx(statistics.median(cells) + 0.5)


def test_the_pooled_sets_unseen_cells_are_the_left_out_task_alone():
    table = unseen_task_skill(pooled_table())
    two = table[(table["training"] == "2 tasks") & (table["reference"] == "same_step")].iloc[0]
    assert two["cells"] == 3 and two["median"] == pytest.approx(0.4)
    assert two["n_train_tasks"] == 2 and not two["other_participants"]
    assert not (table["algorithm"] == "same_step").any()  # against itself: left out
    # the skill table's cross-task (unseen) cells of V+LR are H's alone, its seen cells V, LR
    skill = skill_table(pooled_table()[lambda t: t["train_tasks"] == "V+LR"])
    ridge = skill[(skill["algorithm"] == "ridge") & (skill["reference"] == "same_step")].iloc[0]
    assert ridge["cross_cells"] == 3 and ridge["within_cells"] == 6
    assert ridge["cross_median"] == pytest.approx(0.4)
    assert ridge["within_median"] == pytest.approx(statistics.median([0.9, 0.8] * 3))


def test_the_interval_of_the_median_holds_it_and_is_made_of_cell_values():
    table = unseen_task_skill(pooled_table(), Resampling(300, scheme="participants", seed=1))
    for row in table[table["reference"] == "same_step"].itertuples():
        cells = hand_cells(row.training)
        assert row.median_low - 1e-9 <= row.median <= row.median_high + 1e-9
        assert min(cells) - 1e-9 <= row.median_low and row.median_high <= max(cells) + 1e-9


def test_the_first_finding_names_the_training_set_and_the_horizons():
    records = unseen_task_skill(pooled_table()).to_dict(orient="records")
    found = unseen_findings(records)
    assert found[0].startswith(
        "Trained on 2 tasks, Ridge beats constant velocity (same_step) on the task it never "
        "saw at horizon 5 (250 ms) (median skill +0.40"
    )
    assert "above 0 on 67% of its 3 cells" in found[0]
    others_sentence = next(s for s in found if "other participants" in s)
    assert "the participant it never saw" in others_sentence
    one = next(s for s in found if s.startswith("Trained on one task,"))
    # one task H: V cells -1, 0, +1 and LR cells -0.5: median -0.5, no learned model above 0
    assert "no learned model beats constant velocity" in one and "-0.50" in one
    assert any(
        line.startswith("Unseen-task skill vs constant velocity") for line in unseen_lines(records)
    )


def test_without_skill_rows_the_fields_that_add_them_are_named():
    assert unseen_findings([]) == [f"No headline on unseen tasks: {NO_SKILL}."]
    assert "references: [same_step, zero_delta]" in NO_SKILL
    assert "training: {kind: leave_one_task_out}" in NO_SKILL
    assert unseen_task_skill(pooled_table().assign(metric="r2")).empty


def test_a_leave_one_task_out_study_reports_the_median_over_the_left_out_tasks(tmp_path):
    """The summary of a real (synthetic) study against the median computed here from its
    results.parquet with pandas alone: a cell is unseen when its test task is not a member
    of its training set."""
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 2, "blocks": 2}},
        "tasks": ["H", "V", "LR"],
        "selection": {"kind": "all"},
        "history": 2,
        "horizons": [5],
        "algorithms": ["ridge"],
        "references": ["zero_delta", "same_step"],
        "training": {"kind": "leave_one_task_out"},
        "statistics": {"bootstrap": 50},
        "n_jobs": 1,
        "out": tmp_path / "study",
        "unit_store": tmp_path / "store",
    }
    outcome = run_study(build_config(raw), build_run_options(raw))
    results = read_results(tmp_path / "study" / "results.parquet")
    rows = results[(results["metric"] == "skill_vs_same_step") & (results["output"] == "all")]
    left_out = [
        t not in s.split("+") for t, s in zip(rows["test_task"], rows["train_tasks"], strict=True)
    ]
    cells = rows[left_out].groupby(["participant", "train_tasks", "test_task"])["value"].mean()
    (record,) = [
        r
        for r in outcome.summary["unseen_task_skill"]
        if r["algorithm"] == "ridge" and r["reference"] == "same_step"
    ]
    assert record["training"] == "2 tasks" and record["cells"] == len(cells) == 2 * 3
    assert record["median"] == pytest.approx(cells.median(), abs=1e-12)
    assert record["positive_share"] == pytest.approx((cells > 0).mean())
    assert record["median_low"] - 1e-9 <= record["median"] <= record["median_high"] + 1e-9
    markdown = (tmp_path / "study" / "summary.md").read_text("utf-8")
    assert "Unseen-task skill vs constant velocity (same_step), trained on 2 tasks" in markdown


def test_where_constant_velocity_stands_against_the_models_and_the_paper():
    headline = pd.DataFrame(
        {
            "algorithm": ["knn", "ridge", "same_step", "zero_delta"],
            "within_task_r2": [74.0, 94.79, 84.81, -11.07],
            "cross_task_r2": [-2.66, 91.48, 86.14, -0.71],
        }
    )
    scores = headline.rename(columns={"cross_task_r2": "score"}).assign(edges=30, rank=1)
    sentence = reference_standing_finding(headline, compare_algorithm_scores(scores))
    assert sentence == (
        "Constant velocity (same_step), which learns nothing, scores 84.81% R² within the task "
        "and 86.14% across tasks; 1 of 2 learned algorithms score below it across tasks (KNN); "
        "the paper's published scores range from 55.65% to 84.93%."  # MLP and XGBoost
    )
    assert reference_standing_finding(headline.iloc[:2], compare_algorithm_scores(scores)) is None


def record(horizon, median, low, high):
    """An ``unseen_task_skill`` record of ridge on its 18 cells, written by hand."""
    return {
        "algorithm": "ridge",
        "training": "5 tasks",
        "n_train_tasks": 5,
        "other_participants": False,
        "shots": 0,
        "prediction": "direct",
        "reference": "same_step",
        "horizon": horizon,
        "median": median,
        "median_low": low,
        "median_high": high,
        "positive_share": 0.75,
        "cells": 18,
    }


def test_a_median_above_0_whose_interval_reaches_0_is_named_unsettled():
    settled = unseen_findings([record(20, 0.23, 0.16, 0.30)])[0]
    assert "beats constant velocity" in settled and "not settled" not in settled
    both = unseen_findings([record(5, 0.10, -0.004, 0.15), record(20, 0.23, 0.16, 0.30)])[0]
    assert "at horizons 5 and 20 (250 and 1000 ms)" in both
    assert both.endswith("At horizon 5 (250 ms) the interval reaches 0: not settled there.")


def test_one_step_is_named_in_the_singular():
    one = unseen_findings([record(1, -0.5, -0.6, -0.4)])[0]
    assert "at any tested horizon (1 step, direct prediction)" in one
    five = unseen_findings([record(5, -0.5, -0.6, -0.4)])[0]
    assert "(5 steps, direct prediction)" in five
