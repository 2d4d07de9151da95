"""The download path, against a local HTTP server on 127.0.0.1 serving a copy."""

from __future__ import annotations

import functools
import shutil
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import ClassVar

import pytest

from exogen.data import pearl
from exogen.errors import DataError

RELATIVE = "participant1/Processed_data_H.csv"


class CountingHandler(SimpleHTTPRequestHandler):
    requests: ClassVar[list[str]] = []

    def do_GET(self) -> None:  # http.server's method name
        CountingHandler.requests.append(self.path)
        super().do_GET()

    def log_message(self, *args) -> None:  # keep test output clean
        pass


@pytest.fixture
def mirror(tmp_path, pearl_root, monkeypatch):
    """A local mirror of one file, served on 127.0.0.1; exogen pointed at it."""
    served = tmp_path / "served"
    (served / "participant1").mkdir(parents=True)
    shutil.copy(pearl_root / RELATIVE, served / RELATIVE)
    handler = functools.partial(CountingHandler, directory=str(served))
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    CountingHandler.requests = []
    monkeypatch.delenv(pearl.DATA_DIR_ENV, raising=False)
    monkeypatch.setenv(pearl.CACHE_DIR_ENV, str(tmp_path / "cache"))
    monkeypatch.setenv(pearl.BASE_URL_ENV, f"http://127.0.0.1:{server.server_port}/")
    yield served
    server.shutdown()
    server.server_close()


def test_download_verify_and_cache_hit(mirror, tmp_path):
    path = pearl.fetch_file(RELATIVE)
    assert path == tmp_path / "cache" / RELATIVE
    assert pearl.sha256_of(path) == pearl.CHECKSUMS[RELATIVE]
    assert CountingHandler.requests == [f"/{RELATIVE}"]
    again = pearl.fetch_file(RELATIVE)
    assert again == path
    assert len(CountingHandler.requests) == 1  # served from the cache


def test_corrupted_cache_is_rejected_and_refetched(mirror):
    path = pearl.fetch_file(RELATIVE)
    path.write_bytes(b"corrupted")
    refetched = pearl.fetch_file(RELATIVE)
    assert pearl.sha256_of(refetched) == pearl.CHECKSUMS[RELATIVE]
    assert len(CountingHandler.requests) == 2


def test_corrupted_download_is_an_error_naming_the_file(mirror: Path):
    (mirror / RELATIVE).write_bytes(b"not the published file")
    with pytest.raises(DataError, match="checksum") as info:
        pearl.fetch_file(RELATIVE)
    assert RELATIVE in str(info.value)


def test_loading_through_the_download_path(mirror):
    frame = pearl.PearlDataset().load_task(1, "H")
    assert len(frame) == 15767
