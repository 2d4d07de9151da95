"""The fourth round's fresh probe (issue 37): cases in the categories of the issue but not
on its list, tried as a careless or unlucky user would (docs/reliability.md, "The fourth
round's probe", lists every case and its file). Each was a traceback, a runaway, a
silently wrong number or a message naming the wrong cause; each is now one line naming
the real one. Cases already held by the round's other tests are named there."""

from __future__ import annotations

import time

import pytest
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.data.model_files import REQUIRED_COLUMNS, load_model_file
from exogen.data.processed import load_processed
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError, DataError
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.sizes import check_training_sizes
from tests.data.model_file_lines import NAME as MODEL_NAME
from tests.data.model_file_lines import synthetic_lines, write

runner = CliRunner()
SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


@pytest.fixture(scope="module")
def model():
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    )
    return exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)


def test_a_file_of_rows_in_reverse_order_is_named_so(tmp_path):
    raw = resolve_dataset("synthetic", SMALL).processed_frame(1, "E")
    path = tmp_path / "Processed_data_E.csv"
    raw.iloc[::-1].reset_index(drop=True).to_csv(path)
    with pytest.raises(DataError) as caught:
        load_processed(path, participant=1, task="E")
    assert caught.value.row == 1 and "the rows in reverse order?" in str(caught.value)


def test_a_frame_sorted_by_a_column_is_named_out_of_order_not_nan(model):
    """The NaN deltas of the recording's first row moved inside: "put in the frame after
    it was read" was the message, the order the cause."""
    frame = resolve_dataset("synthetic", SMALL).load_task(1, "E")
    with pytest.raises(DataError) as caught:
        model.predict(frame.sort_values("biceps_effort"))
    assert caught.value.column == "row" and "rows out of order" in str(caught.value)


def test_a_model_file_stamped_in_milliseconds_says_so(tmp_path):
    lines = synthetic_lines(8)
    for line in lines:  # the elbow's and the hand's clocks, in ms
        for name in ("time", "time_H"):
            at = REQUIRED_COLUMNS.index(name)
            line[at] = f"{1000 * float(line[at]):.3f}"
    path = write(tmp_path / MODEL_NAME, lines)
    with pytest.raises(DataError, match="the stamps look like milliseconds: give seconds"):
        load_model_file(path)


def test_too_many_inner_tuning_folds_name_that_field():
    """It named 'selection.length', a field the config did not set."""
    config = exogen.build_config(
        {
            "dataset": {"name": "synthetic", "params": SMALL},
            "algorithms": ["ridge"],
            "tasks": ["H"],
            "tuning": {"inner_folds": 10**6},
        }
    )
    plan = resolve_study(config)
    with pytest.raises(ConfigError) as caught:
        study_samples(plan, {(1, "H"): plan.dataset.load_task(1, "H")})
    assert str(caught.value).startswith("field 'tuning.inner_folds': participant 1, task H")
    assert "too few for 1000000 inner tuning folds" in str(caught.value)


def test_a_model_file_given_to_predict_is_named_as_one(tmp_path, model):
    path = write(tmp_path / MODEL_NAME, synthetic_lines(8))
    saved = model.save(tmp_path / "m.skops")
    out = tmp_path / "out" / "p.csv"
    result = runner.invoke(app, ["predict", str(saved), str(path), "-o", str(out)])
    assert result.exit_code == 3
    (line,) = result.stderr.strip().splitlines()
    assert "a Model file (the device's log" in line and "exogen data process" in line


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ('{"n_neighbors": ' + "[" * 20000 + "]" * 20000 + "}", "nested too deeply to read"),
        ("n_neighbors=" + "[" * 50 + "]" * 50, "nested more than 12 levels deep"),
    ],
    ids=["past the JSON parser", "past the config's depth"],
)
def test_fit_params_nested_beyond_reason_are_one_line(tmp_path, value, words):
    arguments = ["fit", "-a", "knn", "-p", "1", "-t", "H", "-d", "synthetic"]
    result = runner.invoke(app, [*arguments, "-o", str(tmp_path / "m.skops"), "--params", value])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.strip().splitlines()
    assert words in line


def test_yaml_aliases_of_ten_million_values_are_refused_at_once(tmp_path):
    """Aliases repeat a structure without copying it; every reader walked 10^7 values."""
    body = ["tuning:", "  grids:", "    knn:", "      a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    body += [f"      a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 7)]
    path = tmp_path / "aliases.yaml"
    path.write_text("\n".join(body) + "\n")
    started = time.perf_counter()
    with pytest.raises(ConfigError, match="more than 100,000 values"):
        exogen.load_config(path)
    assert time.perf_counter() - started < 10


@pytest.mark.parametrize(
    ("params", "words"),
    [
        ({"block_rows": 10**9}, "block_rows must be in 2..10000, got 1000000000"),
        ({"participants": 10**6}, "participants must be in 1..1000, got 1000000"),
    ],
)
def test_a_synthetic_dataset_larger_than_memory_is_refused(params, words):
    """A billion rows a block asked numpy for 1.2 TB (MemoryError)."""
    with pytest.raises(ConfigError, match=words):
        exogen.get_dataset("synthetic", **params)


def test_a_synthetic_noise_no_device_records_is_refused():
    """Noise 1e300 gave angles of 1e298 that every sum of squares turned into infinity."""
    with pytest.raises(DataError) as caught:
        exogen.get_dataset("synthetic", participants=1, blocks=2, noise=1e300).load_task(1, "H")
    assert "absurd value" in str(caught.value)


def _plan_and_data(**fields):
    from exogen.evaluation.units import UnitData

    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}, **fields})
    plan = resolve_study(config)
    frames = {(1, t): plan.dataset.load_task(1, t) for t in plan.tasks}
    samples = study_samples(plan, frames)
    horizon = min(config.horizons)
    data = {(1, horizon): UnitData(samples={t: samples[(1, t, horizon)] for t in plan.tasks})}
    return plan, data


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        (
            {"algorithms": {"knn": {"n_neighbors": 10**5}}, "residual_of": "ridge"},
            "field 'algorithms.knn.n_neighbors': n_neighbors=100000",
        ),
        (
            {
                "algorithms": {"knn": {"n_neighbors": 13}},
                "selection": {"kind": "subsample", "n": 15},
            },
            "n_neighbors=13 needs at least 13 training samples, but the training set H of "
            "participant 1 (fold 0 of 5) has 12",
        ),
    ],
    ids=["a residual model", "a subsample"],
)
def test_neighbours_beyond_the_training_set_of_any_study_shape_are_refused(fields, words):
    plan, data = _plan_and_data(tasks=["H"], **fields)
    with pytest.raises(ConfigError) as caught:
        check_training_sizes(plan, data)
    assert words in str(caught.value)
