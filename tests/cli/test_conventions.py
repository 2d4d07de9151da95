"""The conventions every command follows: --version, ``python -m exogen``, -q/-v, --json,
documented exit statuses, list flags given either way, and results that carry their
order and origin."""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import logging
import subprocess
import sys
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
import yaml
from rich.logging import RichHandler
from typer.main import get_command
from typer.testing import CliRunner

import exogen.experiments.sensitivity as sensitivity_module
import exogen.experiments.unseen_answer as main_job_module
from exogen.cli.main import app
from exogen.config.study import load_config
from exogen.errors import ExogenError
from exogen.kalman import unscented_kalman
from exogen.layout import StudyDir
from exogen.models.registry import model_names
from exogen.parquet import read_parquet
from exogen.results import read_results, results_metadata
from tests.cli.command_tree import leaf_commands

REPO = Path(__file__).resolve().parents[2]
#: the installed distribution's version, as pip recorded it from pyproject (dynamic version)
VERSION = importlib.metadata.version("exogen")
runner = CliRunner()


@pytest.fixture
def restore_logging():
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    yield
    root.handlers[:], root.level = handlers, level


# ---- --version, python -m exogen, --help -------------------------------------------------


def test_version_is_the_packages():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.stdout.strip() == f"exogen {VERSION}"


def test_python_dash_m_runs_the_command():
    result = subprocess.run(
        [sys.executable, "-m", "exogen", "--version"], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"exogen {VERSION}"


def test_help_documents_the_exit_statuses():
    result = runner.invoke(app, ["--help"], env={"COLUMNS": "200"})
    said = " ".join(result.stdout.split())
    for status in ("2 usage or config error", "3 data error", "4 a check failed", "130"):
        assert status in said


# ---- -q / -v -----------------------------------------------------------------------------


def test_every_command_takes_quiet_and_verbose():
    commands = leaf_commands(get_command(app))
    assert len(commands) >= 10  # models, study, report, sensitivity, data ...
    for name, command in commands.items():
        flags = {flag for param in command.params for flag in param.opts}
        assert {"-q", "--quiet", "-v", "--verbose"} <= flags, name


@pytest.mark.parametrize(
    ("flags", "level"),
    [([], logging.WARNING), (["-v"], logging.INFO), (["-vv"], logging.DEBUG), (["-q"], 40)],
)
def test_verbosity_sets_the_standard_logging_level(restore_logging, flags, level):
    result = runner.invoke(app, ["data", "info", "-d", "nope", *flags])
    assert result.exit_code == 2
    root = logging.getLogger()
    assert root.level == level
    assert [type(h) for h in root.handlers] == [RichHandler]


@pytest.mark.parametrize(
    ("flags", "said", "unsaid"),
    [
        ([], [], ["done in", "numpy"]),
        (["-v"], ["exogen info (dataset=synthetic", "done in"], ["numpy"]),
        (["-vv"], ["done in", "numpy", "scikit-learn"], []),
        (["-q"], [], ["done in", "numpy"]),
    ],
)
def test_each_v_says_more_and_q_says_nothing(restore_logging, flags, said, unsaid):
    result = runner.invoke(app, ["data", "info", "-d", "synthetic", *flags])
    assert result.exit_code == 0, result.output
    log = " ".join(result.stderr.split())
    assert all(text in log for text in said), log
    assert not any(text in log for text in unsaid), log


def test_an_error_stays_one_line_with_vv(restore_logging):
    result = runner.invoke(app, ["data", "info", "-d", "nope", "-vv"])
    assert result.exit_code == 2
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.startswith("error:")


def test_the_help_shows_v_as_a_counted_flag():
    result = runner.invoke(app, ["data", "info", "--help"], env={"COLUMNS": "200"})
    (line,) = [line for line in result.stdout.splitlines() if "--verbose" in line]
    assert "<int>" not in line and "takes no value" in " ".join(result.stdout.split())


# ---- exit statuses -----------------------------------------------------------------------


def test_a_usage_error_exits_2():
    result = runner.invoke(app, ["study", "--no-such-flag"])
    assert result.exit_code == 2


def test_a_data_error_exits_3(tmp_path):
    (tmp_path / "results.parquet").write_bytes(b"not a parquet file")
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 3
    assert "Traceback" not in result.output


def test_a_failed_quality_check_exits_4(tmp_path):
    broken = tmp_path / "participant1" / "Processed_data_H.csv"
    broken.parent.mkdir()
    broken.write_text("a,b\n1,2\n")
    assert runner.invoke(app, ["data", "quality", str(broken)]).exit_code == 4


def test_an_interrupted_study_exits_130_with_one_line_saying_it_resumes(monkeypatch, tmp_path):
    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    # an empty working folder: a finished main job in ./runs/paper (the README's first
    # command, in a clone) would be reused without running the job
    monkeypatch.chdir(tmp_path)

    monkeypatch.setattr(main_job_module, "run_main_job", interrupted)
    result = runner.invoke(app, ["study", "--no-progress"])
    assert result.exit_code == 130
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert "interrupted" in line and "resume" in line


def test_unscented_filter_without_filterpy_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "filterpy", None)
    monkeypatch.setitem(sys.modules, "filterpy.kalman", None)
    with pytest.raises(ExogenError, match=r"pip install 'exogen\[unscented\]'"):
        unscented_kalman([1.0, 2.0, 3.0])


# ---- list flags: -p 1,2 and -p 1 -p 2 ------------------------------------------------------


def captured_config(monkeypatch, module: Any, name: str, args: list[str]) -> Any:
    seen = []

    def capture(config: Any, *args: Any, **kwargs: Any) -> None:
        seen.append(config)
        raise KeyboardInterrupt  # stop before anything is run or printed

    monkeypatch.setattr(module, name, capture)
    assert runner.invoke(app, args).exit_code == 130
    return seen[0]


@pytest.mark.parametrize(
    "lists",
    [
        ["-p", "1,3", "-t", "H,LR", "-a", "knn,ridge"],
        ["-p", "1", "-p", "3", "-t", "H", "-t", "LR", "-a", "knn", "-a", "ridge"],
        ["-p", "1,3", "-t", "H", "-t", "LR", "-a", "knn", "-a", "ridge"],
    ],
)
def test_study_and_sensitivity_lists_either_way(monkeypatch, lists):
    study = captured_config(monkeypatch, main_job_module, "run_main_job", ["study", *lists])
    assert (study.participants, study.tasks) == ([1, 3], ["H", "LR"])
    assert list(study.algorithms) == ["knn", "ridge"]
    grid = captured_config(
        monkeypatch, sensitivity_module, "run_sensitivity", ["sensitivity", *lists]
    )
    assert (grid.base.participants, grid.base.tasks) == ([1, 3], ["H", "LR"])


def test_data_quality_lists_either_way(pearl):
    comma = runner.invoke(app, ["data", "quality", "--json", "-p", "1,3", "-t", "H,E"])
    repeated = runner.invoke(
        app, ["data", "quality", "--json", "-p", "1", "-p", "3", "-t", "H", "-t", "E"]
    )
    assert comma.exit_code == repeated.exit_code == 0
    records = json.loads(comma.stdout)
    assert records == json.loads(repeated.stdout)
    assert {r["participant"] for r in records} == {1, 3}
    assert {r["task"] for r in records} - {None} == {"H", "E"}


def test_a_participant_that_is_not_a_number_is_a_usage_error():
    result = runner.invoke(app, ["data", "quality", "-p", "1,x"])
    assert result.exit_code == 2 and "--participants" in result.stderr


# ---- --json --------------------------------------------------------------------------------


def test_models_json_lists_every_registered_model():
    result = runner.invoke(app, ["models", "--json"])
    assert result.exit_code == 0, result.output
    records = json.loads(result.stdout)
    assert [r["name"] for r in records] == list(model_names())
    assert {r["kind"] for r in records} <= {"regressor", "reference"}


def test_data_info_json_holds_the_published_counts(pearl):
    result = runner.invoke(app, ["data", "info", "--json"])
    assert result.exit_code == 0, result.output
    records = json.loads(result.stdout)
    assert len(records) == 18
    (p1_lr,) = [r for r in records if (r["participant"], r["task"]) == (1, "LR")]
    assert p1_lr == {
        "participant": 1,
        "task": "LR",
        "rows": 14798,
        "recordings": 2,
        "threshold_blocks": 76,
        "nan_rows": 2,
    }


# ---- a small study: --json, and results that carry their order and origin ---------------


@pytest.fixture(scope="module")
def small_study(tmp_path_factory) -> tuple[StudyDir, dict[str, Any]]:
    folder = tmp_path_factory.mktemp("conventions")
    config = folder / "study.yaml"
    dataset = {"participants": 1, "tasks": ["H", "LR"], "blocks": 12, "block_rows": 120}
    config.write_text(yaml.safe_dump({"dataset": {"name": "synthetic", "params": dataset}}))
    out = folder / "out"
    args = ["study", "-c", str(config), "-o", str(out), "-j", "1", "-q", "--json"]
    result = runner.invoke(app, [*args, "-t", "LR,H", "-a", "ridge", "-a", "knn"])
    assert result.exit_code == 0, result.output
    return StudyDir(out), json.loads(result.stdout)


def test_study_json_is_the_summary_file(small_study):
    folder, printed = small_study
    assert printed == json.loads(folder.summary_json.read_text())
    assert [row["algorithm"] for row in printed["algorithms"]] != []


def test_results_hold_tasks_and_algorithms_in_the_studys_order(small_study):
    folder, _ = small_study
    raw = read_parquet(folder.results)
    for column, order in (("home_task", ["LR", "H"]), ("test_task", ["LR", "H"])):
        assert raw[column].dtype == pd.CategoricalDtype(order, ordered=True)
    assert raw["algorithm"].dtype == pd.CategoricalDtype(["ridge", "knn"], ordered=True)
    tuning = read_parquet(folder.tuning_parquet)
    assert list(tuning["home_task"].cat.categories) == ["LR", "H"]
    csv = pd.read_csv(folder.tuning)
    pd.testing.assert_frame_equal(
        tuning.astype({"algorithm": str, "home_task": str}), csv, check_dtype=False
    )


def test_results_record_the_config_hash_and_version(small_study):
    folder, _ = small_study
    written = load_config(folder.config)  # the config the folder says it ran
    expected = hashlib.sha256(written.model_dump_json().encode()).hexdigest()
    metadata = results_metadata(folder.results)
    assert metadata == {
        "config_sha256": expected,
        "exogen_version": VERSION,
        "tasks": ["LR", "H"],
        "algorithms": ["ridge", "knn"],
    }


def test_read_results_gives_the_same_table_for_old_and_new_files(small_study, tmp_path):
    folder, _ = small_study
    new = read_results(folder.results)
    old_style = read_parquet(folder.results).astype(
        {"home_task": str, "test_task": str, "algorithm": str}
    )
    old_style.to_parquet(tmp_path / "old.parquet", index=False)
    pd.testing.assert_frame_equal(new, read_results(tmp_path / "old.parquet"))
    assert not any(isinstance(t, pd.CategoricalDtype) for t in new.dtypes)
    assert results_metadata(tmp_path / "old.parquet") == {
        "config_sha256": None,
        "exogen_version": None,
        "tasks": None,
        "algorithms": None,
    }
