"""The user docs (README.md and docs/*.md) name paths a user has and no history of the
code's development: no path of the machine exogen was developed on (``../shared``,
``/work/``), no way of running from a source checkout (``PYTHONPATH=src``), no branch,
worktree or development session, no "before this change"."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
USER_DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FORBIDDEN = {
    "a path of the development machine": r"\.\./shared|/work/",
    "a source checkout put on the path": r"PYTHONPATH=src|`PYTHONPATH`",
    "a branch": r"\bbranch(es)?\b",
    "a worktree": r"\bworktrees?\b",
    "a development session": r"\b(other|another|this|these) sessions?\b|\bsessions?'",
    "the code's history": r"\bthis change\b|\bbefore the change\b|scratch merge|report-helper",
}


def test_the_user_docs_are_found():
    names = {path.name for path in USER_DOCS}
    assert {"README.md", "install.md", "notebook.md", "performance.md", "report.md"} <= names


@pytest.mark.parametrize("what", FORBIDDEN)
@pytest.mark.parametrize("doc", USER_DOCS, ids=lambda path: path.name)
def test_no_development_path_or_history(doc, what):
    found = [
        f"{doc.name}:{number}: {line.strip()}"
        for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), start=1)
        if re.search(FORBIDDEN[what], line, flags=re.IGNORECASE)
    ]
    assert found == [], f"{what}:\n" + "\n".join(found)


def test_the_patterns_find_what_they_forbid():
    """Each pattern on the very phrases the docs once held."""
    held = {
        "a path of the development machine": "EXOGEN_DATA_DIR=../shared/datasets exogen",
        "a source checkout put on the path": "PYTHONPATH=src python benchmarks/x.py",
        "a branch": "measured on branch `notebook`",
        "a worktree": "the code before it, in a `git worktree`",
        "a development session": "while another session's tests ran",
        "the code's history": "before this change the files were stored",
    }
    assert set(held) == set(FORBIDDEN)
    for what, phrase in held.items():
        assert re.search(FORBIDDEN[what], phrase, flags=re.IGNORECASE), what
