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
