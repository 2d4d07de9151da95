"""A path that names no readable file says what is there instead (``errors.not_a_file``):
a folder, a loop of symbolic links, a link to nothing, a device, or nothing."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.csv_text import read_csv_text
from exogen.errors import DataError


def loop(tmp_path: Path) -> Path:
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    return tmp_path / "a"


def dangling(tmp_path: Path) -> Path:
    (tmp_path / "link").symlink_to(tmp_path / "gone.csv")
    return tmp_path / "link"


CASES = {
    "a folder": (lambda tmp: tmp, "is a folder, not a file"),
    "a loop of links": (loop, "is a loop of symbolic links"),
    "a link to nothing": (dangling, "gone.csv, which does not exist"),
    "a device": (lambda tmp: Path("/dev/null"), "is not a regular file (a device"),
    "nothing": (lambda tmp: tmp / "none.csv", "no such file"),
}


@pytest.mark.parametrize(("make", "words"), CASES.values(), ids=CASES.keys())
def test_what_is_there_is_said(tmp_path, make, words):
    with pytest.raises(DataError, match=words.replace("(", r"\(")):
        read_csv_text(make(tmp_path))


def test_predict_on_a_loop_of_links_is_one_line(tmp_path):
    link = loop(tmp_path)
    out = tmp_path / "p.csv"
    result = CliRunner().invoke(app, ["predict", str(link), str(link), "--out", str(out)])
    assert result.exit_code == 3
    (line,) = result.stderr.strip().splitlines()
    assert line == f"error: file {link}: is a loop of symbolic links"
    assert not out.exists()
