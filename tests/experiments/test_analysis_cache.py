"""A study's summary analyses are computed once per results table, code and libraries:
read back from the unit store by a run of the same table, computed again for a changed
table, resampling or code, and for a damaged file; a rerun's summary is the first run's."""

from __future__ import annotations

import json

import pytest

import exogen
from exogen.analysis.uncertainty import Resampling
from exogen.experiments import analysis_cache
from exogen.experiments.analysis_cache import cached_analyses
from exogen.layout import StudyDir
from tests.analysis.synthetic_study import results_table

RESAMPLING = Resampling(resamples=40, seed=3)


@pytest.fixture
def computed(monkeypatch):
    """How many times the analyses were computed (rather than read back)."""
    calls: list[int] = []
    real = analysis_cache.summary_analyses

    def counted(rows, resampling):
        calls.append(len(rows))
        return real(rows, resampling)

    monkeypatch.setattr(analysis_cache, "summary_analyses", counted)
    return calls


def within(analyses: dict, algorithm: str) -> float:
    (row,) = [row for row in analyses["algorithms"] if row["algorithm"] == algorithm]
    return row["within_task_r2"]


def entries(store) -> list:
    return sorted((store / "analyses").glob("*/*.json"))


def test_the_analyses_of_a_table_are_computed_once_and_read_back(tmp_path, computed):
    table = results_table()
    first = cached_analyses(tmp_path, table, RESAMPLING)
    assert within(first, "knn") == pytest.approx(95.0)  # the known diagonal
    again = cached_analyses(tmp_path, table.copy(), RESAMPLING)
    assert computed == [len(table[table["output"] == "all"])]  # the rows they read, once
    assert again == first
    # what they read back is what the summary computes from the table itself
    assert json.dumps(again) == json.dumps(analysis_cache.summary_analyses(table, RESAMPLING))
    # a per-output row is not read by any of them: the same analyses
    other = table.copy()
    other.loc[other.index[other["output"] != "all"][0], "value"] += 1.0
    cached_analyses(tmp_path, other, RESAMPLING)
    assert len(computed) == 2 and len(entries(tmp_path)) == 1


def test_a_changed_table_resampling_or_code_computes_them_again(tmp_path, computed, monkeypatch):
    table = results_table()
    cached_analyses(tmp_path, table, RESAMPLING)
    # one fold of one diagonal cell 9 points better: the mean of 90 diagonal fold scores
    diagonal = (table["metric"] == "r2") & (table["output"] == "all")
    diagonal &= (table["home_task"] == table["test_task"]) & (table["algorithm"] == "knn")
    edited = table.copy()
    edited.loc[edited.index[diagonal][0], "value"] += 9.0
    assert within(cached_analyses(tmp_path, edited, RESAMPLING), "knn") == pytest.approx(95.1)
    cached_analyses(tmp_path, table, Resampling(resamples=40, seed=4))
    code = analysis_cache.code_entry(analysis_cache.ROOTS)
    monkeypatch.setattr(analysis_cache, "code_entry", lambda roots: {**code, "source": "edited"})
    cached_analyses(tmp_path, table, RESAMPLING)
    assert len(computed) == 4 and len(entries(tmp_path)) == 4


@pytest.mark.parametrize(
    "damage",
    [
        lambda text: text[:40],  # cut short
        lambda text: text.replace('"within_task_r2": 95.0', '"within_task_r2": 99.0', 1),
        lambda text: "[]",
    ],
)
def test_a_damaged_entry_is_computed_and_written_again(tmp_path, computed, damage):
    table = results_table()
    first = cached_analyses(tmp_path, table, RESAMPLING)
    (path,) = entries(tmp_path)
    damaged = damage(path.read_text())
    assert damaged != path.read_text()
    path.write_text(damaged)
    assert cached_analyses(tmp_path, table, RESAMPLING) == first
    assert len(computed) == 2
    assert cached_analyses(tmp_path, table, RESAMPLING) == first  # the rewritten one
    assert len(computed) == 2


def test_a_rerun_reads_the_analyses_and_writes_the_same_summary(tmp_path, computed):
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
            "algorithms": ["ridge"],
            "tasks": ["H", "V", "E"],
        }
    )
    options = exogen.RunOptions(out=tmp_path / "study", n_jobs=1)
    exogen.run_study(config, options)
    first = json.loads(StudyDir(tmp_path / "study").summary_json.read_text())
    exogen.run_study(config, options)
    again = json.loads(StudyDir(tmp_path / "study").summary_json.read_text())
    assert len(computed) == 1
    timing = ("units", "wall_seconds")
    assert {k: v for k, v in again.items() if k not in timing} == {
        k: v for k, v in first.items() if k not in timing
    }
    assert again["units"]["reused"] == first["units"]["computed"] > 0
