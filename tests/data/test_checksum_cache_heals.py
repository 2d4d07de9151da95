"""The folder datasets' checksum cache heals: an entry whose checksum is not the file's
(one character of the cache edited, or a recording edited and its modification time put
back) is rebuilt from the bytes read and named in a warning, where it gave "the file
changed after its checksum was taken" on every run; a malformed entry or a cache that is
not JSON is rebuilt and named too. The provenance (and so every unit key) holds the
file's true checksum, and a study rerun after such an edit computes its units again."""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.folder import FolderDataset
from exogen.data.folder.checksums import CACHE_FILE
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.errors import DataError
from tests.data.folder_helpers import processed_folder, ridge_study

RECORDING = Path("participant1") / "Processed_data_H.csv"


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache" / CACHE_FILE


@pytest.fixture
def root(tmp_path, cache) -> Path:
    """A folder whose checksums are in the cache (one dataset opened and read)."""
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    FolderDataset(root).load_task(1, "H")
    assert cache.is_file()
    return root


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def edit_cache(cache: Path, path: Path, **fields: object) -> None:
    entries = json.loads(cache.read_text())
    entries[str(path.resolve())].update(fields)
    cache.write_text(json.dumps(entries))


def healed(root: Path, cache: Path, caplog, words: str, whole: bool = False) -> pd.DataFrame:
    """Load the task: it loads, one warning holds ``words`` and names the cache and the
    file (only the cache when it is damaged ``whole``), and the cache and the provenance
    hold the file's true checksum."""
    path = root / RECORDING
    dataset = FolderDataset(root)
    with caplog.at_level(logging.WARNING, logger="exogen"):
        frame = dataset.load_task(1, "H")
    (record,) = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert words in record.getMessage() and str(cache) in record.getMessage()
    assert whole or str(path) in record.getMessage()
    assert json.loads(cache.read_text())[str(path.resolve())]["sha256"] == sha256(path)
    assert dataset.provenance()["sha256"][RECORDING.as_posix()] == sha256(path)
    return frame


def test_one_edited_character_of_a_cached_checksum_is_rebuilt_and_named(root, cache, caplog):
    path = root / RECORDING
    truth = sha256(path)
    wrong = ("0" if truth[0] != "0" else "1") + truth[1:]
    edit_cache(cache, path, sha256=wrong)
    healed(root, cache, caplog, "did not match the file (the cache damaged, or the file edited")


def test_a_recording_edited_with_its_modification_time_put_back_is_read_as_it_is_now(
    root, cache, caplog
):
    path = root / RECORDING
    stat = path.stat()
    raw = pd.read_csv(path, index_col=0)
    before = float(raw.loc[3, "Bi_cl_effort"])
    raw.loc[3, "Bi_cl_effort"] = before + 1.0
    text = raw.to_csv()
    assert len(text.encode()) == stat.st_size  # the same size: only the time can tell
    path.write_text(text)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    frame = healed(root, cache, caplog, "modification time put back): rebuilt")
    assert frame.loc[3, "biceps_effort"] == before + 1.0


@pytest.mark.parametrize(
    "fields", [{"sha256": 12}, {"sha256": "not hex"}, {"size": "12"}, {"mtime_ns": None}]
)
def test_a_malformed_entry_is_rebuilt_and_named(root, cache, caplog, fields):
    edit_cache(cache, root / RECORDING, **fields)
    healed(root, cache, caplog, "damaged entry of")


def test_a_cache_that_is_not_a_json_object_is_rebuilt_and_named(root, cache, caplog):
    for damaged in ("{not json", "[1, 2]"):
        cache.write_text(damaged)
        caplog.clear()
        healed(root, cache, caplog, "is damaged (not a JSON object): rebuilt", whole=True)


def test_a_file_edited_after_this_run_hashed_it_is_still_refused(root, cache):
    """A checksum this run computed itself cannot be stale: the file changed meanwhile."""
    cache.unlink()
    dataset = FolderDataset(root)
    dataset.provenance()
    path = root / RECORDING
    path.write_bytes(path.read_bytes() + b"\n")
    with pytest.raises(DataError, match="changed after its checksum was taken"):
        dataset.load_task(1, "H")


def test_a_study_rerun_after_an_edit_with_the_time_put_back_computes_again(tmp_path, cache):
    root = processed_folder(tmp_path / "lab", participants=(1,), tasks=("H", "V"), n_rows=60)
    config = ridge_study(root, tmp_path / "study.yaml")
    out = tmp_path / "study"
    runner = CliRunner()
    arguments = ["study", "-c", str(config), "--out", str(out), "--no-progress"]
    assert runner.invoke(app, arguments).exit_code == 0
    path = root / RECORDING
    stat = path.stat()
    raw = pd.read_csv(path, index_col=0)
    raw.loc[3, "Bi_cl_effort"] += 1.0
    path.write_text(raw.to_csv())
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    again = runner.invoke(app, arguments)
    assert again.exit_code == 0, again.output
    assert "did not match the file" in again.stderr
    (line,) = [line for line in again.stdout.splitlines() if line.startswith("Changed since")]
    assert "participant 1, task H (file participant1/Processed_data_H.csv)" in line
