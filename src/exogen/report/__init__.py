"""Conclusions -> things people read: figures, tables, HTML and Markdown report.

``build_report(study_dir)`` turns the output directory of ``exogen study`` into
``study_dir/report/index.html`` and ``report.md``, and returns the HTML file's path;
``findings_html(study_dir)`` is what the study found as an HTML fragment (a notebook's
view of a study, ``StudyOutcome._repr_html_``).
"""

from exogen.report.build import build_report
from exogen.report.notebook import findings_html

#: the public name (``exogen.write_report``)
write_report = build_report

__all__ = ["build_report", "findings_html", "write_report"]
