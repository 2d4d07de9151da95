"""Config values a careless hand or a bad paste makes: structures nested beyond reason
(a RecursionError from the parsers, pydantic or the unit keys before), entries repeated
in a list field (some silently read once, some run twice), and sizes that run away
(a tuning grid of 200,000 candidates, a billion bootstrap resamples). Each is one line
naming the field, exit 2, before anything is read or written."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.config.text import MAX_DEPTH
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study

runner = CliRunner()


def _refused(raw: dict, words: str) -> str:
    with pytest.raises(ConfigError) as caught:
        exogen.build_config(raw)
    message = str(caught.value)
    assert words in message and "\n" not in message, message
    return message


def _nested(depth: int, leaf: object = 1) -> object:
    value = leaf
    for _ in range(depth):
        value = {"a": value}
    return value


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("algorithms: " + "[" * 3000 + "]" * 3000, "structures nested too deeply to read"),
        (
            "dataset: {name: synthetic, params: " + "{a: " * 3000 + "1" + "}" * 3001,
            "structures nested too deeply to read",
        ),
        (
            "algorithms: {knn: " + "{a: " * 30 + "1" + "}" * 31,
            f"field 'algorithms.knn.{'.'.join(['a'] * (MAX_DEPTH - 1))}'...: nested more "
            f"than {MAX_DEPTH} levels deep",
        ),
    ],
    ids=["lists in lists", "mappings in mappings", "below the recursion limit"],
)
@pytest.mark.parametrize("suffix", [".yaml", ".toml"])
def test_a_config_file_nested_beyond_reason_is_one_line(tmp_path, text, words, suffix):
    if suffix == ".toml":  # the same structures in TOML's inline syntax
        text = (
            text.replace(": ", " = ", 1)
            .replace("{a: ", "{a = ")
            .replace("{name: synthetic, params: ", '{name = "synthetic", params = ')
            .replace("{knn: ", "{knn = ")
        )
    path = tmp_path / f"config{suffix}"
    path.write_text(text + "\n")
    result = runner.invoke(app, ["study", "-c", str(path), "--out", str(tmp_path / "s")])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: config file {path}") and words in line, line
    assert not (tmp_path / "s").exists()


def test_a_structure_nested_beyond_reason_in_python_is_one_line():
    _refused(
        {"dataset": {"name": "synthetic", "params": _nested(5000)}},
        f"config: field 'dataset.params.{'.'.join(['a'] * (MAX_DEPTH - 1))}'...: nested more",
    )


def test_the_deepest_fields_a_config_has_are_read():
    columns = {"psi_gyro_E": {"column": "elbow_angle", "unit": "deg"}}
    config = exogen.build_config(
        {
            "dataset": {"name": "folder", "params": {"path": "x", "columns": columns}},
            "tuning": {"grids": {"knn": {"n_neighbors": [3, 5]}}},
        }
    )
    assert config.tuning.grids["knn"]["n_neighbors"] == [3, 5]


@pytest.mark.parametrize(
    ("raw", "words"),
    [
        ({"algorithms": ["knn", "knn"]}, "field 'algorithms': 'knn' is named twice"),
        ({"algorithms": "ridge,knn,ridge"}, "field 'algorithms': 'ridge' is named twice"),
        (
            {"inputs": ["elbow_angle", "biceps_effort", "elbow_angle"]},
            "field 'inputs': 'elbow_angle' is named twice: a model would read one column as two",
        ),
        (
            {"tuning": {"grids": {"knn": {"n_neighbors": [3, 5, 3]}}}},
            "field 'tuning.grids': grid knn.n_neighbors: repeated candidate 3",
        ),
        (
            {"tuning": {"grids": {"mlp": {"hidden_layer_sizes": [[100], [50], [100]]}}}},
            "grid mlp.hidden_layer_sizes: repeated candidate [100]",
        ),
        ({"horizons": [5, 5]}, "field 'horizons': repeated values in [5, 5]"),
    ],
    ids=["algorithms", "algorithms as text", "inputs", "grid", "grid of lists", "horizons"],
)
def test_a_repeated_entry_of_a_list_field_is_refused(raw, words):
    _refused(raw, words)


@pytest.mark.parametrize(
    ("field", "words"),
    [
        ("participants", "field 'participants': repeated values in [1, 1]"),
        ("tasks", "field 'tasks'"),
    ],
)
def test_a_repeated_participant_or_task_is_refused_when_resolved(field, words):
    value = [1, 1] if field == "participants" else ["H", "H"]
    config = exogen.build_config({"dataset": {"name": "synthetic"}, field: value})
    with pytest.raises(ConfigError, match="repeated values") as caught:
        resolve_study(config)
    assert words in str(caught.value)


def test_a_tuning_grid_of_too_many_combinations_is_refused():
    grid = {"n_neighbors": list(range(1, 101)), "weight_power": [0.5 * i for i in range(11)]}
    _refused(
        {"tuning": {"grids": {"knn": grid}}},
        "grid knn has 1,100 combinations of candidates, above the bound of 1,000",
    )


def test_a_billion_bootstrap_resamples_are_refused():
    _refused(
        {"statistics": {"bootstrap": 10**9}},
        "field 'statistics.bootstrap': Input should be less than or equal to 100000",
    )


def test_a_repeated_entry_given_on_the_command_line_is_one_line(tmp_path: Path):
    result = runner.invoke(app, ["study", "-a", "ridge,ridge", "--out", str(tmp_path / "s")])
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert "'ridge' is named twice" in line
