"""The HTML report opened in headless Chromium: it renders, and the page logs nothing.

Console messages reach Chromium's stderr with ``--enable-logging=stderr`` as lines with
``CONSOLE``; the report has no script, so any such line (an uncaught error above all) is a
defect. A page with a deliberate error proves that the check can fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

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


@pytest.fixture(scope="module")
def chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("CI must provide chromium (Debian package `chromium`)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return path


def open_page(chromium: str, page: Path, work: Path) -> tuple[Path, list[str]]:
    """Screenshot ``page``; return the PNG and the console lines Chromium logged."""
    screenshot = work / f"{page.stem}.png"
    completed = subprocess.run(
        [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={work / 'profile'}",
            f"--screenshot={screenshot}",
            page.resolve().as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr[-2000:]
    console = [
        line for line in completed.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line
    ]
    return screenshot, console


def test_the_check_catches_a_script_error(chromium: str, tmp_path: Path) -> None:
    page = tmp_path / "broken.html"
    page.write_text(
        "<!DOCTYPE html><html><body><p>x</p><script>notDefined();</script></body></html>"
    )
    _, console = open_page(chromium, page, tmp_path)
    assert any("Uncaught ReferenceError: notDefined is not defined" in line for line in console)


def test_report_renders_without_console_messages(
    chromium: str, full_report: Path, tmp_path: Path
) -> None:
    screenshot, console = open_page(chromium, full_report, tmp_path)
    assert console == []
    pixels = imread(screenshot)
    assert pixels.shape[:2] == (2000, 1280)
    grey = pixels[..., :3].mean(axis=2)
    # not blank: text and the embedded figures leave dark pixels on the white page
    assert (grey < 0.5).mean() > 0.01
    assert np.unique(np.round(grey, 2)).size > 20
