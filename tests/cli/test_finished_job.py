"""``exogen study`` rerun on the folder of the same job finished (``OUT/finished.json``):
it prints what a rerun that reuses every unit prints, with its own unit count and wall
time, and neither computes nor writes anything; anything that decides an output (a field,
the data, exogen's code, a library, an edited output) runs the job again."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.datasets import resolve_dataset
from exogen.experiments import finished_job
from tests.imports import loaded_by

runner = CliRunner()
#: the small synthetic main job (tests/experiments/test_main_job.py's)
SMALL = {
    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    "algorithms": ["ridge"],
    "tasks": ["H", "V", "E"],
}


def study(config: Path, out: Path) -> tuple[list[str], str]:
    """stdout's lines and stderr of ``exogen study -c CONFIG --out OUT`` (exit 0)."""
    result = runner.invoke(app, ["study", "-c", str(config), "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    return result.stdout.splitlines(), result.stderr


def files_as_they_are(out: Path) -> dict[str, tuple[int, bytes]]:
    """Every file under ``out`` (units included) with its modification time and bytes."""
    return {
        path.relative_to(out).as_posix(): (path.stat().st_mtime_ns, path.read_bytes())
        for path in sorted(out.rglob("*"))
        if path.is_file()
    }


def without_wall_time(lines: list[str]) -> list[str]:
    return [line.split("; wall time")[0] for line in lines]


@pytest.fixture(scope="module")
def job(tmp_path_factory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("finished")
    config = root / "study.yaml"
    config.write_text(yaml.safe_dump(SMALL))
    study(config, root / "job")
    return config, root / "job"


def test_a_rerun_of_the_finished_job_prints_the_same_and_touches_nothing(job):
    config, out = job
    (out / finished_job.RECORD).unlink()  # a rerun that reads every unit, as before
    reused, _ = study(config, out)
    assert "Units: 0 computed" in "\n".join(reused)
    assert (out / finished_job.RECORD).is_file()
    before = files_as_they_are(out)
    finished, stderr = study(config, out)
    assert "Finished already" in stderr
    assert without_wall_time(finished) == without_wall_time(reused)
    assert files_as_they_are(out) == before


def test_an_edited_output_runs_the_job_again_and_restores_it(job):
    config, out = job
    summary = out / "summary.md"
    original = summary.read_bytes()
    summary.write_bytes(original + b"\nedited by hand\n")
    _, stderr = study(config, out)
    assert "Finished already" not in stderr
    rewritten = summary.read_text(encoding="utf-8").splitlines()
    assert without_wall_time(rewritten) == without_wall_time(original.decode().splitlines())


def test_another_config_in_the_same_folder_is_not_the_finished_job(job, tmp_path):
    config, out = job
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({**SMALL, "seed": 1}))
    result = runner.invoke(app, ["study", "-c", str(other), "--out", str(out), "--no-progress"])
    assert "Finished already" not in result.stderr
    assert result.exit_code == 2  # a study of another config in OUT is refused, as before
    _, stderr = study(config, out)
    assert "Finished already" in stderr  # and the refused run left the job finished


def test_the_key_changes_with_each_thing_that_decides_an_output(tmp_path, monkeypatch):
    config = exogen.build_config(SMALL)
    options = exogen.RunOptions(out=tmp_path / "job", n_jobs=1)
    source = resolve_dataset(config.dataset.name, config.dataset.params)
    base = finished_job.job_key(config, options, source)
    more_jobs = exogen.RunOptions(out=tmp_path / "job", n_jobs=2)
    assert finished_job.job_key(config, more_jobs, source) == base  # workers change no number
    seeded = exogen.build_config({**SMALL, "seed": 1})
    other_data = resolve_dataset("synthetic", {"participants": 1, "blocks": 3})
    changed = [
        finished_job.job_key(seeded, options, source),
        finished_job.job_key(config, options.model_copy(update={"csv": True}), source),
        finished_job.job_key(config, options.model_copy(update={"out": tmp_path / "b"}), source),
        finished_job.job_key(config, options, other_data),
    ]
    monkeypatch.setattr(finished_job, "installed_code_identity", lambda roots: "other code")
    changed.append(finished_job.job_key(config, options, source))
    monkeypatch.undo()
    monkeypatch.setattr(finished_job, "library_versions", lambda: {"numpy": "0.0"})
    changed.append(finished_job.job_key(config, options, source))
    assert len({base, *changed}) == len(changed) + 1


def test_the_finished_job_loads_no_model_library(job):
    # the rerun's whole cost is then Python, pandas, pydantic and the command line
    config, out = job
    code = (
        "from typer.testing import CliRunner; from exogen.cli.main import app\n"
        f"r = CliRunner().invoke(app, ['study', '-c', {str(config)!r}, '--out', {str(out)!r}])\n"
        "assert r.exit_code == 0 and 'Finished already' in r.stderr, r.output"
    )
    assert loaded_by(code, ["sklearn", "xgboost", "matplotlib", "scipy.stats"]) == []
