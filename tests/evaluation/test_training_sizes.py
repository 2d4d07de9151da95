"""Model parameters impossible for the number of training samples (a nearest-neighbour
model's ``n_neighbors`` above its smallest training set) are refused before anything is
fitted, in a study (its folds, its tuning's inner folds, its caps) and for a fitted model
(``check_fit_sizes``): one line naming the field, the sample count and where it is, where
every fit raised scikit-learn's or exogen's ``ValueError`` after the data was loaded."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.sizes import check_fit_sizes, fit_training_size, tuning_training_size
from exogen.evaluation.units import UnitData, fit_units, tuning_units
from exogen.evaluation.work import fold_sets
from exogen.experiments.study import run_study
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

#: 20 samples per task (one per pair), 5 contiguous folds: 4 held out, 16 to train on
N_PAIRS, TRAIN = 20, 16


def _study(tmp_path: Path, **fields):
    raw = {"selection": {"kind": "all"}, "n_jobs": 1, "out": tmp_path / "study", **fields}
    return run_study(
        build_config(raw),
        build_run_options(raw),
        dataset=PairsSource(n_pairs=N_PAIRS),
        registry=FakeRegistry(),
    )


def test_as_many_neighbours_as_the_smallest_training_set_runs(tmp_path):
    outcome = _study(tmp_path, algorithms={"knn": {"n_neighbors": TRAIN}}, tasks=["A"])
    assert outcome.summary["units"]["computed"] == 5


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        (
            {"algorithms": {"knn": {"n_neighbors": TRAIN + 1}}},
            f"field 'algorithms.knn.n_neighbors': n_neighbors={TRAIN + 1} needs at least "
            f"{TRAIN + 1} training samples, but the training set A of participant 1 (fold 0 "
            f"of 5) has {TRAIN}; valid: at most {TRAIN} (or more data)",
        ),
        (
            {"algorithms": {"knn": {"n_neighbors": 10**9}}},
            "n_neighbors=1000000000 needs at least 1000000000 training samples",
        ),
        (
            # the fits train on 16 samples, the tuning (on the whole task, 20 samples, in
            # 3 inner folds) on 13 at the least: a candidate of 14 fails there only
            {
                "algorithms": ["tuned_knn"],
                "tuning": {"grids": {"tuned_knn": {"n_neighbors": [1, 14]}}},
            },
            "field 'tuning.grids.tuned_knn.n_neighbors': n_neighbors=14 needs at least 14 "
            "training samples, but the tuning on training set A of participant 1 (its "
            "smallest of 3 inner folds) has 13",
        ),
        (
            {"algorithms": {"knn": {"n_neighbors": 9}}, "max_train_samples": {"knn": 8}},
            "field 'max_train_samples': knn: 8 training samples are fewer than n_neighbors=9",
        ),
    ],
    ids=["one above", "a billion", "a tuning candidate", "a training cap"],
)
def test_neighbours_beyond_the_smallest_training_set_are_refused_before_any_fit(
    tmp_path, fields, words
):
    with pytest.raises(ConfigError) as caught:
        _study(tmp_path, tasks=["A"], **fields)
    assert words in str(caught.value) and "\n" not in str(caught.value)
    assert not (tmp_path / "study").exists()  # nothing written, no unit computed


def test_the_study_command_says_it_in_one_line(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(
        "dataset: {name: synthetic, params: {participants: 1, blocks: 2}}\n"
        "algorithms: {knn: {n_neighbors: 1000000000}}\nn_jobs: 1\n"
    )
    result = CliRunner().invoke(app, ["study", "-c", str(config), "--out", str(tmp_path / "s")])
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("error: field 'algorithms.knn.n_neighbors': n_neighbors=1000000000")
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    "fields",
    [
        {},
        {"max_train_samples": {"ridge": 7}},
        {"training": {"kind": "leave_one_task_out"}},
        {"training": {"kind": "few_shot", "shots": [3]}},
    ],
    ids=["folds", "a cap", "pooled tasks", "shots"],
)
def test_the_sizes_are_those_the_units_train_on(fields):
    """Against the training sets the unit's work builds (``work.fold_sets``)."""
    config = build_config({"selection": {"kind": "all"}, "algorithms": ["ridge"], **fields})
    plan = resolve_study(config, dataset=PairsSource(n_pairs=N_PAIRS), registry=FakeRegistry())
    frames = {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}
    samples = study_samples(plan, frames)
    data = UnitData(samples={t: samples[(1, t, 1)] for t in plan.tasks})
    sizes = [
        (fit_training_size(u, data), len(fold_sets(u, data).training)) for u in fit_units(plan, {})
    ]
    assert sizes and all(mine == theirs for mine, theirs in sizes)
    for unit in tuning_units(plan):  # ridge's alpha: inner folds of 3 of the training set
        members = unit.members or ((1, unit.home_task),)
        n = sum(len(data.member(1, m)) for m in members)
        assert tuning_training_size(unit, data) == min(n - -(-n // 3), unit.max_train or n)


def test_a_fitted_model_is_checked_against_all_its_samples():
    """``exogen.fit_model`` trains on every sample of its tasks (``check_fit_sizes``)."""
    from exogen.experiments.fit_setup import fit_config
    from exogen.experiments.fitted import _model_of

    config = fit_config(
        build_config({"dataset": {"name": "synthetic", "params": {"participants": 1}}}),
        "knn",
        {"n_neighbors": 10**9},
        1,
        ["H", "V"],
    )
    plan = resolve_study(config)
    frames = {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}
    samples = study_samples(plan, frames)
    n = sum(len(samples[(1, t, 1)]) for t in plan.tasks)
    with pytest.raises(ConfigError) as caught:
        _, tuning = _model_of(plan, "knn", 1)
        check_fit_sizes(plan, ("knn", tuning), n, "the training set of participant 1 (H+V)")
    assert str(caught.value) == (
        "field 'algorithms.knn.n_neighbors': n_neighbors=1000000000 needs at least "
        f"1000000000 training samples, but the training set of participant 1 (H+V) has {n}; "
        f"valid: at most {n} (or more data)"
    )
