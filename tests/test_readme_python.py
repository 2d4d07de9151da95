"""The README's "Python" section runs as written and does what it says."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

README = Path(__file__).resolve().parents[1] / "README.md"


def python_block() -> str:
    """The first fenced Python block of the section "## Python"."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    match = re.search(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert match is not None, "README section 'Python' has no python block"
    return match.group(1)


def test_the_python_section_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(python_block(), str(README), "exec"), namespace)
    outcome, model, predictions = namespace["outcome"], namespace["model"], namespace["frame"]
    predictions = namespace["predictions"]
    assert {row["algorithm"] for row in outcome.summary["algorithms"]} == {"knn", "ridge"}
    assert (tmp_path / "runs" / "python" / "results.parquet").is_file()
    assert (tmp_path / "runs" / "python" / "knn.skops").is_file()
    # 2 threshold blocks of the synthetic default 196 rows: one prediction per row
    assert isinstance(predictions, pd.DataFrame) and len(predictions) == 2 * 196
    assert (predictions["reason"] == "").all()
    assert model.metadata["tasks"] == ["H", "V"]
    assert "elbow_angle_delta" in capsys.readouterr().out
