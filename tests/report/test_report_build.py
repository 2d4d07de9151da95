"""The whole report from a synthetic study directory: every section, figure and table, the
comparison with the paper, and what it says when inputs are missing."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

import pytest

from exogen.errors import ConfigError, DataError
from exogen.report import build_report
from exogen.report.caveats import CAVEATS
from tests.analysis.synthetic_study import QUALITY

#: the sections of the full study's report, in reading order
SECTIONS = (
    "What this study found",
    "How our numbers compare with the paper&#x27;s",
    "How far each model reaches: generalizability graphs (Fig. 4)",
    "Every pair of tasks: transfer matrices",
    "Which transfers reach 80% R²: threshold analysis (Fig. 5)",
    "Which task to train on: task ranking (Fig. 6)",
    "The motions: elbow angle and velocity per task (Fig. 3)",
    "How long models take to fit and predict",
    "Tables I-VI: R², RMSE and MAE per algorithm, participant and task pair",
    "Data caveats: what the recordings are",
    "What the results hold",
    "Warnings, restrictions and work units",
    "Tuned hyper-parameters",
    "Configuration",
    "Provenance: data checksums, parameters and versions",
    "Data quality findings",
)
FIGURES = (
    "headline_scores",
    "fig3_trials",
    "fig4_graphs",
    "fig5_threshold",
    "threshold_sweep",
    "fig6_task_ranking",
    "transfer_matrices",
    "fit_and_predict_seconds",
    "fit_times_vs_paper",
)


@pytest.fixture(scope="module")
def page(full_report: Path) -> str:
    return full_report.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def markdown(full_report: Path) -> str:
    return (full_report.parent / "report.md").read_text(encoding="utf-8")


def test_every_section_in_html_and_markdown_in_reading_order(page: str, markdown: str) -> None:
    assert re.findall(r"<h2>(.*?)</h2>", page) == list(SECTIONS)
    shown = [html.escape(t, quote=True) for t in re.findall(r"^## (.*)$", markdown, re.M)]
    assert [t.replace("\\", "") for t in shown] == list(SECTIONS)


def test_every_figure_written_and_embedded(full_report: Path, page: str, markdown: str) -> None:
    folder = full_report.parent / "figures"
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        f"{name}.{ext}" for name in FIGURES for ext in ("png", "svg")
    )
    images = re.findall(r'<img alt="[^"]+" src="([^"]*)"', page)
    inline = re.findall(r'<svg[^>]* role="img" aria-label="[^"]+"><title>', page)
    assert len(images) + len(inline) == len(FIGURES) == page.count("<figure>")
    for source in images:
        prefix = "data:image/png;base64,"
        assert source.startswith(prefix)
        assert base64.b64decode(source[len(prefix) :])[:8] == b"\x89PNG\r\n\x1a\n"
    for name in FIGURES:
        assert f"(figures/{name}.png)" in markdown


def test_page_is_self_contained(page: str) -> None:
    assert "<script" not in page
    assert "<link" not in page
    assert not re.search(r'(src|href)="(https?:)?//', page)
    assert "@import" not in page and not re.search(r"url\((?!#)", page)


def test_tables_in_three_formats(full_report: Path, page: str) -> None:
    folder = full_report.parent / "tables"
    names = {p.stem for p in folder.iterdir()}
    for algorithm in ("lwpr", "knn", "svr", "xgboost", "mlp", "gpr"):
        assert f"table_{algorithm}" in names
    for name in names:
        for ext in ("md", "tex", "csv"):
            assert (folder / f"{name}.{ext}").stat().st_size > 0
    assert "<h3>XGBoost: R² / RMSE / MAE</h3>" in page
    assert "<h3>Fit time per model (s)</h3>" in page


def test_comparison_with_the_paper_states_differences(page: str) -> None:
    # synthetic scores: 85, 77, 69, 61, 53, 38.4 against the paper's numbers
    assert "XGBoost: ours 61.00%, paper 84.93%, difference -23.93 points (rank 4 vs 1)." in page
    assert "LWPR: ours 85.00%, paper 69.31%, difference +15.69 points (rank 1 vs 4)." in page
    assert "Best algorithm: ours LWPR, paper XGBoost (differs from the paper)." in page
    assert html.escape("Task order: ours H > V > LR > RL > E > P; paper H > RL > E") in page
    assert "Algorithm ranking agreement: Kendall tau = " in page
    assert "KNN: ours 0.02 s, paper 0.034 s, ratio 0.59x." in page
    assert "G(H) for XGBoost: ours 0.00%, paper 86.90%, difference -86.90 points." in page
    # the evaluation choices come from provenance.json
    choices = "<h3>Evaluation choices that produced our numbers</h3>"
    assert choices in page
    footer = page[page.index(choices) :]
    assert footer[footer.index('<p class="files">') :].startswith(
        '<p class="files">From <a href="../provenance.json">provenance.json</a>'
    )
    assert "5 contiguous folds" in page


def test_config_provenance_caveats_and_quality(page: str, markdown: str) -> None:
    assert "selection: {kind: averaged_trials, trials: 4, points: 250}" in page
    assert "<h3>LWPR&#x27;s tuned init_D per home task</h3>" in page
    assert "<h3>Warnings raised while fitting, and how often</h3>" in page
    assert "ab" * 32 in page  # the dataset checksum
    assert "scikit-learn" in page
    assert "OUR INTERPRETATION" in page
    for title, _ in CAVEATS:
        assert html.escape(title) in page and title in markdown
    for finding in QUALITY:
        assert finding["message"] in page
    assert "Findings by severity: warning: 1, info: 1." in page


def test_missing_inputs_are_said(small_study: Path) -> None:
    stale = small_study / "report" / "figures" / "stale.png"
    stale.parent.mkdir(parents=True, exist_ok=True)
    stale.write_bytes(b"old")
    index = build_report(small_study, threshold=70.0)
    page = index.read_text(encoding="utf-8")
    assert not stale.exists()
    absent = "Not in the results, so absent from every figure and table: LWPR, XGBoost, MLP, GPR"
    assert absent in page
    assert "No trials.parquet was recorded, so this figure is absent." in page
    assert "No data-quality findings were recorded for this study (no quality.json)." in page
    assert "Not in our results (no comparison possible): LWPR, XGBoost, MLP, GPR." in page
    assert "Threshold of the threshold analysis: 70% R²." in page
    # knn rows 82, 80, 78, 76, 74, 72 at threshold 70: every edge counts
    assert "<h3>G per algorithm and task (%), threshold 70%</h3>" in page
    assert not (index.parent / "figures" / "fig3_trials.png").exists()
    assert (index.parent / "tables" / "table_knn.csv").exists()
    assert not (index.parent / "tables" / "table_gpr.csv").exists()


def test_a_folder_without_results_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=re.escape("no results.parquet here")):
        build_report(tmp_path)
    with pytest.raises(ConfigError, match="not a directory"):
        build_report(tmp_path / "nope")


def test_malformed_quality_file_names_the_row_and_field(tmp_path: Path, small_study: Path) -> None:
    study = tmp_path / "study"
    study.mkdir()
    (study / "results.parquet").write_bytes((small_study / "results.parquet").read_bytes())
    (study / "quality.json").write_text('[{"severity": "error", "file": "f", "check": "c"}]')
    with pytest.raises(DataError, match=r"quality.json, column 'column', row 0: finding lacks"):
        build_report(study)


def test_no_temporary_file_is_left(full_report: Path) -> None:
    assert sorted(p.name for p in full_report.parent.iterdir()) == [
        "figures",
        "index.html",
        "report.md",
        "tables",
    ]
    assert not list(full_report.parent.rglob("*.tmp"))
