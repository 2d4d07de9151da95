"""``exogen choose`` on the synthetic MyoPro: each candidate's study, the choice per held-out
task, its files; and the choice for a held-out task does not move when that task's
recordings change (its inner scores stay equal to the last bit)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from exogen.config.choice import build_choice_config
from exogen.datasets import get_dataset
from exogen.errors import ConfigError
from exogen.experiments.choice import run_choice

SYNTHETIC = {"participants": 1, "blocks": 2}
CANDIDATES = [{"name": "ridge", "algorithm": "ridge"}, {"name": "knn", "algorithm": "knn"}]


def raw(out, **fields):
    return {
        "dataset": {"name": "synthetic", "params": SYNTHETIC},
        "tasks": ["H", "V", "E"],
        "selection": {"kind": "subsample", "n": 150},
        "history": 1,
        "n_folds": 2,
        "n_jobs": 1,
        "out": str(out),
        "choice": {"candidates": CANDIDATES, "baseline": "ridge"},
        **fields,
    }


class ChangedTask:
    """The synthetic dataset with one task's recordings changed (its elbow angle moved
    and scaled): what the held-out task's data are must not matter to its choice."""

    def __init__(self, task: str) -> None:
        self.source, self.task = get_dataset("synthetic", **SYNTHETIC), task

    def participants(self):
        return self.source.participants()

    def tasks(self):
        return self.source.tasks()

    def load_task(self, participant, task):
        frame = self.source.load_task(participant, task)
        if task == self.task:
            frame = frame.assign(elbow_angle=frame["elbow_angle"] * 1.7 + 20.0)
        return frame

    def provenance(self):
        return {**self.source.provenance(), "changed": self.task}


@pytest.fixture(scope="module")
def chosen(tmp_path_factory):
    out = tmp_path_factory.mktemp("choice")
    return out, run_choice(build_choice_config(raw(out / "plain")))


def test_each_held_out_task_gets_one_choice_by_the_inner_scores(chosen):
    out, outcome = chosen
    table = outcome.table
    assert sorted(table["held_out"].unique()) == ["E", "H", "V"]
    for _, group in table.groupby("held_out"):
        assert group["chosen"].sum() == 1
        best = group.loc[group["inner_score"].idxmax(), "candidate"]
        assert group.loc[group["chosen"], "candidate"].item() == best
    record = json.loads((out / "plain" / "choice.json").read_text())
    assert record["baseline"] == "ridge" and record["conclusion"]
    assert (out / "plain" / "candidates" / "knn" / "results.parquet").is_file()
    saved = pd.read_parquet(out / "plain" / "choice.parquet")
    assert len(saved) == len(table)


def test_changing_the_held_out_task_leaves_its_choice_and_inner_scores_unchanged(chosen):
    out, outcome = chosen
    changed = run_choice(build_choice_config(raw(out / "changed")), dataset=ChangedTask("E"))
    rows = [t[t["held_out"] == "E"].set_index("candidate") for t in (outcome.table, changed.table)]
    np.testing.assert_array_equal(rows[0]["inner_score"], rows[1]["inner_score"])
    assert rows[0]["chosen"].equals(rows[1]["chosen"])
    assert not np.array_equal(rows[0]["score"], rows[1]["score"])  # E itself did change


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"tasks": ["H", "V"]}, "needs at least 3 tasks"),
        ({"training": {"kind": "single"}}, "'algorithms' and 'folds' are the choice's own"),
        ({"folds": "shuffled"}, "'algorithms' and 'folds' are the choice's own"),
        ({"choice": {"candidates": CANDIDATES[:1]}}, "at least 2 items"),
        ({"choice": {"candidates": CANDIDATES, "baseline": "svr"}}, "'svr' is not a candidate"),
        (
            {"choice": {"candidates": [*CANDIDATES, {"name": "knn", "algorithm": "svr"}]}},
            "'knn' is used twice",
        ),
        (
            {"choice": {"candidates": [{"name": "a", "algorithm": "knn", "study": {"seed": 1}}]}},
            "'seed' is not a field a candidate changes",
        ),
    ],
)
def test_bad_choices_are_one_line_errors_before_anything_is_written(tmp_path, fields, words):
    with pytest.raises(ConfigError, match=words) as caught:
        run_choice(build_choice_config(raw(tmp_path / "out", **fields)))
    assert "\n" not in str(caught.value)
    assert not (tmp_path / "out").exists()


def test_a_choice_into_a_dataset_folder_is_refused_before_anything_runs(tmp_path):
    from exogen.datasets import get_dataset as dataset_of

    frame = dataset_of("synthetic", **SYNTHETIC).processed_frame(1, "H")
    data = tmp_path / "lab" / "participant1"
    data.mkdir(parents=True)
    frame.to_csv(data / "Processed_data_H.csv")
    before = sorted(p.name for p in (tmp_path / "lab").rglob("*"))
    with pytest.raises(ConfigError, match="--out"):
        run_choice(build_choice_config(raw(tmp_path / "lab" / "out")))
    assert sorted(p.name for p in (tmp_path / "lab").rglob("*")) == before
