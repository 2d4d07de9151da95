"""``exogen study --history --horizons --references --training --backend``: each flag is
the config field of the same name (a study given the flags resolves to the same config as
one given a file with those fields), wins over a config file, and a bad value is refused
before anything runs: exit 2, one line naming the flag, the field and the valid values."""

from __future__ import annotations

from pathlib import Path
from typing import get_args

import pytest
import yaml
from typer.testing import CliRunner

import exogen.experiments.unseen_answer
from exogen.cli import field_flags
from exogen.cli.main import app
from exogen.config.run_options import RunOptions
from exogen.config.study import Reference
from exogen.training.registry import training_kinds

runner = CliRunner()
SYNTHETIC = {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}


@pytest.fixture
def resolved(monkeypatch) -> list:
    """The (config, options) each ``exogen study`` run would start with; nothing runs."""
    calls: list = []

    def record(config, options, **kwargs):
        calls.append((config, options))
        raise SystemExit(0)

    monkeypatch.setattr(exogen.experiments.unseen_answer, "run_main_job", record)
    return calls


def study(tmp_path: Path, fields: dict, *flags: str):
    """``exogen study --config FILE`` of the synthetic dataset plus ``fields``."""
    tmp_path.mkdir(exist_ok=True)
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"dataset": SYNTHETIC, **fields}), encoding="utf-8")
    out = tmp_path / "out"
    return runner.invoke(app, ["study", "-c", str(config), "-o", str(out), *flags])


FIELDS = {
    "history": 2,
    "horizons": [1, 5, 10],
    "references": ["zero_delta", "same_step"],
    "training": {"kind": "leave_one_task_out"},
    "backend": "joblib",
}
FLAGS = (
    *("--history", "2", "--horizons", "1,5", "--horizons", "10"),
    *("--references", "zero_delta,same_step", "--training", "leave_one_task_out"),
    *("--backend", "joblib"),
)


def test_the_flags_give_the_config_that_the_fields_give(tmp_path, resolved):
    study(tmp_path / "file", FIELDS)
    study(tmp_path / "flags", {}, *FLAGS)
    (file_config, file_options), (flag_config, flag_options) = resolved
    assert flag_config == file_config
    assert flag_options.backend == file_options.backend == "joblib"
    assert flag_config.history == 2 and flag_config.horizons == [1, 5, 10]
    assert flag_config.training.kind == "leave_one_task_out"


def test_the_flags_win_over_the_config_file(tmp_path, resolved):
    fields = {
        "history": 3,
        "horizons": [20],
        "references": ["zero_delta"],
        "training": {"kind": "subsets", "sizes": [2]},
        "backend": "dask",
    }
    study(tmp_path, fields, *FLAGS)
    ((config, options),) = resolved
    assert config.history == 2 and config.horizons == [1, 5, 10]
    assert config.references == ["zero_delta", "same_step"]
    assert config.training.kind == "leave_one_task_out"  # the file's sizes are not kept
    assert options.backend == "joblib"


def test_an_empty_references_flag_turns_the_presets_references_off(tmp_path, resolved):
    study(tmp_path, {"preset": "forecast"}, "--references", "")
    ((config, _),) = resolved
    assert config.references == []
    assert config.history == 2  # the rest of the preset stays


NEXT_STATE = {"target": "next_state"}


@pytest.mark.parametrize(
    ("fields", "flags", "expected"),
    [
        (
            {},
            ("--history", "-1"),
            "--history: Input should be greater than or equal to 0 (got -1) "
            "(config field 'history')",
        ),
        (
            {},
            ("--horizons", "1,0"),
            "--horizons: Input should be greater than or equal to 1 (got 0)",
        ),
        ({}, ("--horizons", "1,five"), "--horizons: integers expected, got 1, five"),
        (
            {},
            ("--references", "same_stp"),
            "--references: Input should be 'zero_delta' or 'same_step' (got 'same_stp')",
        ),
        (
            {},
            ("--training", "subset"),
            "--training: 'subset' is not a training kind; valid: single, subsets, "
            "leave_one_task_out, cross_participant, few_shot (config field 'training.kind')",
        ),
        (
            {},
            ("--backend", "ray"),
            "--backend: Input should be 'joblib' or 'dask' (got 'ray')",
        ),
        # checks across fields, made when the whole config is built, as for a file
        ({}, ("--horizons", "5,5"), "field 'horizons': repeated values in [5, 5]"),
        (
            NEXT_STATE,
            ("--references", "same_step"),
            "field 'references': ['same_step'] extrapolate forward deltas",
        ),
    ],
    ids=[
        "history",
        "horizon",
        "not a number",
        "reference",
        "training",
        "backend",
        "twice",
        "target",
    ],
)
def test_a_bad_flag_is_one_line_naming_it_and_nothing_runs(
    tmp_path, resolved, fields, flags, expected
):
    result = study(tmp_path, fields, *flags)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and result.stdout == ""
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("error: ") and expected in line
    assert resolved == [] and not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("flag", "choices"),
    [
        (field_flags.REFERENCES_FLAG, get_args(Reference)),
        (field_flags.TRAINING_FLAG, tuple(training_kinds())),
        (field_flags.BACKEND_FLAG, get_args(RunOptions.model_fields["backend"].annotation)),
    ],
    ids=["references", "training", "backend"],
)
def test_the_help_names_every_valid_value(flag, choices):
    assert all(choice in flag.help for choice in choices), flag.help
