"""The main job: a study and, beside it, its unseen-task answer (a quick choice in
OUT/unseen) joined to its summary; the study's own numbers are those of the study alone."""

from __future__ import annotations

import json

import pandas as pd
import pytest

import exogen
from exogen.experiments.unseen_answer import run_main_job
from exogen.layout import StudyDir
from tests.imports import loaded_by

SMALL = {
    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    "algorithms": ["ridge"],
    "tasks": ["H", "V", "E"],
}


@pytest.fixture(scope="module")
def jobs(tmp_path_factory):
    root = tmp_path_factory.mktemp("main-job")
    config = exogen.build_config(SMALL)
    assert config.unseen_answer  # preset paper answers the unseen-task question
    with_answer = run_main_job(config, exogen.RunOptions(out=root / "job", n_jobs=1))
    alone = exogen.run_study(config, exogen.RunOptions(out=root / "alone", n_jobs=1))
    return root, with_answer, alone


def test_the_answer_is_written_beside_the_study_and_joins_its_summary(jobs):
    root, outcome, _ = jobs
    folder = StudyDir(root / "job")
    record = json.loads(folder.unseen.record.read_text())
    summary = json.loads(folder.summary_json.read_text())
    answer = summary["unseen_task_answer"]
    assert (
        answer["conclusion"]
        == record["conclusion"]
        == outcome.summary["unseen_task_answer"]["conclusion"]
    )
    assert [row["horizon"] for row in answer["summary"]] == [5, 20]
    assert answer["baseline"] == "ridge" and answer["folds"] == "whole"
    assert record["conclusion"][0] in folder.summary_md.read_text()


def test_the_studys_own_results_do_not_change(jobs):
    _, outcome, alone = jobs

    def scores(results):
        return results[~results["metric"].isin(["fit_seconds", "predict_seconds"])]

    pd.testing.assert_frame_equal(scores(outcome.results), scores(alone.results))


def test_a_study_of_two_tasks_has_no_answer(tmp_path):
    config = exogen.build_config({**SMALL, "tasks": ["H", "V"]})
    outcome = run_main_job(config, exogen.RunOptions(out=tmp_path / "two", n_jobs=1))
    assert "unseen_task_answer" not in outcome.summary
    assert not StudyDir(tmp_path / "two").unseen.path.exists()


def test_the_main_job_imports_no_library_it_does_not_use():
    # drawing (matplotlib), graphs (networkx, for the report's figures and the paper's
    # graph scores) and clusters (dask) are not part of a study; a rerun pays each import
    code = "import exogen.cli.main, exogen.experiments.unseen_answer"
    assert loaded_by(code, ["matplotlib", "networkx", "dask", "distributed"]) == []
