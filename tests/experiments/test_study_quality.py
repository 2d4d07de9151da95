"""The study records the data quality of the files it used and says which channels the
guarded scaler left unscaled (participant 3's dead biceps channel in task E)."""

from __future__ import annotations

import json

import pytest

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study


@pytest.fixture(scope="module")
def outcome(pearl, tmp_path_factory):
    out = tmp_path_factory.mktemp("quality") / "study"
    raw = {
        "participants": [3],
        "tasks": ["H", "E"],
        "algorithms": ["knn"],
        "n_jobs": 1,
        "out": str(out),
    }
    return run_study(build_config(raw), build_run_options(raw), dataset=pearl)


def test_quality_findings_of_the_used_files_are_written(outcome):
    findings = json.loads((outcome.out / "quality.json").read_text())
    constant = [f for f in findings if f["check"] == "constant_channel"]
    assert [(f["participant"], f["task"], f["column"]) for f in constant] == [
        (3, "E", "biceps_effort")
    ]
    assert {f["task"] for f in findings} <= {"H", "E", None}  # only the files used
    counts = outcome.summary["data_quality"]["counts"]
    assert counts["warning"] == sum(f["severity"] == "warning" for f in findings) > 0


def test_summary_names_the_unscaled_channel_and_where(outcome):
    notes = outcome.summary["unscaled_inputs"]
    biceps = [note for note in notes if note.startswith("biceps_effort:")]
    assert biceps == [
        "biceps_effort: near-constant in the training fold, centred but not divided by its "
        "standard deviation, for participant 3 (home tasks E)"
    ]
    text = (outcome.out / "summary.md").read_text()
    assert "Not scaled: biceps_effort" in text
    assert "Data quality of the files used:" in text
