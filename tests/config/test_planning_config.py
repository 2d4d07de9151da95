"""The plan config: one-line errors naming the field and the valid values."""

from __future__ import annotations

from pathlib import Path

import pytest

from exogen.config.planning import build_plan_config, check_budget
from exogen.errors import ConfigError


def test_defaults_plan_ridge_against_constant_velocity_at_250_ms_on_every_sample():
    config = build_plan_config({})
    assert config.plan.metric == "skill_vs_same_step"
    assert config.horizon == 5
    assert config.study.preset == "forecast"
    assert config.study.selection.kind == "all"
    assert config.study.history == 2
    assert list(config.study.algorithms) == ["ridge"]
    assert (config.study.prediction, config.study.references) == (["direct"], ["same_step"])
    assert config.plan.budget == [1, 2, 3, 4, 5]
    assert config.run.out == Path("runs/plan")
    assert config.question(6).budgets == (1, 2, 3, 4, 5)


def test_a_preset_keeps_its_own_study_and_r2_stays_a_choice():
    config = build_plan_config({"preset": "paper", "plan": {"metric": "r2"}})
    assert (config.plan.metric, config.horizon) == ("r2", 1)
    assert config.study.algorithms is None  # every algorithm, as a paper study
    assert config.study.selection.kind == "averaged_trials"
    # the planner's defaults fill only the fields a config without a preset leaves out
    two = build_plan_config({"algorithms": ["ridge", "knn"], "horizons": [5, 20]})
    assert (list(two.study.algorithms), two.study.horizons) == (["ridge", "knn"], [5, 20])


def test_a_plan_runs_the_models_its_preset_names():
    # paper's averaged trials: at most 5 x 200 training samples, where the exact models fit
    assert build_plan_config({"preset": "paper"}).study.approximations == {}
    full = build_plan_config({"preset": "full"})
    assert full.study.approximations == {"svr": "svr_nystroem", "gpr": "gpr_sparse"}
    only_gpr = build_plan_config({"approximations": {"gpr": "gpr_sparse"}})
    assert only_gpr.study.approximations == {"gpr": "gpr_sparse"}


def test_a_skill_metric_adds_its_reference_and_the_horizon_the_study_horizons():
    config = build_plan_config(
        {"plan": {"metric": "skill_vs_same_step", "horizon": 5}, "selection": {"kind": "all"}}
    )
    assert config.study.references == ["same_step"]
    assert config.study.horizons == [5]
    assert config.question(6).horizon == 5


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"plan": {"metric": "mse"}}, r"field 'metric'.*'r2'.*'skill_vs_same_step'.*'mse'"),
        ({"plan": {"budget": [0, 2]}}, r"field 'budget\.0'.*greater than or equal to 1"),
        (
            {"plan": {"budget": [2, 6]}, "tasks": list("ABCDEF")},
            r"field 'budget': \[6\].*valid: 1 to 5",
        ),
        ({"statistics": {"bootstrap": 0}}, r"field 'statistics.bootstrap'.*greater than or"),
        ({"plan": {"search": "random"}}, r"field 'search'.*'exhaustive', 'greedy' or 'auto'"),
        ({"plan": {"horizon": 5}, "horizons": [1, 10]}, r"field 'horizon': 5 .*valid: 1, 10"),
        ({"plan": [1]}, r"field 'plan' must be a mapping"),
        ({"training": {"kind": "single"}}, r"field 'training': the planner sets"),
        ({"budgets": [1]}, r"field 'budgets' is not a config field"),
        (
            {"plan": {"metric": "skill_vs_same_step"}, "references": []},
            r"field 'metric'.*needs reference 'same_step'",
        ),
    ],
)
def test_bad_values_are_one_line_config_errors(raw, expected):
    with pytest.raises(ConfigError, match=expected) as caught:
        build_plan_config(raw, source="plan.yaml")
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith("plan.yaml")


def test_the_budget_must_leave_a_task_unrecorded():
    check_budget([1, 5], 6)
    with pytest.raises(ConfigError, match=r"\[6\].*valid: 1 to 5"):
        check_budget([6], 6)
    with pytest.raises(ConfigError, match="valid: none"):
        check_budget([1], 1)


def test_the_example_plan_is_the_default_plan():
    from exogen.config.planning import load_plan_config

    example = Path(__file__).resolve().parents[2] / "examples" / "plan.yaml"
    config = load_plan_config(str(example))
    assert config.study == build_plan_config({}).study
    assert config.plan == build_plan_config({}).plan


def test_a_plan_file_of_the_earlier_shape_reads_as_today_s_with_a_note():
    earlier = {"budget": [1, 2], "metric": "r2", "bootstrap": 50, "confidence": 0.9}
    today = {"plan": {"budget": [1, 2], "metric": "r2"}, "statistics": {"bootstrap": 50}}
    today["statistics"]["confidence"] = 0.9
    read, expected = build_plan_config(earlier), build_plan_config(today)
    assert read.model_dump(exclude={"notes"}) == expected.model_dump(exclude={"notes"})
    assert expected.notes == ()
    (note,) = read.notes
    assert "earlier shape of a plan file" in note and "\n" not in note
    assert read.question(6).bootstrap == 50 and read.question(6).confidence == 0.9


def test_command_line_flags_of_the_planner_override_the_plan_block():
    config = build_plan_config({"plan": {"budget": [1, 2]}}, {"budget": [3]})
    assert config.plan.budget == [3] and config.notes == ()
