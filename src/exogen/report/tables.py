"""Tables: the paper's per-algorithm Tables I-VI, and Markdown, LaTeX (booktabs) and CSV
renderings of any table the report shows.

A table is kept twice: its numbers (written to CSV, full precision) and their text (what
Markdown, LaTeX and HTML show), so every rendering shows the same digits. A percentage
below ``FLOOR`` is shown as ``< -1000`` (its digits would only say "hopeless" at great
width); the CSV keeps it exact and the HTML shows it in a tooltip. Column headers are
shown as people read them, with their unit (``COLUMN_LABELS``); the CSV keeps the names.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from exogen.analysis.matrices import cell_means, participants, tasks
from exogen.atomic import write_atomic

PAPER_TABLE_METRICS: tuple[str, ...] = ("r2", "rmse", "mae")
METRIC_LABELS = {"r2": "R² (%)", "rmse": "RMSE", "mae": "MAE"}
#: how a column (or index level) is headed when shown, unit included; others as they are
COLUMN_LABELS: dict[str, str] = {
    **METRIC_LABELS,
    "score": "score (%)",
    "edges": "transfers",
    "within_task_r2": "within-task R² (%)",
    "cross_task_r2": "cross-task score (%)",
    "cross_task_median_r2": "median transfer R² (%)",
    "cross_task_cells": "transfers",
    "ours": "ours (%)",
    "paper": "paper (%)",
    "difference": "difference (points)",
    "our_rank": "our rank",
    "paper_rank": "paper's rank",
    "our_mean_G": "our mean G (%)",
    "mean_G": "mean G (%)",
    "ours_s": "ours (s)",
    "paper_s": "paper (s)",
    "ratio": "ours / paper",
    "out_mean": "out-mean R² (%)",
    "in_mean": "in-mean R² (%)",
    "home_task": "home task",
    "test_task": "test task",
    "inner_r2": "inner-fold R² (%)",
    "horizon": "horizon (steps of 50 ms)",
    "within_mean": "within-task mean skill",
    "within_median": "within-task median skill",
    "within_cells": "within-task cells",
    "cross_mean": "cross-task mean skill",
    "cross_median": "cross-task median skill",
    "cross_positive_share": "cross-task cells with skill > 0",
    "cross_cells": "cross-task cells",
    "best_algorithm": "best algorithm",
    "best_cross_task_r2": "best cross-task score (%)",
    "mean_within_task_r2": "mean within-task R² (%)",
    "below_zero": "algorithms below 0",
    "median_below_zero": "below 0 by median",
    "kendall_tau": "Kendall tau",
    "kendall_p": "p (tau)",
    "mean_abs_difference": "mean |difference| from the paper (points)",
    "algorithms_compared": "algorithms the paper scores",
}
MISSING = "n/a"
TABLES_DIR = "tables"
#: percentages below this are shown as ``< FLOOR`` (exact in the CSV and the tooltip)
FLOOR = -1000.0
BELOW_FLOOR = f"< {FLOOR:g}"

Formatter = Callable[[object], str]


def number(spec: str) -> Formatter:
    """A formatter for numbers with a format spec; NaN and None become ``n/a``."""

    def format_value(value: object) -> str:
        if value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value)):
            return MISSING
        if isinstance(value, bool) or (isinstance(value, int) and spec.endswith("g")):
            return str(value)  # a count stays a count: 14798, not 1.48e+04
        if isinstance(value, int | float):
            return format(value, spec)
        return str(value)

    return format_value


def percent(spec: str) -> Formatter:
    """A formatter for percentages (or points of them): below ``FLOOR``, ``< -1000``."""
    exact = number(spec)

    def format_value(value: object) -> str:
        if isinstance(value, int | float) and not isinstance(value, bool) and value < FLOOR:
            return BELOW_FLOOR
        return exact(value)

    return format_value


def bounded_cells(values: pd.DataFrame, text: pd.DataFrame) -> dict[tuple[int, int], str]:
    """The (row, column) positions of the cells shown as ``< -1000``, with their exact
    values (what the HTML tooltip shows)."""
    rows, columns = (text.to_numpy() == BELOW_FLOOR).nonzero()
    numbers = values.to_numpy()
    return {
        (int(i), int(j)): f"{float(numbers[i, j]):.2f}" for i, j in zip(rows, columns, strict=True)
    }


PERCENT = percent(".2f")
GENERAL = number(".4g")
#: errors in the outputs' units, every one with four decimals (one column, one precision)
ERROR = number(".4f")
METRIC_FORMATS: dict[str, Formatter] = {"r2": PERCENT, "rmse": ERROR, "mae": ERROR}


def paper_table(results: pd.DataFrame, algorithm: str) -> pd.DataFrame:
    """R^2 / RMSE / MAE of one algorithm: rows (participant, training task), columns
    (metric, test task); each value the mean over the folds of that cell."""
    order = tasks(results)
    index = pd.MultiIndex.from_product(
        [participants(results), order], names=["participant", "training task"]
    )
    blocks = {}
    for metric in PAPER_TABLE_METRICS:
        if not (results["metric"] == metric).any():
            continue
        cells = cell_means(results, metric)
        cells = cells[cells["algorithm"] == algorithm]
        wide = cells.pivot_table(
            index=["participant", "home_task"], columns="test_task", values="value"
        )
        blocks[metric] = wide.reindex(index=index, columns=order)
    table = pd.concat(blocks, axis=1, names=["metric", "test task"])
    return table


def format_frame(
    frame: pd.DataFrame,
    formats: Mapping[str, Formatter] | None = None,
    default: Formatter = GENERAL,
) -> pd.DataFrame:
    """Every cell as text; ``formats`` is keyed by column (or the top column level)."""
    formats = formats or {}
    text = pd.DataFrame(index=frame.index, columns=frame.columns, dtype=object)
    for column in frame.columns:
        key = column[0] if isinstance(column, tuple) else column
        formatter = formats.get(key, default)
        text[column] = [formatter(v) for v in frame[column].tolist()]
    return text


def _header(column: object, axis: object = None) -> str:
    """A column's header: its label (``COLUMN_LABELS``), or, for a number in a named
    column axis, the axis and the number (``participant 1``, not ``1``)."""
    if isinstance(column, tuple):
        return " ".join(COLUMN_LABELS.get(str(c), str(c)) for c in column)
    if axis is not None and isinstance(column, numbers.Real) and not isinstance(column, bool):
        return f"{axis} {column}"
    return COLUMN_LABELS.get(str(column), str(column))


def table_rows(text: pd.DataFrame, index: bool) -> tuple[list[str], list[list[str]]]:
    """Header and body cells, the index levels (if shown) as leading columns."""
    names = [str(n) for n in text.index.names] if index else []
    header = [_header(n) if n != "None" else "" for n in names] + [
        _header(c, text.columns.name) for c in text.columns
    ]
    body = []
    for key, values in zip(text.index, text.itertuples(index=False), strict=True):
        keys = list(key) if isinstance(key, tuple) else [key]
        body.append(([str(k) for k in keys] if index else []) + [str(v) for v in values])
    return header, body


def markdown_table(text: pd.DataFrame, index: bool = True) -> str:
    """A GitHub-flavoured Markdown table."""
    header, body = table_rows(text, index)

    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    rule = "|" + "|".join("---" for _ in header) + "|"
    return "\n".join([line(header), rule, *(line(r) for r in body)]) + "\n"


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "²": r"\textsuperscript{2}",
}


def latex_escape(value: str) -> str:
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in value)


def latex_table(text: pd.DataFrame, caption: str, label: str, index: bool = True) -> str:
    """A booktabs ``table``; two-level columns get grouped headers with ``\\cmidrule``, and
    a repeated leading index value is printed once per group, as in the paper's tables."""
    levels = text.index.nlevels if index else 0
    header, body = table_rows(text, index)
    lines = [
        r"\begin{table}[htbp]",
        r"\centering",
        rf"\caption{{{latex_escape(caption)}}}",
        rf"\label{{{latex_escape(label)}}}",
        r"\begin{tabular}{" + "l" * levels + "r" * len(text.columns) + "}",
        r"\toprule",
    ]
    if isinstance(text.columns, pd.MultiIndex):
        groups: list[tuple[str, int]] = []
        for top in text.columns.get_level_values(0):
            if groups and groups[-1][0] == top:
                groups[-1] = (top, groups[-1][1] + 1)
            else:
                groups.append((top, 1))
        cells, rules, start = [""] * levels, [], levels + 1
        for top, width in groups:
            cells.append(rf"\multicolumn{{{width}}}{{c}}{{{latex_escape(_header(top))}}}")
            rules.append(rf"\cmidrule(lr){{{start}-{start + width - 1}}}")
            start += width
        lines += [" & ".join(cells) + r" \\", " ".join(rules)]
        leaf = [str(c) for c in text.columns.get_level_values(-1)]
        header = header[:levels] + leaf
    lines += [" & ".join(latex_escape(h) for h in header) + r" \\", r"\midrule"]
    previous = None
    for row in body:
        cells = [latex_escape(c) for c in row]
        if levels > 1:
            if previous is not None and row[0] != previous:
                lines.append(r"\midrule")
            if row[0] == previous:
                cells[0] = ""
            previous = row[0]
        lines.append(" & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"


def csv_frame(values: pd.DataFrame) -> pd.DataFrame:
    """The numbers with one header row (two-level columns joined as ``metric_task``)."""
    flat = values.copy()
    if isinstance(flat.columns, pd.MultiIndex):
        flat.columns = ["_".join(str(c) for c in column) for column in flat.columns]
    return flat


@dataclass(frozen=True)
class TableFiles:
    """Where one table was written, relative to the report directory."""

    markdown: Path
    latex: Path
    csv: Path


def write_table(
    values: pd.DataFrame,
    text: pd.DataFrame,
    report_dir: Path,
    name: str,
    caption: str,
    index: bool = True,
) -> TableFiles:
    """Write ``tables/<name>.md``, ``.tex`` and ``.csv`` under the report directory."""
    files = TableFiles(*(Path(TABLES_DIR) / f"{name}.{ext}" for ext in ("md", "tex", "csv")))
    renderings = (
        (files.markdown, markdown_table(text, index)),
        (files.latex, latex_table(text, caption, f"tab:{name}", index)),
        (files.csv, csv_frame(values).to_csv(index=index)),
    )
    for path, content in renderings:
        write_atomic(report_dir / path, content.encode("utf-8"))
    return files
