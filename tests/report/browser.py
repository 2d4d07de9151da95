"""Headless Chromium for the page tests: a screenshot and the console lines of a page
(``open_page``), or what a measuring script of the page found (``dump_measured``)."""

from __future__ import annotations

import html
import json
import re
import subprocess
from pathlib import Path
from typing import Any

CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-logging=stderr",
    "--v=0",
    "--window-size=1280,2000",
)


def open_page(chromium: str, page: Path, work: Path) -> tuple[Path, list[str]]:
    """Screenshot ``page``; return the PNG and the console lines Chromium logged."""
    screenshot = work / f"{page.stem}.png"
    completed = _run(
        chromium,
        *CHROMIUM_FLAGS,
        f"--user-data-dir={work / 'profile'}",
        f"--screenshot={screenshot}",
        page.resolve().as_uri(),
    )
    console = [
        line for line in completed.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line
    ]
    return screenshot, console


def dump_measured(chromium: str, probe: Path, work: Path, window: tuple[int, int]) -> Any:
    """Open ``probe`` in a ``window`` of that size and return the JSON its script left in
    ``<pre id="measured">``."""
    completed = _run(
        chromium,
        *(flag for flag in CHROMIUM_FLAGS if not flag.startswith("--window-size")),
        f"--window-size={window[0]},{window[1]}",
        "--hide-scrollbars",
        "--virtual-time-budget=10000",
        f"--user-data-dir={work / 'profile'}",
        "--dump-dom",
        probe.resolve().as_uri(),
    )
    found = re.search(r'<pre id="measured">(.*?)</pre>', completed.stdout, re.DOTALL)
    assert found is not None, completed.stdout[-2000:]
    return json.loads(html.unescape(found.group(1)))


def _run(*command: str) -> subprocess.CompletedProcess[str]:
    """Run Chromium to its end (2 minutes at most), which must succeed."""
    completed = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert completed.returncode == 0, completed.stderr[-2000:]
    return completed
