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
    from tests.analysis.test_forecast import skill_results

    folder = StudyDir(tmp_path)
    tmp_path.mkdir(exist_ok=True)
    skill_results().to_parquet(folder.results, index=False)
    sys.argv = ["forecast_tables.py", str(tmp_path)]
    runpy.run_path(str(EXAMPLES / "forecast_tables.py"), run_name="__main__")
    out = capsys.readouterr().out
    groups = skill_table(folder.read_results()).groupby(["prediction", "reference"]).ngroups
    assert groups >= 3 and out.count("### ") == 2 * groups  # cross- and within-task each
    assert "| KNN |" in out


def test_the_choice_example_has_four_ridge_candidates_differing_as_named():
    from exogen.config.choice import load_choice_config

    config = load_choice_config(str(EXAMPLES / "choice.yaml"))
    studies = config.candidates
    assert list(studies) == [
        "ridge",
        "ridge-history1",
        "ridge-no-integrated",
        "ridge-no-integrated-history1",
    ]
    assert all(list(s.algorithms or {}) == ["ridge"] for s in studies.values())
    assert [s.history for s in studies.values()] == [2, 1, 2, 1]
    assert [s.inputs for s in studies.values()] == [
        "paper",
        "paper",
        "no_integrated_angles",
        "no_integrated_angles",
    ]
    assert all("same_step" in s.references for s in studies.values())
    assert config.choice.baseline_name == "ridge"


def test_the_residual_table_script_pairs_unseen_cells_with_ridge(tmp_path, capsys):
    """Leave-one-task-out by hand: ridge scores 0.1, 0.2, 0.3 on the three held-out tasks,
    a residual model 0.05 less on each; seen cells (a training task's held-out folds)
    score 0.9 and must not count. Median 0.2 and 0.15, difference exactly -0.05."""
    import runpy
    import sys

    import pandas as pd

    from exogen.layout import StudyDir

    records = []
    for train, test, value in [("V+LR", "H", 0.1), ("H+LR", "V", 0.2), ("H+V", "LR", 0.3)]:
        for algorithm, shift in [("ridge", 0.0), ("knn_res_ridge", -0.05)]:
            for task, skill in [(test, value + shift), (train.split("+")[0], 0.9)]:
                records += [
                    {"participant": 1, "algorithm": algorithm, "train_participants": "1",
                     "train_tasks": train, "home_task": train, "test_task": task, "shots": 0,
                     "horizon": 5, "prediction": "direct", "output": "all", "fold": fold,
                     "metric": "skill_vs_same_step", "value": skill}
                    for fold in range(2)
                ]  # fmt: skip
    folder = StudyDir(tmp_path)
    pd.DataFrame.from_records(records).to_parquet(folder.results, index=False)
    sys.argv = ["residual_table.py", str(tmp_path)]
    runpy.run_path(str(EXAMPLES / "residual_table.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "| 250 ms | `knn_res_ridge` | +0.150 | 100% | -0.050 [-0.050, -0.050] |" in out
    assert "| 250 ms | `ridge` | +0.200 | 100% | +0.000 [+0.000, +0.000] |" in out
