"""A study's findings as an HTML fragment for a notebook (``StudyOutcome._repr_html_``):
the sentences of "What this study found", the headline figure and the small table, without
writing anything into the study folder (the figure is drawn in a scratch folder)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from exogen.analysis.published import THRESHOLD
from exogen.layout import StudyDir
from exogen.report.contents import SECTIONS
from exogen.report.context import ReportContext
from exogen.report.document import Finding
from exogen.report.html import inline, section_html
from exogen.report.sections import findings
from exogen.report.study import load_study
from exogen.report.writer import ReportWriter

#: the fragment's own style, scoped to it (a notebook has its own page style)
STYLE = (
    "<style>.exogen-findings .lead{display:grid;grid-template-columns:minmax(0,1.1fr) "
    "minmax(0,1fr);gap:1.2em;align-items:start}.exogen-findings img{max-width:100%}"
    ".exogen-findings td,.exogen-findings th{text-align:right;padding:0 .5em}"
    ".exogen-findings td.key,.exogen-findings th.key{text-align:left}"
    ".exogen-findings .files{font-size:.8em;color:#555}</style>"
)


def findings_html(study_dir: str | Path, threshold: float = THRESHOLD) -> str:
    """The findings of the study folder ``study_dir`` (which needs only its results
    table), with a link to its full report when one has been written."""
    study = load_study(study_dir)
    report = StudyDir(study.directory).report / "index.html"
    with tempfile.TemporaryDirectory() as scratch:
        context = ReportContext(study, ReportWriter(Path(scratch)), threshold)
        found = [
            Finding(text, "", "")
            for spec in SECTIONS
            for text in spec.findings(context)
            if text is not None
        ]
        body = section_html(findings.build(context, found, None), Path(scratch), files=False)
    link = (
        f'<p class="files">Full report: <a href="{report.resolve().as_uri()}">'
        f"{inline(str(report))}</a></p>"
        if report.is_file()
        else ""
    )
    return f'{STYLE}<div class="exogen-findings">{body}{link}</div>'
