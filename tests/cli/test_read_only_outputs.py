"""Writing onto a read-only file system (or a folder without write access): refused
before any work, one line naming the folder and why, exit 2; and a write that fails
anyway is an ``OutputError`` naming its target, not the ``OSError`` of removing a
temporary file that could not be created (``unlink`` raises EROFS there too)."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.atomic import write_atomic
from exogen.cli.main import app
from exogen.datasets import resolve_dataset
from exogen.errors import OutputError
from tests.cli.fit_helpers import SMALL, fit

runner = CliRunner()


def test_a_write_refused_by_a_read_only_file_system_names_its_target(tmp_path, monkeypatch):
    def read_only(self: Path, *args: object, **kwargs: object) -> None:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(self))

    monkeypatch.setattr(Path, "write_bytes", read_only)
    monkeypatch.setattr(Path, "unlink", read_only)  # as unlink(missing_ok=True) does there
    target = tmp_path / "model.skops"
    with pytest.raises(OutputError) as caught:
        write_atomic(target, b"data")
    assert str(caught.value) == f"cannot write {target}: Read-only file system"


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder on a real read-only file system (a tmpfs mounted read-only, where that is
    allowed), or one without write permission (for a user who is not root)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder, "does not allow writing"
        folder.chmod(0o755)
        return
    if shutil.which("mount") is None:
        pytest.skip("no mount command to make a read-only file system")
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(folder)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a read-only tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield folder, "is on a read-only file system"
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def _one_line(result) -> str:
    assert result.stderr.count("\n") == 1, result.stderr  # no blank line either
    assert "Traceback" not in result.output
    return result.stderr.strip()


def test_fit_onto_a_read_only_folder_is_refused_before_fitting(config, read_only_folder):
    folder, why = read_only_folder
    result = fit(config, folder / "model.skops")
    assert result.exit_code == 2
    target = folder / "model.skops"
    assert _one_line(result) == f"error: --out: {target} is not writable ({folder} {why})"
    assert "fitting" not in result.output


def test_predict_and_study_onto_a_read_only_folder_are_refused(
    config,
    read_only_folder,
    tmp_path,
):
    folder, why = read_only_folder
    model = tmp_path / "model.skops"
    assert fit(config, model).exit_code == 0
    recording = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(recording)
    out = folder / "predictions.csv"
    result = runner.invoke(app, ["predict", str(model), str(recording), "--out", str(out)])
    assert result.exit_code == 2
    assert _one_line(result) == f"error: --out: {out} is not writable ({folder} {why})"
    study = ["study", "-d", "synthetic", "-a", "ridge", "--out", str(folder / "study")]
    result = runner.invoke(app, study)
    assert result.exit_code == 2
    assert _one_line(result) == (
        f"error: field 'out': {folder / 'study'} is not writable ({folder} {why})"
    )
    assert list(folder.iterdir()) == []
