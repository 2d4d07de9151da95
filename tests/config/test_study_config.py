"""The study config: presets, file formats, and errors that name the field and what is valid."""

from __future__ import annotations

import re
from typing import get_args

import pytest
import yaml
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.parts import SelectionConfig
from exogen.config.run_options import RunOptions
from exogen.config.study import (
    CHOICE_FIELDS,
    PRESETS,
    StudyConfig,
    build_config,
    build_run_options,
    config_yaml,
    load_config,
    load_run_options,
)
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study
from exogen.experiments.study import run_study
from exogen.samples import SELECTIONS, TARGETS
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

SOURCE = PairsSource(n_pairs=40)
REGISTRY = FakeRegistry()


def test_paper_preset_is_the_default_and_labelled_as_our_interpretation():
    config = build_config({})
    assert config.preset == "paper"
    assert config.selection.kind == "averaged_trials"
    assert (config.selection.n_trials, config.selection.length) == (4, 250)
    assert (config.target, config.folds, config.r2_averaging) == (
        "forward_delta",
        "contiguous",
        "uniform",
    )
    assert len(config.input_columns) == 12 and config.n_folds == 5
    assert config.max_train_samples == {}
    assert "OUR INTERPRETATION" in config.label()
    assert config_yaml(config, RunOptions()).startswith("# preset 'paper': OUR INTERPRETATION")
    options = build_run_options({})
    assert str(options.output_dir(config)) == "runs/paper"
    assert options.unit_store_dir(config) == options.output_dir(config) / "units"


def test_full_preset_cuts_nothing_and_names_its_approximations():
    config = build_config({"preset": "full"})
    assert config.selection.kind == "all"
    assert config.max_train_samples == {}
    assert config.approximations == {"svr": "svr_nystroem", "gpr": "gpr_sparse"}
    assert config.overrides() == {}
    assert "svr_nystroem and gpr_sparse" in config.label()


def test_explicit_values_win_over_the_preset_and_are_labelled():
    config = build_config({"preset": "full", "approximations": {}, "target": "next_all"})
    assert config.approximations == {} and config.target == "next_all"
    assert config.overrides() == {"target": "next_all", "approximations": {}}
    assert "overridden: target=next_all" in config.label()
    partial = build_config({"selection": {"length": 100}})
    assert partial.selection.kind == "averaged_trials" and partial.selection.length == 100


def test_yaml_and_toml_give_the_same_config(tmp_path):
    yaml_file = tmp_path / "study.yaml"
    yaml_file.write_text(
        "preset: full\nalgorithms:\n  knn: {n_neighbors: 7}\n  xgboost: {}\n"
        "selection: {kind: subsample, n: 500}\nparticipants: [1, 2]\nseed: 3\n"
    )
    toml_file = tmp_path / "study.toml"
    toml_file.write_text(
        'preset = "full"\nparticipants = [1, 2]\nseed = 3\n'
        "[algorithms.knn]\nn_neighbors = 7\n[algorithms.xgboost]\n"
        '[selection]\nkind = "subsample"\nn = 500\n'
    )
    assert load_config(yaml_file) == load_config(toml_file)
    assert load_config(yaml_file).algorithms == {"knn": {"n_neighbors": 7}, "xgboost": {}}
    assert load_config(yaml_file, {"seed": 9}).seed == 9


def test_a_written_config_reads_back_identically(tmp_path):
    config = build_config({"preset": "full", "algorithms": ["knn"], "tasks": ["H"], "seed": 5})
    options = RunOptions(n_jobs=2, out=tmp_path / "study", csv=True)
    path = tmp_path / "config.yaml"
    path.write_text(config_yaml(config, options))
    assert load_config(path) == config
    assert load_run_options(path) == options


def test_run_options_are_not_part_of_the_science():
    raw = {"seed": 4, "n_jobs": 2, "out": "runs/x", "backend": "dask", "csv": True}
    assert build_config(raw) == build_config({"seed": 4})
    assert build_run_options(raw) == RunOptions(n_jobs=2, out="runs/x", backend="dask", csv=True)
    assert set(RunOptions.model_fields).isdisjoint(StudyConfig.model_fields)


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"folds": "random"}, "field 'folds': unknown fold mode 'random'; valid: 'contig"),
        ({"r2_averaging": "median"}, "'uniform' or 'variance_weighted'"),
        ({"target": "x"}, "field 'target'.*'forward_delta'.*'next_all' or 'delta_all'"),
        ({"selection": {"kind": "some"}}, "field 'selection.kind'.*'averaged_trials'"),
        ({"selection": {"kind": "subsample"}}, "field 'selection'.*needs n"),
        ({"inputs": "mine"}, "field 'inputs': unknown input set 'mine'; valid: paper, no_int"),
        ({"inputs": ["elbow_angle", "knee"]}, "unknown input column 'knee'; valid: elbow_angle"),
        ({"preset": "fast"}, "field 'preset': unknown preset 'fast'; valid: paper, full"),
        ({"n_folds": 1}, "field 'n_folds'"),
        ({"max_train_samples": {"gpr": 1}}, "field 'max_train_samples'.*at least 2 samples, got 1"),
        ({"seeds": 1}, "field 'seeds' is not a config field; valid: preset, dataset,"),
        ({"selection": {"size": 3}}, "field 'selection.size'.*valid: kind, n_trials, length, n"),
        ({"tuning": {"grids": {"lwpr": {"init_D": []}}}}, "field 'tuning.grids'.*no candidate"),
        ({"participants": []}, "field 'participants': must not be empty"),
    ],
)
def test_value_errors_name_the_field_and_what_is_valid(raw, expected):
    with pytest.raises(ConfigError, match=expected):
        build_config(raw)


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"backend": "ray"}, "field 'backend': Input should be 'joblib' or 'dask'"),
        ({"n_jobs": 0}, "field 'n_jobs'.*-1 for every CPU"),
        ({"jobs": 2}, "field 'jobs' is not a config field; valid: preset, .*, n_jobs, backend"),
    ],
)
def test_run_option_errors_name_the_field_and_what_is_valid(raw, expected):
    with pytest.raises(ConfigError, match=expected):
        build_run_options(raw)


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"algorithms": ["knn", "boost"]}, "field 'algorithms'.*'boost'; valid: ridge, knn"),
        ({"algorithms": {"knn": {"k": 3}}}, "field 'algorithms.knn'.*bad parameters"),
        ({"participants": [1, 4]}, "field 'participants': 4 is not in the dataset; valid: 1"),
        ({"tasks": ["A", "Z"]}, "field 'tasks': 'Z' is not in the dataset; valid: A, B, C"),
        ({"max_train_samples": {"gp": 5}}, "field 'max_train_samples'.*'gp'; valid: ridge"),
        ({"tuning": {"grids": {"knn": {"leaf": [1]}}}}, "field 'tuning.grids.knn'"),
    ],
)
def test_name_errors_name_the_field_and_what_is_valid(raw, expected):
    with pytest.raises(ConfigError, match=expected):
        resolve_study(build_config(raw), dataset=SOURCE, registry=REGISTRY)


def test_unknown_dataset_names_the_field():
    with pytest.raises(ConfigError, match=r"field 'dataset\.name'.*'nope'; valid: pearl-myopro"):
        resolve_study(build_config({"dataset": {"name": "nope"}}), registry=REGISTRY)


def test_config_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("folds: random\n")
    with pytest.raises(ConfigError, match=f"config file {bad}: field 'folds'"):
        load_config(bad)
    other = tmp_path / "study.json"
    other.write_text("{}")
    with pytest.raises(ConfigError, match=re.escape("unknown format; valid: .yaml, .yml, .toml")):
        load_config(other)
    with pytest.raises(ConfigError, match=r"missing\.yaml: no such file"):
        load_config(tmp_path / "missing.yaml")


def test_cli_prints_config_errors_without_traceback_and_exits_2(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"folds": "random"}))
    result = CliRunner().invoke(app, ["study", "--config", str(config)])
    assert result.exit_code == 2
    assert "field 'folds'" in result.output and "Traceback" not in result.output
    result = CliRunner().invoke(app, ["study", "--preset", "fast"])
    assert result.exit_code == 2 and "valid: paper, full" in result.output


def test_the_config_offers_exactly_the_targets_and_selections_of_exogen_samples():
    fields = StudyConfig.model_fields
    assert set(get_args(fields["target"].annotation)) == set(TARGETS)
    assert set(get_args(SelectionConfig.model_fields["kind"].annotation)) == set(SELECTIONS)


def test_presets_differ_only_in_selection_approximations_and_the_references():
    paper, full = build_config({"preset": "paper"}), build_config({"preset": "full"})
    differing = {k for k in CHOICE_FIELDS if getattr(paper, k) != getattr(full, k)}
    assert differing == {"selection", "approximations", "references", "reference_start"}
    # preset paper is the StudyConfig defaults with the naive references beside the models
    # and the unseen-task answer of the main job
    assert set(PRESETS["paper"]) == {"references", "reference_start", "unseen_answer"}
    assert paper.references == ["zero_delta", "same_step"] and paper.reference_start == "at_rest"
    assert build_config({"target": "next_state"}).references == []  # they step aside


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ({"history": -1}, "field 'history': Input should be greater than or equal to 0"),
        ({"history": 1.5}, "field 'history': Input should be a valid integer"),
        ({"history": "2"}, "field 'history': Input should be a valid integer"),
        ({"history": True}, "field 'history': Input should be a valid integer"),
        ({"horizons": [0, 5]}, r"field 'horizons\.0': Input should be greater than or equal to 1"),
        ({"horizons": [5, 5]}, "field 'horizons': repeated values"),
        ({"horizons": []}, "field 'horizons'"),
        ({"prediction": ["later"]}, "field 'prediction.0': Input should be 'direct' or 'rollout'"),
        ({"references": ["mean"]}, "field 'references.0': Input should be 'zero_delta' or"),
        (
            {"prediction": ["rollout"], "selection": {"kind": "all"}, "target": "next_state"},
            "field 'prediction': 'rollout' needs target 'forward_delta'",
        ),
        ({"prediction": ["rollout"]}, "field 'prediction': 'rollout' needs consecutive"),
        (
            {"prediction": ["rollout"], "selection": {"kind": "all"}, "folds": "shuffled"},
            "field 'prediction': 'rollout' .* folds must be 'contiguous'",
        ),
        ({"target": "next_all", "references": ["same_step"]}, "field 'references'.*delta_all"),
        ({"target": "backward_delta", "horizons": [1, 5]}, "field 'target': 'backward_delta'"),
    ],
)
def test_forecasting_errors_name_the_field_and_what_is_valid(raw, expected):
    with pytest.raises(ConfigError, match=expected):
        build_config(raw)


def test_preset_forecast_is_every_sample_with_history_horizons_and_references():
    config = build_config({"preset": "forecast"})
    assert (config.selection.kind, config.history, config.horizons) == ("all", 2, [1, 5, 10, 20])
    assert config.prediction == ["direct", "rollout"] and config.target == "forward_delta"
    assert config.references == ["zero_delta", "same_step"] and config.folds == "contiguous"
    assert config.max_train_samples and config.max_test_samples  # stated restrictions


def test_a_history_longer_than_every_block_is_an_error_before_anything_is_written(tmp_path):
    out = tmp_path / "study"
    raw = {"selection": {"kind": "all"}, "algorithms": ["ridge"], "history": 3, "out": str(out)}
    with pytest.raises(ConfigError, match="fields 'history', 'horizons': participant 1, task A"):
        run_study(build_config(raw), build_run_options(raw), dataset=SOURCE, registry=REGISTRY)
    assert not out.exists()  # PairsSource blocks hold 2 rows: no row has 3 before it


def test_cli_forecasting_error_is_one_line_and_exit_2(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"horizons": [0]}))
    result = CliRunner().invoke(app, ["study", "--config", str(config), "--out", str(tmp_path)])
    assert result.exit_code == 2 and "field 'horizons.0'" in result.output
    assert "Traceback" not in result.output and list(tmp_path.iterdir()) == [config]
