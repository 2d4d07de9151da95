"""The small synthetic MyoPro, and an exogen cache folder of each test's own (never the
user's), for the data tests that fit and predict on it (``cache_dir`` is autouse in every
test module that imports it)."""

from __future__ import annotations

import pytest

from exogen.data.pearl import CACHE_DIR_ENV

SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    """``EXOGEN_CACHE_DIR`` in the test's temporary folder."""
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
