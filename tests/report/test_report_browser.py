"""The HTML report opened in headless Chromium: it renders, the page logs nothing, and at
1280 x 800 the first screen holds the findings and the headline figure, nothing overflows
sideways, every internal link resolves and every figure has a text alternative.

Console messages reach Chromium's stderr with ``--enable-logging=stderr`` as lines with
``CONSOLE``; the report has no script, so any such line (an uncaught error above all) is a
defect. A page with a deliberate error proves that the check can fail.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from tests.report.browser import dump_measured, open_page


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


#: run in a copy of the page once it has loaded: what the layout tests read, as JSON in a
#: <pre id="measured"> that ``--dump-dom`` prints (the report itself has no script)
MEASURE = """
window.addEventListener("load", () => {
  const box = (el) => (el ? el.getBoundingClientRect().toJSON() : null);
  const scrolledToc = () => {  // half-way down the page, where is the contents?
    window.scrollTo(0, document.documentElement.scrollHeight / 2);
    const toc = box(document.querySelector("nav.toc"));
    const found = { scrolled: window.scrollY, tocAfterScroll: toc };
    window.scrollTo(0, 0);
    return found;
  };
  const internal = [...document.querySelectorAll('a[href^="#"]')].map(
    (a) => a.getAttribute("href"));
  const out = document.createElement("pre");
  out.id = "measured";
  out.textContent = JSON.stringify({
    innerWidth: window.innerWidth,
    innerHeight: window.innerHeight,
    scrollWidth: document.documentElement.scrollWidth,
    links: internal.length,
    unresolved: internal.filter((h) => !document.getElementById(decodeURIComponent(h.slice(1)))),
    findings: box(document.querySelector("#findings ul")),
    headline: box(document.querySelector("#findings figure img, #findings figure svg")),
    toc: box(document.querySelector("nav.toc")),
    images: [...document.querySelectorAll("img")].map((i) => i.getAttribute("alt") || ""),
    svgs: [...document.querySelectorAll("figure svg")].map(
      (s) => s.getAttribute("aria-label") || ""),
    figures: document.querySelectorAll("figure").length,
    ...scrolledToc(),
  });
  document.body.appendChild(out);
});
"""
VIEWPORT = (1280, 800)


def measure(chromium: str, page: Path, work: Path) -> dict:
    """Open a copy of ``page`` (beside it, so its relative links still work) with a
    1280 x 800 viewport and the measuring script, and return what the script found.

    Headless Chromium's window includes space that is not viewport, so a window of the
    viewport's size is measured once and widened by the difference."""
    probe = page.with_name(f".measure-{page.name}")
    text = page.read_text(encoding="utf-8")
    probe.write_text(text.replace("</body>", f"<script>{MEASURE}</script></body>"), "utf-8")
    try:
        found = dump_measured(chromium, probe, work, VIEWPORT)
        missing = (VIEWPORT[0] - found["innerWidth"], VIEWPORT[1] - found["innerHeight"])
        if missing != (0, 0):
            window = (VIEWPORT[0] + missing[0], VIEWPORT[1] + missing[1])
            found = dump_measured(chromium, probe, work, window)
    finally:
        probe.unlink()
    return found


@pytest.fixture(scope="module")
def layout(chromium: str, full_report: Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    return measure(chromium, full_report, tmp_path_factory.mktemp("layout"))


def test_the_first_screen_holds_the_findings_and_the_headline_figure(layout: dict) -> None:
    assert (layout["innerWidth"], layout["innerHeight"]) == VIEWPORT
    findings, headline = layout["findings"], layout["headline"]
    assert findings is not None and headline is not None
    assert findings["top"] >= 0 and findings["bottom"] <= VIEWPORT[1]
    assert headline["top"] >= 0 and headline["bottom"] <= VIEWPORT[1]
    assert headline["width"] > 300  # a figure one can read, not a thumbnail
    assert layout["toc"]["left"] < findings["left"]  # the contents beside the text


def test_the_contents_stay_visible_when_scrolling(layout: dict) -> None:
    assert layout["scrolled"] > 2 * VIEWPORT[1]
    toc = layout["tocAfterScroll"]
    assert 0 <= toc["top"] < 50 and toc["bottom"] > 0  # sticky at the top of the window


def test_no_horizontal_overflow(layout: dict) -> None:
    assert layout["scrollWidth"] <= layout["innerWidth"]


def test_every_internal_link_resolves(layout: dict) -> None:
    assert layout["links"] > 20  # the contents and the findings' links
    assert layout["unresolved"] == []


def test_every_figure_has_a_text_alternative(layout: dict) -> None:
    assert layout["figures"] == len(layout["images"]) + len(layout["svgs"]) > 0
    assert all(alt.strip() for alt in layout["images"] + layout["svgs"])


def test_the_measures_catch_overflow_broken_links_and_missing_alt(
    chromium: str, tmp_path: Path
) -> None:
    page = tmp_path / "bad.html"
    page.write_text(
        '<!DOCTYPE html><html><body><a href="#nowhere">x</a><div style="width:3000px">w</div>'
        '<figure><img src="data:," alt=""></figure></body></html>'
    )
    found = measure(chromium, page, tmp_path)
    assert found["scrollWidth"] > found["innerWidth"]
    assert found["unresolved"] == ["#nowhere"]
    assert found["images"] == [""]
