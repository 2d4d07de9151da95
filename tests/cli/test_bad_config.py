"""Bad study configs and flags, as a user might write them: each one is refused by
``exogen study`` before anything runs, with exit status 2 and one line on stderr that
names the file or the field and what is valid; the config file is unchanged (sha256) and
the output folder is never created."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()
#: a tiny synthetic study: names are resolved against it, nothing is generated before
#: the config is found bad
BASE = 'dataset: {name: synthetic, params: {participants: 1, tasks: "H,V", blocks: 1}}\n'


def refused(tmp_path: Path, text: str | bytes, *flags: str, suffix: str = ".yaml") -> str:
    """The one stderr line of ``exogen study --config FILE`` refusing ``text``, after
    checking exit status 2, no traceback, the file unchanged and no output folder."""
    config = tmp_path / f"study{suffix}"
    if isinstance(text, bytes):
        config.write_bytes(text)
    else:
        config.write_text(text, encoding="utf-8")
    before = hashlib.sha256(config.read_bytes()).hexdigest()
    out = tmp_path / "out"
    args = ["study", "--config", str(config), "--out", str(out), "--no-progress", *flags]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and result.stdout == ""
    assert result.stderr.count("\n") == 1, result.stderr
    assert hashlib.sha256(config.read_bytes()).hexdigest() == before
    assert not out.exists()
    return result.stderr.strip()


@pytest.mark.parametrize(
    ("text", "suffix", "expected"),
    [
        (
            b"seed: 1\n  folds: [contiguous\n",
            ".yaml",
            "is not well-formed: mapping values are not allowed here (line 2, column 8)",
        ),
        (
            b"seed: 1\nfolds: shuffled\nseed: 2\n",
            ".yaml",
            "is not well-formed: key 'seed' is given twice (line 3, column 1)",
        ),
        (b"selection: {kind: all, kind: subsample}\n", ".yaml", "key 'kind' is given twice"),
        (
            b"tasks: [H]  # caf\xe9\n",
            ".yaml",
            "is not UTF-8 text (byte 0xe9 on line 1); save it as UTF-8",
        ),
        (b"seed:\t1\n", ".yaml", "found character '\\t' that cannot start any token"),
        (b"seed = \n", ".toml", "is not well-formed: Invalid value (at line 1, column 8)"),
        (b"- knn\n- svr\n", ".yaml", "the top level must be a mapping of fields"),
        (b"{}", ".json", "unknown format; valid: .yaml, .yml, .toml"),
    ],
    ids=["syntax", "key twice", "nested key twice", "latin-1", "tab", "toml", "list", "json"],
)
def test_a_malformed_config_file_names_the_file_and_the_line(tmp_path, text, suffix, expected):
    line = refused(tmp_path, text, suffix=suffix)
    assert line.startswith(f"error: config file {tmp_path / ('study' + suffix)}")
    assert expected in line


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("seeds: 1\n", "field 'seeds' is not a config field; valid: preset, dataset,"),
        (
            "algorithms: [knn, boost]\n",
            "field 'algorithms': unknown algorithm 'boost'; valid: lwpr",
        ),
        ("algorithms: {knn: {k: 3}}\n", "unknown parameter(s) 'k' for algorithm 'knn'; valid:"),
        ("tasks: [H, X]\n", "field 'tasks': 'X' is not in the dataset; valid: H, V"),
        ("participants: [1, 2]\n", "field 'participants': 2 is not in the dataset; valid: 1"),
        ("max_train_samples: {gp: 5}\n", "field 'max_train_samples': unknown algorithm 'gp'"),
        ("preset: fast\n", "field 'preset': unknown preset 'fast'; valid: paper, full, forecast"),
        ("target: next\n", "field 'target': Input should be 'forward_delta'"),
    ],
)
def test_an_unknown_name_lists_the_valid_ones(tmp_path, body, expected):
    assert expected in refused(tmp_path, BASE + body)


def test_an_unknown_dataset_names_the_field(tmp_path):
    line = refused(tmp_path, "dataset: {name: pearl}\n")
    assert "field 'dataset.name': unknown dataset 'pearl'; valid: pearl-myopro-2023" in line


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        # model parameters, against each estimator's declared constraints
        (
            "algorithms: {knn: {n_neighbors: 0}}\n",
            "field 'algorithms.knn.n_neighbors': must be an int in the range [1, inf) (got 0)",
        ),
        (
            "algorithms: {knn: {n_neighbors: true}}\n",
            "field 'algorithms.knn.n_neighbors': must be an int in the range [1, inf), not a "
            "boolean (got True)",
        ),
        (
            "algorithms: {svr: {C: big}}\n",
            "field 'algorithms.svr.C': must be a float in the range (0.0, inf] (got 'big')",
        ),
        (
            "algorithms: {svr: {epsilon: -0.1}}\n",
            "field 'algorithms.svr.epsilon': must be a float in the range [0.0, inf) (got -0.1)",
        ),
        (
            "algorithms: {xgboost: {max_depth: -1}}\n",
            "field 'algorithms.xgboost.max_depth': must be an int in the range [0, inf) or None "
            "(got -1)",
        ),
        (
            "algorithms: {xgboost: {subsample: 0}}\n",
            "field 'algorithms.xgboost.subsample': must be a float in the range (0.0, 1.0] or None",
        ),
        (
            "algorithms: {lwpr: {w_gen: 2}}\n",
            "field 'algorithms.lwpr.w_gen': must be a float in the range (0.0, 1.0) (got 2)",
        ),
        (
            "algorithms: {lwpr: {kernel: box}}\n",
            "field 'algorithms.lwpr.kernel': must be one of 'bisquare', 'gaussian' (got 'box')",
        ),
        (
            "algorithms: {mlp: {max_iter: 0}}\n",
            "field 'algorithms.mlp.max_iter': must be an int in the range [1, inf) (got 0)",
        ),
        (
            "algorithms: {gpr: {normalize_y: 1}}\n",
            "field 'algorithms.gpr.normalize_y': must be an instance of 'bool'",
        ),
        (
            "algorithms: [knn]\ntuning: {grids: {knn: {n_neighbors: [3, -1]}}}\n",
            "field 'tuning.grids.knn.n_neighbors': must be an int in the range [1, inf) (got -1)",
        ),
        (
            "algorithms: [lwpr]\ntuning: {grids: {lwpr: {init_D: [5, 0]}}}\n",
            "field 'tuning.grids.lwpr.init_D': must be a float in the range (0.0, inf) or an "
            "array-like (got 0)",
        ),
        # seeds: numpy's RandomState range, integers only
        ("seed: -1\n", "field 'seed': Input should be greater than or equal to 0 (got -1)"),
        ("seed: 4294967296\n", "field 'seed': Input should be less than or equal to 4294967295"),
        ("seed: true\n", "field 'seed': Input should be a valid integer (got True)"),
        ("seed: 1.5\n", "field 'seed': Input should be a valid integer (got 1.5)"),
        # booleans are not numbers
        (
            "participants: [true]\n",
            "field 'participants.0': Input should be a valid integer (got True)",
        ),
        ("n_folds: true\n", "field 'n_folds': Input should be a valid integer (got True)"),
        ("n_jobs: true\n", "field 'n_jobs': Input should be a valid integer (got True)"),
        (
            "selection: {kind: subsample, n: true}\n",
            "field 'selection.n': Input should be a valid integer",
        ),
        ("max_test_samples: true\n", "field 'max_test_samples': Input should be a valid integer"),
        (
            "max_train_samples: {knn: false}\n",
            "field 'max_train_samples.knn': Input should be a valid integer",
        ),
        # sizes below what a score needs
        (
            "max_train_samples: {knn: 1}\n",
            "field 'max_train_samples': knn: a training set needs at least 2 samples, got 1",
        ),
        (
            "max_test_samples: 1\n",
            "field 'max_test_samples': a test set of fewer than 2 samples has no spread to "
            "score R^2 against",
        ),
        (
            "selection: {kind: subsample, n: 1}\n",
            "field 'selection.n': Input should be greater than or equal to 2 (got 1)",
        ),
        ("n_folds: 1\n", "field 'n_folds': Input should be greater than or equal to 2 (got 1)"),
        ("horizons: [0]\n", "field 'horizons.0': Input should be greater than or equal to 1"),
        (
            "intervals: [0.5, 1.2]\n",
            "field 'intervals': level 1.2 is not a coverage level; valid: numbers strictly "
            "between 0 and 1",
        ),
        (
            "selection: {kind: all}\nintervals: [0.999]\n",
            "field 'intervals': level 0.999 needs at least 999 calibration samples",
        ),
    ],
)
def test_an_out_of_range_value_names_the_field_and_what_is_valid(tmp_path, body, expected):
    assert expected in refused(tmp_path, BASE + body)


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (
            "selection: {kind: subsample, n: 6}\nalgorithms: [ridge]\n",
            "field 'selection.n': participant 1, task H gives 6 sample(s), too few for 5 folds "
            "of at least 2 samples each; valid: at least 10",
        ),
        (
            "selection: {length: 9}\nalgorithms: [knn]\n",
            "field 'selection.length': participant 1, task H gives 9 sample(s), too few for 5 "
            "folds of at least 2 samples each; valid: at least 10",
        ),
        (
            "selection: {kind: subsample, n: 12}\nalgorithms: [ridge]\ntuning: {inner_folds: 7}\n",
            # the inner folds ask more than the 12 samples give (it named the selection)
            "field 'tuning.inner_folds': participant 1, task H gives 12 sample(s), too few for "
            "7 inner tuning folds of at least 2 samples each; valid: at least 14",
        ),
    ],
    ids=["subsample", "averaged trials", "inner tuning folds"],
)
def test_a_selection_too_small_to_score_every_fold_is_refused_before_any_fit(
    tmp_path, body, expected
):
    assert expected in refused(tmp_path, BASE + body)


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        (["--seed", "-1"], "field 'seed': Input should be greater than or equal to 0"),
        (["-p", "true"], "--participants: integers expected, got true"),
        (["-a", "knn,nope"], "field 'algorithms': unknown algorithm 'nope'"),
    ],
)
def test_bad_flags_are_refused_the_same_way(tmp_path, flags, expected):
    assert expected in refused(tmp_path, BASE, *flags)


def test_a_training_cap_below_a_models_neighbours_is_refused(tmp_path):
    body = "algorithms: {knn: {n_neighbors: 5}}\nmax_train_samples: {knn: 3}\n"
    assert "field 'max_train_samples': knn: 3 training samples are fewer than n_neighbors=5" in (
        refused(tmp_path, BASE + body)
    )


def test_a_tuning_cap_below_a_tuned_candidates_neighbours_is_refused(tmp_path):
    body = (
        "algorithms: [knn]\ntuning: {grids: {knn: {n_neighbors: [3, 9]}}, max_train_samples: 4}\n"
    )
    expected = (
        "field 'tuning.max_train_samples': knn: 4 training samples are fewer than n_neighbors=9"
    )
    assert expected in refused(tmp_path, BASE + body)
