"""The example configs stay valid: each loads and resolves to what its comments promise."""

from __future__ import annotations

from pathlib import Path

from exogen.config.sensitivity import load_sensitivity_config
from exogen.config.study import CHOICE_FIELDS, build_config, load_config
from exogen.experiments.sensitivity import variants
from exogen.models.registry import MODELS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_paper_example_is_the_default_study():
    example, default = load_config(EXAMPLES / "paper.yaml"), build_config({})
    for field in (*CHOICE_FIELDS, "preset", "dataset", "tuning", "seed"):
        assert getattr(example, field) == getattr(default, field), field
    exact = [n for n, s in MODELS.items() if s.kind == "regressor" and not s.approximates]
    assert list(example.algorithms or {}) == exact


def test_the_forecast_grid_has_every_inputs_history_and_horizon_once():
    grid = variants(load_sensitivity_config(EXAMPLES / "forecast_grid.yaml"))
    choices = {(v.choices["inputs"], v.choices["history"], v.choices["horizon"]) for v in grid}
    assert len(grid) == len(choices) == 2 * 5 * 2
    assert all(v.config.prediction == ["direct"] and v.config.references for v in grid)


def test_the_forecast_tables_script_prints_a_table_per_kind_and_reference(tmp_path, capsys):
    import runpy
    import sys

    from exogen.analysis.forecast import skill_table
    from exogen.layout import StudyDir
    from tests.analysis.forecast_skills import skill_results

    folder = StudyDir(tmp_path)
    tmp_path.mkdir(exist_ok=True)
    skill_results().to_parquet(folder.results, index=False)
    sys.argv = ["forecast_tables.py", str(tmp_path)]
    runpy.run_path(str(EXAMPLES / "forecast_tables.py"), run_name="__main__")
    out = capsys.readouterr().out
    groups = skill_table(folder.read_results()).groupby(["prediction", "reference"]).ngroups
    assert groups >= 3 and out.count("### ") == 2 * groups  # cross- and within-task each
    assert "| KNN |" in out


def test_the_choice_example_spells_out_the_default_search():
    from exogen.config.choice import build_choice_config, default_choice_raw, load_choice_config

    example = load_choice_config(str(EXAMPLES / "choice.yaml"))
    default = build_choice_config(default_choice_raw())
    assert example.choice.model_dump(exclude={"baseline"}) == default.choice.model_dump(
        exclude={"baseline"}
    )
    assert example.choice.baseline_name == default.choice.baseline_name == "ridge"
    assert example.candidates == default.candidates
    assert example.study == default.study


def test_the_trust_table_script_reads_coverage_flags_and_auroc_off_a_predictions_csv(
    tmp_path, capsys
):
    """A hand-made predictions table of 20 rows, one output: residuals 1..20, bounds
    +-15.5 around the prediction (15 of 20 covered: 75.0%, width 31), rows 19 and 20 flagged
    difficult (10.0%), row 1 ood (5.0%), and a difficulty that ranks the residuals as they
    are (the largest 10%, rows 19 and 20, get the largest sigma: AUROC 1.00)."""
    import runpy
    import sys

    import numpy as np
    import pandas as pd

    residual = np.arange(1.0, 21.0)
    predicted = np.zeros(20)
    table = pd.DataFrame(
        {
            "row": np.arange(20),
            "elbow_angle_delta": predicted,
            "predicted_elbow_angle": predicted,
            "recorded_elbow_angle": residual,
            "residual_elbow_angle": residual,
            "lower_0.9_elbow_angle_delta": predicted - 15.5,
            "upper_0.9_elbow_angle_delta": predicted + 15.5,
            "ood_score": residual,
            "difficulty_elbow_angle_delta": residual / 10,
            "difficulty_score": residual / 10,
            "ood": [True] + [False] * 19,
            "difficult": [False] * 18 + [True, True],
            "reason": [""] * 20,
        }
    )
    path = tmp_path / "cell.csv"
    table.to_csv(path, index=False)
    sys.argv = ["trust_table.py", str(path)]
    runpy.run_path(str(EXAMPLES / "trust_table.py"), run_name="__main__")
    line = capsys.readouterr().out.splitlines()[-1]
    assert line == "| cell | 75.0% | 31 | 5.0% | 10.0% | 1.00 (median 1.00) |"
