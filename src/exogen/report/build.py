"""Study directory -> ``report/index.html`` and ``report/report.md`` (+ figures/, tables/).

Reads only the files ``exogen study --out`` writes (see ``exogen.report.study``); never a
model or the runner. Each section is built by its own module in ``sections``; this module
lists them in reading order and writes the two renderings of the document. Whatever the
results table lacks (an algorithm, a metric, the trials file) is left out of the figures
and tables and said so in the text.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from exogen.analysis.published import PAPER, THRESHOLD
from exogen.atomic import replace_folder_atomically, write_atomic
from exogen.data.outputs import check_replaced_folder
from exogen.errors import ConfigError
from exogen.layout import StudyDir
from exogen.report.contents import SECTIONS
from exogen.report.context import ReportContext
from exogen.report.document import Document, Finding, Section
from exogen.report.figures.files import FIGURES_DIR
from exogen.report.html import render_html
from exogen.report.markdown import render_markdown
from exogen.report.sections import caveats, findings
from exogen.report.study import StudyOutputs, load_study
from exogen.report.tables import TABLES_DIR
from exogen.report.writer import ReportWriter
from exogen.version import __version__

HTML_FILE = "index.html"
MARKDOWN_FILE = "report.md"
#: the most bytes the HTML page of the paper preset's report may take (docs/report.md)
SIZE_BUDGET = 1_500_000


def build_sections(context: ReportContext) -> list[Section]:
    """The findings, then every section of ``contents.SECTIONS`` the study holds, each in
    its part; a section's findings are asked for only when the section exists, so every
    finding links to a section of the document."""
    built = [(spec, s) for spec in SECTIONS if (s := spec.build(context)) is not None]
    found = [
        Finding(text, section.anchor, section.title)
        for spec, section in built
        for text in spec.findings(context)
        if text is not None
    ]
    shown = {section.anchor: section for _, section in built}
    lead = findings.build(context, found, shown.get(caveats.ANCHOR))
    return [lead, *(replace(section, part=spec.part) for spec, section in built)]


def build_document(study: StudyOutputs, report_dir: Path, threshold: float) -> Document:
    """Every section, in reading order; figures and tables are written as they are made."""
    context = ReportContext(study, ReportWriter(report_dir), threshold)
    return Document(
        "exogen study report",
        f"exogen {__version__}; study folder `{study.directory}`; reproduces the analyses "
        f"of {PAPER}.",
        build_sections(context),
    )


def build_report(study_dir: Path, *, threshold: float = THRESHOLD) -> Path:
    """Write ``<study_dir>/report/`` (index.html, report.md, figures/, tables/); return the
    path of ``index.html``. A directory without ``results.parquet`` is a ``DataError``.

    The new report is built beside the old one and swapped in when complete
    (``exogen.atomic.replace_folder_atomically``): a failing analysis, Ctrl-C or a kill
    leaves the previous report whole, and no stale file of it lingers in the new one.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {"dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...      "algorithms": ["knn"], "tasks": ["H", "V"]}
    ... )
    >>> outcome = exogen.run_study(config, exogen.RunOptions(out="runs/doc-report", n_jobs=1))
    >>> exogen.write_report(outcome.out).as_posix()
    'runs/doc-report/report/index.html'
    """
    if not 0.0 <= threshold <= 100.0:  # also NaN
        raise ConfigError(
            f"--threshold: {threshold:g} is not a reachable R² in percent; valid: 0 to 100 "
            f"(the paper's: {THRESHOLD:g})"
        )
    study = load_study(study_dir)
    report_dir = StudyDir(study.directory).report
    check_replaced_folder(report_dir, (HTML_FILE, MARKDOWN_FILE, FIGURES_DIR, TABLES_DIR))
    with replace_folder_atomically(report_dir) as building:
        document = build_document(study, building, threshold)
        write_atomic(building / MARKDOWN_FILE, render_markdown(document).encode("utf-8"))
        write_atomic(building / HTML_FILE, render_html(document, building).encode("utf-8"))
    return report_dir / HTML_FILE
