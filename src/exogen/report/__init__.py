"""Conclusions -> things people read: figures, tables, HTML and Markdown report.

``build_report(study_dir)`` turns the output directory of ``exogen study`` into
``study_dir/report/index.html`` and ``report.md``, and returns the HTML file's path.
"""

from exogen.report.build import build_report

#: the public name (``exogen.write_report``)
write_report = build_report

__all__ = ["build_report", "write_report"]
