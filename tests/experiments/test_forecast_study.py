"""The forecast preset end to end: `exogen study --preset forecast` on a small synthetic
MyoPro, then `exogen report` with the section on naive extrapolation."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.layout import StudyDir
from exogen.report.sections.forecasting import TITLE

SMALL = {"participants": 1, "tasks": ["H", "LR"], "blocks": 12, "block_rows": 120}


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> StudyDir:
    folder = tmp_path_factory.mktemp("forecast")
    config = folder / "forecast.yaml"
    raw = {
        "preset": "forecast",
        "dataset": {"name": "synthetic", "params": SMALL},
        "algorithms": ["ridge", "knn", "zero_delta", "same_step"],
        "n_jobs": 1,
    }
    config.write_text(yaml.safe_dump(raw))
    out = folder / "out"
    args = ["study", "--config", str(config), "--out", str(out), "--no-progress", "--report"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return StudyDir(out)


def test_every_horizon_is_predicted_directly_and_by_rollout(study):
    table = study.read_results()
    kinds = table.groupby("prediction")["horizon"].unique()
    assert sorted(kinds["direct"]) == sorted(kinds["rollout"]) == [1, 5, 10, 20]
    assert {"skill_vs_zero_delta", "skill_vs_same_step"} <= set(table["metric"])


def test_a_reference_has_no_skill_against_itself(study):
    table = study.read_results()
    own = table[
        (table["algorithm"] == "same_step")
        & (table["metric"] == "skill_vs_same_step")
        & (table["prediction"] == "direct")
    ]
    assert len(own) and np.allclose(own["value"].dropna(), 0.0, atol=1e-12)
    persistence = table[
        (table["algorithm"] == "zero_delta") & (table["metric"] == "skill_vs_zero_delta")
    ]
    assert np.allclose(persistence["value"].dropna(), 0.0, atol=1e-12)


def test_the_report_has_the_naive_extrapolation_section(study):
    markdown = (study.report / "report.md").read_text(encoding="utf-8")
    assert f"## {TITLE}" in markdown
    assert (study.report / "figures" / "forecast_skill.png").is_file()


def test_the_default_study_stays_one_step_with_the_naive_references_beside(tmp_path):
    args = ["study", "--dataset", "synthetic", "-a", "ridge", "--out", str(tmp_path / "paper")]
    args += ["-p", "1", "-t", "H,LR", "-j", "1", "--no-progress"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    table = StudyDir(tmp_path / "paper").read_results()
    assert set(table["horizon"]) == {1} and set(table["prediction"]) == {"direct"}
    skill = set(table.loc[table["metric"].str.startswith("skill_vs_"), "metric"])
    assert skill == {"skill_vs_zero_delta", "skill_vs_same_step"}
