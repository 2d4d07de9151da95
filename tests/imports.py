"""Which libraries a piece of code loads, asked of a fresh interpreter: the tests that
keep a command from paying for imports it does not use."""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Iterable


def loaded_by(code: str, modules: Iterable[str]) -> list[str]:
    """Those of ``modules`` (full names) in ``sys.modules`` after ``code`` runs in a fresh
    interpreter (which fails the test if ``code`` raises)."""
    probe = f"{code}\nimport sys\nprint(sorted(m for m in {sorted(modules)!r} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return ast.literal_eval(done.stdout.strip().splitlines()[-1])
