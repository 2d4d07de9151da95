"""Study directory -> ``report/index.html`` and ``report/report.md`` (+ figures/, tables/).

Reads only the files ``exogen study --out`` writes (see ``exogen.report.study``); never a
model or the runner. Each section is built by its own module in ``sections``; this module
lists them in reading order and writes the two renderings of the document. Whatever the
results table lacks (an algorithm, a metric, the trials file) is left out of the figures
and tables and said so in the text.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

from exogen import __version__
from exogen.analysis.published import PAPER, THRESHOLD
from exogen.atomic import write_atomic
from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Document, Section
from exogen.report.figures.files import FIGURES_DIR
from exogen.report.html import render_html
from exogen.report.markdown import render_markdown
from exogen.report.sections import (
    caveats,
    comparison,
    configuration,
    forecasting,
    graphs,
    matrices,
    overview,
    paper_tables,
    quality,
    ranking,
    sensitivity,
    threshold,
    timing,
    trials,
)
from exogen.report.study import StudyOutputs, load_study
from exogen.report.tables import TABLES_DIR
from exogen.report.writer import ReportWriter

HTML_FILE = "index.html"
MARKDOWN_FILE = "report.md"

#: the sections in reading order; a builder returns None when it has nothing to show
SECTIONS: tuple[Callable[[ReportContext], Section | None], ...] = (
    overview.build,
    configuration.build,
    graphs.build,
    matrices.build,
    threshold.build,
    ranking.build,
    trials.build,
    timing.build,  # None without fit times
    comparison.build,
    sensitivity.build,  # None without `exogen sensitivity`
    forecasting.build,  # None without skill metrics
    paper_tables.build,
    caveats.build,
    quality.build,
)


def build_document(study: StudyOutputs, report_dir: Path, threshold: float) -> Document:
    """Every section, in reading order; figures and tables are written as they are made."""
    context = ReportContext(study, ReportWriter(report_dir), threshold)
    sections = [section for build in SECTIONS if (section := build(context)) is not None]
    return Document(
        "exogen study report",
        f"Study directory `{study.directory}`; exogen {__version__}. Reproduces the analyses of "
        f"{PAPER}.",
        sections,
    )


def build_report(study_dir: Path, *, threshold: float = THRESHOLD) -> Path:
    """Write ``<study_dir>/report/`` (index.html, report.md, figures/, tables/); return the
    path of ``index.html``. A directory without ``results.parquet`` is a ``DataError``.

    Every file is written atomically (``exogen.atomic``), ``index.html`` last: a reader
    of the page sees the previous one or all of the new one, never half of it."""
    study = load_study(study_dir)
    report_dir = StudyDir(study.directory).report
    for folder in (FIGURES_DIR, TABLES_DIR):  # ours alone: stale files must not linger
        shutil.rmtree(report_dir / folder, ignore_errors=True)
    report_dir.mkdir(parents=True, exist_ok=True)
    document = build_document(study, report_dir, threshold)
    write_atomic(report_dir / MARKDOWN_FILE, render_markdown(document).encode("utf-8"))
    index = report_dir / HTML_FILE
    write_atomic(index, render_html(document, report_dir).encode("utf-8"))
    return index
