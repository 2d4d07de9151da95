"""``exogen plot``'s figures open in headless Chromium: a page embedding each PNG and SVG
renders them at their size (an image the browser cannot decode has no natural width:
a missing file on the same page proves that the check can fail), with no console
message, and the screenshot is not blank."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from exogen.config.study import build_config
from exogen.datasets import resolve_dataset
from exogen.experiments.fitted import fit_model
from exogen.experiments.plots import FIGURES, plot_model
from tests.report.browser import dump_measured, open_page

SMALL = {"participants": 1, "blocks": 2, "block_rows": 250}
#: run once the page has loaded: every image's natural size, as JSON in <pre id="measured">
MEASURE = """
window.addEventListener("load", () => {
  const out = document.createElement("pre");
  out.id = "measured";
  out.textContent = JSON.stringify([...document.querySelectorAll("img")].map((i) => ({
    src: i.getAttribute("src"), complete: i.complete, width: i.naturalWidth,
    height: i.naturalHeight})));
  document.body.appendChild(out);
});
"""


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The three figures of a ridge model with intervals on task E, in one HTML page
    (each as PNG and as SVG), beside an image whose file is missing."""
    folder = tmp_path_factory.mktemp("plot-page")
    raw = {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    config = build_config({**raw, "history": 1, "intervals": [0.5, 0.9]})
    model = fit_model("ridge", participant=1, tasks=["H", "V"], config=config)
    recording = folder / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(recording)
    out = folder / "figures"
    plot_model(model.save(folder / "ridge.skops"), recording, out, start=None, steps=None)
    images = "".join(
        f'<figure><img src="{name}.{kind}" alt="{name} ({kind})"></figure>'
        for name in FIGURES
        for kind in ("png", "svg")
    )
    missing = '<figure><img src="missing.png" alt="a file that is not there"></figure>'
    html = f"<!DOCTYPE html><html><body>{images}{missing}<script>{MEASURE}</script></body></html>"
    path = out / "page.html"
    path.write_text(html, encoding="utf-8")
    return path


def test_every_figure_renders_as_png_and_svg(chromium: str, page: Path, tmp_path: Path) -> None:
    found = {image["src"]: image for image in dump_measured(chromium, page, tmp_path, (1280, 2000))}
    assert found.pop("missing.png")["width"] == 0  # the check sees an image that is not there
    assert set(found) == {f"{name}.{kind}" for name in FIGURES for kind in ("png", "svg")}
    for src, image in found.items():
        assert image["complete"] and image["width"] > 300 and image["height"] > 200, src


def test_the_page_logs_nothing_and_is_not_blank(chromium: str, page: Path, tmp_path: Path) -> None:
    screenshot, console = open_page(chromium, page, tmp_path)
    assert console == []
    grey = imread(screenshot)[..., :3].mean(axis=2)
    assert (grey < 0.5).mean() > 0.01  # lines and text on the white page
    assert np.unique(np.round(grey, 2)).size > 20
