"""The code-hash cache: a module is parsed once per content of its file, the cache never
changes an identity (absent, warm, damaged or unwritable), and it stays bounded."""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
from pathlib import Path

import pytest

import exogen
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.evaluation.units import FitUnit
from exogen.store import code_cache, identity

ROOTS = FitUnit.CODE


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache" / code_cache.CACHE_FILE


@pytest.fixture
def parses(monkeypatch) -> list[str]:
    """The modules parsed (rather than found in the cache)."""
    parsed: list[str] = []
    parse = identity.parse_module

    def counting(module, is_package, source):
        parsed.append(module)
        return parse(module, is_package, source)

    monkeypatch.setattr(identity, "parse_module", counting)
    return parsed


PACKAGE = Path(exogen.__file__).parent


def test_a_warm_cache_parses_nothing_and_gives_the_same_identity(cache, parses):
    cold = identity.code_identity(PACKAGE, ROOTS)
    assert len(parses) > 30 and cache.is_file()
    parses.clear()
    assert identity.code_identity(PACKAGE, ROOTS) == cold
    assert parses == []


def test_an_edited_module_alone_is_parsed_again(cache, parses, tmp_path):
    copy = tmp_path / "exogen"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = identity.code_identity(copy, ROOTS)
    parses.clear()
    path = copy / "models" / "knn.py"
    path.write_text(path.read_text(encoding="utf-8") + "\n_AN_EDIT = 1\n", encoding="utf-8")
    assert identity.code_identity(copy, ROOTS) != before
    assert parses == ["exogen.models.knn"]


@pytest.mark.parametrize(
    "damage",
    [b"{not json", b"[1, 2]", json.dumps({"k": "not a pair"}).encode(), b""],
    ids=["not json", "not a mapping", "entry of another shape", "empty"],
)
def test_a_damaged_cache_costs_only_the_parsing(cache, parses, damage):
    cold = identity.code_identity(PACKAGE, ROOTS)
    cache.write_bytes(damage)
    parses.clear()
    assert identity.code_identity(PACKAGE, ROOTS) == cold
    assert len(parses) > 30
    assert code_cache.read_entries(cache)  # rewritten whole


def test_a_forged_entry_for_other_content_is_never_read(cache):
    """An entry is found by the sha256 of the file's bytes: an entry written for other
    bytes (an older version of the module) cannot stand in for the current file."""
    cold = identity.code_identity(PACKAGE, ROOTS)
    entries = json.loads(cache.read_text(encoding="utf-8"))
    forged = {key[:-64] + "0" * 64: ["0" * 64, ""] for key in entries}
    cache.write_text(json.dumps(forged), encoding="utf-8")
    assert identity.code_identity(PACKAGE, ROOTS) == cold


def test_an_unwritable_cache_leaves_the_identity_as_it_is(tmp_path, monkeypatch, caplog):
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder", encoding="utf-8")
    monkeypatch.setenv(CACHE_DIR_ENV, str(blocker / "cache"))
    first = identity.code_identity(PACKAGE, ROOTS)
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    assert identity.code_identity(PACKAGE, ROOTS) == first
    assert "code-hash cache" in caplog.text and "not updated" in caplog.text


def test_the_key_names_the_python_the_scheme_and_the_content():
    key = code_cache.entry_key("exogen.errors", b"x = 1\n")
    python, scheme, module, digest = key.split(":")
    assert python == f"{sys.version_info.major}.{sys.version_info.minor}"
    assert (scheme, module) == (code_cache.SCHEME, "exogen.errors")
    assert digest == hashlib.sha256(b"x = 1\n").hexdigest()


def test_the_cache_keeps_the_newest_entries(tmp_path, monkeypatch):
    monkeypatch.setattr(code_cache, "MAX_ENTRIES", 3)
    path = tmp_path / "cache.json"
    for index in range(5):
        code_cache.add_entries(path, {f"key{index}": (f"code{index}", frozenset({"exogen.a"}))})
    entries = code_cache.read_entries(path)
    assert list(entries) == ["key2", "key3", "key4"]
    assert entries["key4"] == ("code4", frozenset({"exogen.a"}))
