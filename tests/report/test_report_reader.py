"""The report as a reader meets it: findings first (computed, linked to their sections,
following the numbers), the paper's analyses, the tables, the appendix folded and last;
human headings with the source file in a footer; bounded percentages with their exact
value kept; figures in their smaller embedding; the size budget; the notebook view."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pandas as pd
import pytest

from exogen.experiments.study import StudyOutcome
from exogen.parquet import read_parquet
from exogen.report.build import SIZE_BUDGET
from exogen.report.contents import SECTIONS
from exogen.report.context import ReportContext
from exogen.report.document import FigureBlock
from exogen.report.figures.files import FigureFiles
from exogen.report.html import figure_html, table_html
from exogen.report.study import StudyOutputs
from exogen.report.tables import PERCENT
from exogen.report.writer import ReportWriter
from tests.analysis.synthetic_study import results_table


@pytest.fixture(scope="module")
def page(full_report: Path) -> str:
    return full_report.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def markdown(full_report: Path) -> str:
    return (full_report.parent / "report.md").read_text(encoding="utf-8")


def findings_of(results: pd.DataFrame, tmp_path: Path) -> list[str]:
    """The sentences the sections contribute, asked through the registry as the report
    asks them (no section drawn)."""
    context = ReportContext(StudyOutputs(tmp_path, results), ReportWriter(tmp_path / "r"), 80.0)
    return [t for spec in SECTIONS for t in spec.findings(context) if t is not None]


def test_the_page_opens_with_the_findings_and_their_links(page: str) -> None:
    main = page[page.index("<main>") :]
    assert re.findall(r"<h2>(.*?)</h2>", main)[0] == "What this study found"
    findings = main[: main.index('<p class="part-name">')]
    # synthetic answers: LWPR best across tasks at 85, 40 of 180 transfers reach 80%
    assert "the best algorithm is LWPR with a score of 85.00%" in findings
    assert "At the 80% threshold, 40 of 180 task transfers" in findings
    for anchor in ("comparison", "graphs", "threshold", "caveats"):
        assert f'<a class="to" href="#{anchor}">' in findings
    assert findings.count("<figure>") == 1 and "Scores per algorithm (%)" in findings
    # the threshold section counts the same transfers
    assert "(they alone count in G): LWPR 30 of 30; KNN 10 of 30; SVR 0 of 30;" in page
    # the parts absent from this study say nothing
    assert "variants of the evaluation choices" not in page
    assert "naive references" not in findings


def test_a_doctored_table_flips_the_best_algorithm(tmp_path: Path) -> None:
    results = results_table()
    off = (results["algorithm"] == "gpr") & (results["home_task"] != results["test_task"])
    results.loc[off & (results["metric"] == "r2"), "value"] += 50.0  # GPR 38.4 -> 88.4
    sentences = findings_of(results, tmp_path)
    assert any("the best algorithm is GPR with a score of 88.40%" in s for s in sentences)
    assert not any("the best algorithm is LWPR with a score" in s for s in sentences)


def test_the_appendix_is_folded_and_last(page: str, markdown: str) -> None:
    tables = page.index('<section id="tables">')
    for anchor in ("configuration", "provenance", "quality", "run", "tuning", "caveats"):
        assert page.index(f'<details class="appendix" id="{anchor}">') > tables
    assert "<section" not in page[page.index('<details class="appendix"') :]
    assert markdown.index("\n# Appendix\n") > markdown.index("\n## Tables I-VI")
    assert markdown.index("\n## Configuration\n") > markdown.index("\n# Appendix\n")


def test_headings_are_human_and_files_sit_in_the_footer(page: str) -> None:
    headings = re.findall(r"<h[23]>(.*?)</h[23]>", page)
    assert not [h for h in headings if re.search(r"\.(json|parquet|yaml|csv)\b|summary", h)]
    assert '<p class="files">From <a href="../summary.json">summary.json</a>' in page
    assert "<th>within-task R² (%)</th>" in page and "<th>mean (s)</th>" in page
    assert "<th>participant 1</th><th>participant 2</th><th>participant 3</th>" in page


def test_a_percentage_below_minus_1000_is_bounded_with_its_exact_value(tmp_path: Path) -> None:
    values = pd.DataFrame({"algorithm": ["MLP", "GPR"], "score": [-91057.4567, -4.333]})
    table = ReportWriter(tmp_path).table("t", "Scores", values, {"score": PERCENT}, index=False)
    assert table.text["score"].tolist() == ["< -1000", "-4.33"]
    assert table.exact == {(0, 1): "-91057.46"}
    assert '<td title="exact value: -91057.46">&lt; -1000</td>' in table_html(table)
    assert pd.read_csv(tmp_path / table.files.csv)["score"].tolist() == [-91057.4567, -4.333]


def test_a_figure_is_embedded_in_its_smaller_form(tmp_path: Path) -> None:
    png = b"\x89PNG\r\n\x1a\n" + bytes(600)
    small = (
        '<?xml version="1.0"?><svg viewBox="0 0 1 1"><defs><path id="g"/></defs>'
        '<use xlink:href="#g"/></svg>'
    )
    (tmp_path / "a.png").write_bytes(png)
    (tmp_path / "a.svg").write_text(small)
    files = FigureFiles(Path("a.png"), Path("a.svg"))
    inline = figure_html(FigureBlock("T", "c", files, "what it shows"), tmp_path)
    assert '<svg viewBox="0 0 1 1" role="img" aria-label="what it shows">' in inline
    assert 'id="a-g"' in inline and 'href="#a-g"' in inline and "<?xml" not in inline
    (tmp_path / "a.svg").write_text(small.replace("<defs>", "<defs>" + " " * 2000))
    image = figure_html(FigureBlock("T", "c", files, "what it shows"), tmp_path)
    encoded = base64.b64encode(png).decode("ascii")
    assert f'<img alt="what it shows" src="data:image/png;base64,{encoded}">' in image


def test_the_full_report_is_within_the_size_budget(full_report: Path) -> None:
    # six algorithms, six tasks, three participants, trials and quality: the paper's shape
    assert full_report.stat().st_size <= SIZE_BUDGET


def test_a_study_outcome_shows_its_findings_in_a_notebook(full_study: Path) -> None:
    before = sorted(p.relative_to(full_study) for p in full_study.rglob("*"))
    outcome = StudyOutcome(
        read_parquet(full_study / "results.parquet"), pd.DataFrame(), {}, full_study
    )
    shown = outcome._repr_html_()
    assert "the best algorithm is LWPR with a score of 85.00%" in shown
    assert re.search(r'(<img alt="[^"]+"|role="img" aria-label="[^"]+")', shown)
    assert 'href="#' not in shown  # no link to a section the notebook does not show
    assert "download" not in shown.lower() and "results.parquet" not in shown  # no dead file link
    assert sorted(p.relative_to(full_study) for p in full_study.rglob("*")) == before
