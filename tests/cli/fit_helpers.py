"""``exogen fit`` on the small synthetic MyoPro, for the tests of the files it writes and
of the outputs it refuses to write over, and what those tests check of a command's
result (one error line) and of a file (its digest)."""

from __future__ import annotations

import hashlib
from pathlib import Path

from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()
#: 2 threshold blocks of 60 rows per task
SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


def fit(config: Path, out: Path, *extra: str):
    arguments = ["fit", "-a", "knn", "-p", "1", "-t", "H,V", "-c", str(config), "-o", str(out)]
    return runner.invoke(app, [*arguments, *extra])


def one_error_line(result) -> str:
    assert "Traceback" not in result.output
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    assert line.startswith("error:")
    return line


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()
