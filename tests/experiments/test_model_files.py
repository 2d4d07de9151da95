"""Model files: deflated, loadable with skops alone (exogen importable), and
docs/notebook.md's table of the exogen types each one builds is the files' own list
(``skops.io.get_untrusted_types``)."""

from __future__ import annotations

import re
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
import skops.io as sio

import exogen

SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}
PAGE = Path(__file__).resolve().parents[2] / "docs" / "notebook.md"
FIXED = {"lwpr": {"init_D": 0.5}, "ridge": {"alpha": 1.0}}


def documented_types() -> dict[str, set[str]]:
    """model -> the exogen types its row of the page's table names."""
    rows = re.findall(r"^\| (\w+) \| (.*?) \| [\d.]+ [kM]B \|$", PAGE.read_text(), re.MULTILINE)
    assert len(rows) >= 6
    return {name: set(re.findall(r"`(exogen\.[\w.]+)`", types)) for name, types in rows}


def saved(name: str, tmp_path: Path) -> tuple[exogen.FittedModel, Path]:
    config = exogen.build_config({"dataset": {"name": "synthetic", "params": SMALL}})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # LWPR's no-active-field warning
        model = exogen.fit_model(
            name, participant=1, tasks=["H"], config=config, params=FIXED.get(name, {})
        )
    return model, model.save(tmp_path / f"{name}.skops")


@pytest.mark.parametrize("name", sorted(documented_types()))
def test_the_documented_exogen_types_are_the_files_own(name, tmp_path):
    _, path = saved(name, tmp_path)
    built = {t for t in sio.get_untrusted_types(file=path) if t.startswith("exogen.")}
    assert built == documented_types()[name]


@pytest.mark.parametrize("name", ["ridge", "knn"])
def test_skops_alone_loads_the_pipeline(name, tmp_path):
    model, path = saved(name, tmp_path)
    pipeline = sio.load(path, trusted=sio.get_untrusted_types(file=path))
    X = np.random.default_rng(0).normal(size=(20, len(model.metadata["features"])))
    np.testing.assert_array_equal(pipeline.predict(X), model.estimator.predict(X))


def test_every_member_is_deflated_and_lwpr_shrinks(tmp_path):
    model, path = saved("lwpr", tmp_path)
    with zipfile.ZipFile(path) as archive:
        infos = archive.infolist()
    assert {info.compress_type for info in infos} == {zipfile.ZIP_DEFLATED}
    assert path.stat().st_size < sum(info.file_size for info in infos) / 4
    X = np.random.default_rng(1).normal(size=(20, len(model.metadata["features"])))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = exogen.load_model(path).estimator.predict(X)
        np.testing.assert_array_equal(again, model.estimator.predict(X))
