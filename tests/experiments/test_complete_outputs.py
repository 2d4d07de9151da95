"""A folder of outputs is replaced only when the new one is complete: a report that fails,
is interrupted (SIGINT) or killed (SIGTERM) half-way leaves the previous report byte for
byte; so does a plan, and a sensitivity grid's tables (``exogen.atomic``)."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from exogen.atomic import replace_folder_atomically
from exogen.cli.main import app
from exogen.parquet import read_parquet, write_parquet
from exogen.report import build_report
from exogen.report.writer import ReportWriter
from tests.files import hashes

REPO = Path(__file__).resolve().parents[2]
runner = CliRunner()


def one_error_line(result) -> str:
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    return lines[0]


@pytest.fixture(scope="module")
def reported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small synthetic study (one participant, two blocks, two algorithms) and its
    report, made once."""
    root = tmp_path_factory.mktemp("reported")
    config = root / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
                "algorithms": ["ridge", "knn"],
                "n_jobs": 1,
            }
        )
    )
    study = root / "study"
    result = runner.invoke(app, ["study", "-c", str(config), "--out", str(study), "-q"])
    assert result.exit_code == 0, result.output
    build_report(study)
    return study


@pytest.fixture
def study(reported: Path, tmp_path: Path) -> Path:
    """A copy of the reported study, to damage."""
    copy = tmp_path / "study"
    shutil.copytree(reported, copy, ignore=shutil.ignore_patterns("units"))
    return copy


def test_a_failing_analysis_leaves_the_old_report_whole(study, monkeypatch):
    before = hashes(study / "report")
    assert len(before) > 50  # a whole report: pages, figures, tables
    calls = []
    table = ReportWriter.table

    def failing(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 6:  # the middle of the report: tables and figures written
            raise RuntimeError("an analysis failed")
        return table(self, *args, **kwargs)

    monkeypatch.setattr(ReportWriter, "table", failing)
    with pytest.raises(RuntimeError, match="an analysis failed"):
        build_report(study)
    assert hashes(study / "report") == before
    assert sorted(p.name for p in study.iterdir() if p.name.startswith(".report")) == []


def _report_process(study: Path) -> subprocess.Popen:
    env = os.environ | {"PYTHONPATH": str(REPO / "src"), "MPLBACKEND": "Agg"}
    return subprocess.Popen(
        [sys.executable, "-m", "exogen", "report", str(study)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        # a shell's background job ignores SIGINT, and its children inherit that: restore
        # the default, so that Python turns SIGINT into KeyboardInterrupt as on a terminal
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _staged_files(study: Path) -> int:
    return sum(1 for p in study.glob(".report.*.tmp") for f in p.rglob("*") if f.is_file())


@pytest.mark.parametrize(
    ("sent", "after_files"),
    [(signal.SIGINT, 1), (signal.SIGTERM, 1), (signal.SIGINT, 30), (signal.SIGTERM, 30)],
)
def test_an_interrupted_or_killed_report_leaves_the_old_one_whole(study, sent, after_files):
    """The signal arrives once the new report has ``after_files`` files (its first, or
    about a third of them); the old report is unchanged, and what the killed run left
    is removed by the next report."""
    before = hashes(study / "report")
    process = _report_process(study)
    deadline = time.monotonic() + 60
    while _staged_files(study) < after_files and process.poll() is None:
        assert time.monotonic() < deadline, "the report never started writing"
        time.sleep(0.02)
    assert process.poll() is None, process.communicate()
    process.send_signal(sent)
    _, stderr = process.communicate(timeout=60)
    # SIGTERM too runs every ``finally`` (exogen.cli.common.Terminated), then exits 143
    status, line = (130, "interrupted") if sent == signal.SIGINT else (143, "terminated")
    assert process.returncode == status
    assert stderr.decode().strip() == line
    assert list(study.glob(".report.*")) == []  # cleaned up on the way out
    assert hashes(study / "report") == before
    with pytest.raises(RuntimeError), replace_folder_atomically(study / "report"):
        raise RuntimeError  # the next writer of the folder clears the dead one's files
    assert list(study.glob(".report.*")) == []
    assert hashes(study / "report") == before


def test_nan_scores_are_refused_before_the_old_report_is_touched(study):
    before = hashes(study / "report")
    table = read_parquet(study / "results.parquet")
    table.loc[table["metric"] == "r2", "value"] = float("nan")
    write_parquet(table, study / "results.parquet")
    result = runner.invoke(app, ["report", str(study)])
    assert result.exit_code == 3
    assert "NaN r2 value" in one_error_line(result)
    assert "results.parquet" in result.output
    assert hashes(study / "report") == before


def test_the_swap_keeps_other_entries_when_asked(tmp_path):
    """``whole=False`` (a sensitivity grid): the built files replace theirs, a variant
    folder beside them stays; until the block ends the old files are there."""
    folder = tmp_path / "grid"
    (folder / "variant").mkdir(parents=True)
    (folder / "variant" / "results.parquet").write_bytes(b"variant")
    (folder / "table.csv").write_bytes(b"old")
    with replace_folder_atomically(folder, whole=False) as building:
        (building / "table.csv").write_bytes(b"new")
        assert (folder / "table.csv").read_bytes() == b"old"
    assert (folder / "table.csv").read_bytes() == b"new"
    assert (folder / "variant" / "results.parquet").read_bytes() == b"variant"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid"]


def test_an_error_in_the_block_leaves_the_old_folder(tmp_path):
    folder = tmp_path / "plan"
    folder.mkdir()
    (folder / "plan.json").write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), replace_folder_atomically(folder) as building:
        (building / "plan.json").write_bytes(b"new")
        raise KeyboardInterrupt
    assert hashes(folder) == {"plan.json": hashlib.sha256(b"old").hexdigest()}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]


def _cut(path: Path) -> None:
    """The file cut to half its length, as a killed copy or a full disk leaves it."""
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _plan_cut(study: Path) -> Path:
    (study / "plan").mkdir()
    shutil.copy(study / "results.parquet", study / "plan" / "plan.parquet")
    _cut(study / "plan" / "plan.parquet")
    return study / "plan" / "plan.parquet"


def _replace_report_with_a_file(study: Path) -> Path:
    shutil.rmtree(study / "report")
    (study / "report").write_text("not a folder")
    return study / "report"


def _foreign_results(study: Path) -> Path:
    shutil.copy(study / "trials.parquet", study / "results.parquet")
    return study / "results.parquet"


def _cut_file(name: str):
    def damage(study: Path) -> Path:
        _cut(study / name)
        return study / name

    return damage


def _cut_config(study: Path) -> Path:
    """config.yaml cut inside a flow mapping (a cut at a line end may read as a shorter
    config: only a checksum could tell)."""
    path = study / "config.yaml"
    text = path.read_text(encoding="utf-8")
    path.write_text(text[: text.index("ridge: {") + len("ridge: {")], encoding="utf-8")
    return path


DAMAGED = {
    "results.parquet cut short": (_cut_file("results.parquet"), "not a readable Parquet file"),
    "plan.parquet cut short": (_plan_cut, "not a readable Parquet file"),
    "results.parquet of another table": (_foreign_results, "not a results table of exogen"),
    "report/ is a file": (_replace_report_with_a_file, "is not a folder of exogen's outputs"),
    "summary.json cut short": (_cut_file("summary.json"), "not valid JSON"),
    "config.yaml cut short": (_cut_config, "not valid YAML"),
}


@pytest.mark.parametrize(("damage", "words"), DAMAGED.values(), ids=DAMAGED.keys())
def test_a_damaged_study_file_is_one_line_exit_3_and_nothing_changes(study, damage, words):
    victim = damage(study)
    before = hashes(study)
    result = runner.invoke(app, ["report", str(study)])
    assert result.exit_code == 3, result.output
    line = one_error_line(result)
    assert line.startswith(f"error: file {victim}") and words in line, line
    assert hashes(study) == before
    assert sorted(p.name for p in study.iterdir() if p.name.startswith(".")) == [".exogen.lock"]


# ---- a plan and a sensitivity grid ------------------------------------------------------


def test_a_failing_plan_leaves_the_previous_plan_whole(tmp_path, monkeypatch):
    from exogen.experiments import planning
    from tests.evaluation.study_fakes import FakeRegistry, PairsSource
    from tests.experiments.plan_configs import plan_config

    source = PairsSource(n_pairs=150, participants=(1, 2))
    planning.run_plan(plan_config(tmp_path), dataset=source, registry=FakeRegistry())
    before = hashes(tmp_path / "plan")
    assert "plan.json" in before

    def failing(*args, **kwargs):
        raise RuntimeError("the figure failed")

    monkeypatch.setattr(planning, "save_figure", failing)
    with pytest.raises(RuntimeError, match="the figure failed"):
        planning.run_plan(plan_config(tmp_path), dataset=source, registry=FakeRegistry())
    assert hashes(tmp_path / "plan") == before
    assert not list(tmp_path.glob(".plan.*"))


def test_an_interrupted_grid_leaves_the_previous_tables_whole(tmp_path, monkeypatch):
    from exogen.experiments import sensitivity
    from tests.evaluation.sensitivity_fakes import DriftSource, small_config
    from tests.evaluation.study_fakes import FakeRegistry

    config = small_config(tmp_path / "out")
    sensitivity.run_sensitivity(config, dataset=DriftSource(), registry=FakeRegistry())
    grid = tmp_path / "out" / "sensitivity"
    tables = {name for name in hashes(grid) if "/" not in name}
    assert len(tables) == 10
    before = hashes(grid)
    calls = []
    run_study = sensitivity.run_study

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:  # the second variant: Ctrl-C
            raise KeyboardInterrupt
        return run_study(*args, **kwargs)

    monkeypatch.setattr(sensitivity, "run_study", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sensitivity.run_sensitivity(config, dataset=DriftSource(), registry=FakeRegistry())
    assert hashes(grid) == before
