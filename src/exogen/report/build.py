"""Study directory -> ``report/index.html`` and ``report/report.md`` (+ figures/, tables/).

Reads only the files ``exogen study --out`` writes (see ``exogen.report.study``); never a
model or the runner. Whatever the results table lacks (an algorithm, a metric, the trials
file) is left out of the figures and tables and said so in the text.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from exogen import __version__
from exogen.analysis.comparison import (
    Comparison,
    compare_algorithm_scores,
    compare_fit_times,
    compare_stated_g,
    compare_task_order,
)
from exogen.analysis.graphs import WEIGHT, generalizability_graphs
from exogen.analysis.matrices import algorithms, fold_counts, participants, tasks, transfer_matrix
from exogen.analysis.published import ALGORITHM_ORDER, PAPER, THRESHOLD, paper_name
from exogen.analysis.scores import (
    node_means,
    participant_scores,
    scores_of_graphs,
    task_generalizability,
    task_ranking,
    timings,
)
from exogen.layout import QUALITY_FIELDS
from exogen.report import figures
from exogen.report.caveats import CAVEATS
from exogen.report.document import (
    Bullets,
    Code,
    Document,
    FigureBlock,
    Paragraph,
    Section,
    Table,
)
from exogen.report.html import render_html
from exogen.report.markdown import render_markdown
from exogen.report.sensitivity_section import sensitivity_section
from exogen.report.study import StudyOutputs, load_study
from exogen.report.tables import (
    GENERAL,
    METRIC_FORMATS,
    PERCENT,
    Formatter,
    format_frame,
    number,
    paper_table,
    write_table,
)

REPORT_DIR = "report"
HTML_FILE = "index.html"
MARKDOWN_FILE = "report.md"
#: severities of quality.json findings, most severe first
SEVERITY_ORDER = ("error", "warning", "info")
#: keys of provenance.json that may hold the evaluation choices, in order of preference
EVALUATION_KEYS = ("evaluation", "evaluation_choices", "choices")


def flatten(value: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """Nested mappings and lists as ``a.b.c: value`` rows (lists of scalars joined into
    text; other scalars kept, so that numbers are formatted as numbers)."""
    if isinstance(value, Mapping):
        rows = []
        for key, item in value.items():
            rows += flatten(item, f"{prefix}.{key}" if prefix else str(key))
        return rows
    if isinstance(value, list | tuple):
        if all(not isinstance(v, Mapping | list | tuple) for v in value):
            return [(prefix, ", ".join(str(v) for v in value))]
        rows = []
        for i, item in enumerate(value):
            rows += flatten(item, f"{prefix}[{i}]")
        return rows
    return [(prefix, value)]


def key_values(value: Any) -> pd.DataFrame:
    return pd.DataFrame(flatten(value), columns=["key", "value"])


def _is_records(value: Any) -> bool:
    """A non-empty list of mappings: shown as a table with a column per key."""
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)


class ReportWriter:
    """Accumulates sections, writing each table and figure under the report directory."""

    def __init__(self, report_dir: Path) -> None:
        self.report_dir = report_dir
        self.tables: list[str] = []
        self.figures: list[str] = []

    def table(
        self,
        name: str,
        title: str,
        values: pd.DataFrame,
        formats: Mapping[str, Formatter] | None = None,
        default: Formatter = GENERAL,
        index: bool = True,
    ) -> Table:
        text = format_frame(values, formats, default)
        files = write_table(values, text, self.report_dir, name, title, index)
        self.tables.append(name)
        return Table(title, text, files, index)

    def mapping_tables(self, name: str, title: str, mapping: Mapping[str, Any]) -> list[Table]:
        """A JSON object as tables: its scalars in one key/value table, each nested object
        as a key/value table and each list of objects as a table of records."""
        scalars = {
            k: v for k, v in mapping.items() if not isinstance(v, Mapping) and not _is_records(v)
        }
        blocks = []
        if scalars:
            blocks.append(self.table(name, title, key_values(scalars), index=False))
        for key, value in mapping.items():
            if isinstance(value, Mapping) and value:
                blocks.append(
                    self.table(f"{name}_{key}", f"{title}: {key}", key_values(value), index=False)
                )
            elif _is_records(value):
                records = pd.DataFrame.from_records([dict(flatten(v)) for v in value])
                blocks.append(self.table(f"{name}_{key}", f"{title}: {key}", records, index=False))
        return blocks

    def figure(self, name: str, title: str, caption: str, figure: Any) -> FigureBlock:
        files = figures.save_figure(figure, self.report_dir, name)
        self.figures.append(name)
        return FigureBlock(title, caption, files)


def _has(results: pd.DataFrame, metric: str) -> bool:
    return bool((results["metric"] == metric).any())


def _span(values: pd.Series) -> str:
    low, high = int(values.min()), int(values.max())
    return f"{low} in every cell" if low == high else f"{low} to {high}"


def _labels(names: list[str]) -> str:
    return ", ".join(figures.label(n) for n in names) if names else "none"


def overview_section(study: StudyOutputs, writer: ReportWriter, threshold: float) -> Section:
    results = study.results
    present = algorithms(results)
    absent = [a for a in ALGORITHM_ORDER if a not in {paper_name(p) for p in present}]
    counts = fold_counts(results)
    expected = len(participants(results)) * len(present) * len(tasks(results)) ** 2
    section = Section("Overview", "overview")
    labels = [r["label"] for r in (study.provenance or {}, study.summary or {}) if "label" in r]
    if labels:
        section.add(Paragraph(f"What this study is: {labels[0]}."))
    facts = [
        f"Participants: {', '.join(map(str, participants(results)))}.",
        f"Algorithms in the results: {_labels(present)}.",
        f"Tasks: {', '.join(tasks(results))}.",
        f"Metrics: {', '.join(sorted(set(results['metric'])))}.",
        f"R2 cells (participant x algorithm x home x test): {len(counts)} of {expected}; "
        f"folds per cell: {_span(counts['folds'])}.",
        f"Threshold of the threshold analysis: {threshold:g}% R2.",
    ]
    if absent:
        facts.append(
            f"Not in the results, so absent from every figure and table: {', '.join(absent)} "
            "(not run, or still pending)."
        )
    for record in (study.provenance or {}, study.summary or {}):
        if isinstance(record.get("pending"), Mapping) and record["pending"]:
            reasons = "; ".join(f"{k}: {v}" for k, v in record["pending"].items())
            facts.append(f"Pending in the study (not run): {reasons}.")
            break
    if study.absent:
        facts.append(f"Study files not found: {', '.join(study.absent)}.")
    section.add(Bullets(tuple(facts)))
    if study.summary is not None:
        section.add(
            *writer.mapping_tables("summary", "Study summary (summary.json)", study.summary)
        )
    else:
        section.add(Paragraph("No summary.json was recorded."))
    return section


def configuration_section(study: StudyOutputs, writer: ReportWriter) -> Section:
    section = Section("Configuration and provenance", "configuration")
    if study.config_text is not None:
        section.add(
            Paragraph("The resolved configuration (`config.yaml`):"),
            Code(study.config_text, "yaml"),
        )
    else:
        section.add(Paragraph("No config.yaml was recorded."))
    if study.provenance is None:
        return section.add(Paragraph("No provenance.json was recorded."))
    section.add(
        Paragraph(
            "Dataset checksums, package versions and evaluation choices, as recorded in "
            "`provenance.json`:"
        ),
        *writer.mapping_tables("provenance", "Provenance", study.provenance),
    )
    return section


def evaluation_choices(study: StudyOutputs) -> tuple[str, pd.DataFrame] | None:
    """The choices that produced our numbers: provenance's evaluation entry, else config."""
    if study.provenance is not None:
        for key in EVALUATION_KEYS:
            if isinstance(study.provenance.get(key), Mapping):
                return f"provenance.json, entry {key!r}", key_values(study.provenance[key])
    if study.config is not None:
        return "config.yaml (provenance.json records no evaluation entry)", key_values(study.config)
    return None


def graphs_section(results: pd.DataFrame, writer: ReportWriter) -> tuple[Section, pd.DataFrame]:
    graphs = generalizability_graphs(results)
    scores = scores_of_graphs(graphs)
    section = Section("Generalizability graphs (Fig. 4)", "graphs")
    section.add(
        writer.figure(
            "fig4_graphs",
            "Generalizability graphs",
            "Nodes are tasks; an edge home -> dest carries the R2 (%) of the models trained "
            "on home and tested on dest, the mean over the 5 folds, then over participants. "
            "Darker and wider edges generalize better; negative R2 is dashed, its colour "
            "clipped at -100 while the label keeps the true value. 'self' is the held-out "
            "R2 on the home task itself.",
            figures.graphs_figure(graphs, scores.set_index("algorithm")["score"].to_dict()),
        ),
        Paragraph(
            "An algorithm's score is the mean of its off-diagonal edges (the paper's "
            "generalizability score)."
        ),
        writer.table(
            "algorithm_scores",
            "Algorithm scores (mean off-diagonal R2, %), best first",
            scores.assign(algorithm=scores["algorithm"].map(figures.label)),
            {"score": PERCENT},
            number("d"),
            index=False,
        ),
        writer.table(
            "algorithm_scores_by_participant",
            "Algorithm scores per participant (%)",
            participant_scores(results).rename(index=figures.label),
            default=PERCENT,
        ),
    )
    means = pd.concat(
        [node_means(g).assign(algorithm=figures.label(a)) for a, g in graphs.items()]
    ).pivot(index="task", columns="algorithm")
    means = means.reindex(index=tasks(results))
    section.add(
        Paragraph(
            "Per task: out-mean, the mean R2 of its models on the other tasks (how "
            "far it reaches); in-mean, the mean R2 of the other tasks' models on it "
            "(low: hard to predict)."
        ),
        writer.table("node_means", "Out-mean and in-mean R2 per task (%)", means, default=PERCENT),
    )
    return section, scores


def heatmap_section(results: pd.DataFrame, writer: ReportWriter) -> Section:
    matrices = {a: transfer_matrix(results, a) for a in algorithms(results)}
    return Section("Transfer matrices", "matrices").add(
        writer.figure(
            "transfer_matrices",
            "Transfer matrices",
            "Rows: training (home) task; columns: test task. Diagonal: held-out fold R2; "
            "off-diagonal: the fold models on the whole other task. Hatched cells are "
            "negative.",
            figures.heatmaps_figure(matrices),
        )
    )


def threshold_sections(
    results: pd.DataFrame, writer: ReportWriter, threshold: float
) -> tuple[list[Section], pd.DataFrame, pd.DataFrame]:
    g = task_generalizability(results, threshold)
    ranking = task_ranking(g)
    formula = (
        f"G(home) = (1/(T-1)) * sum over dest != home of R2(home->dest) * "
        f"[R2(home->dest) >= {threshold:g}], with T = {len(g.columns)} tasks."
    )
    reached = {
        figures.label(a): sum(w >= threshold for _, _, w in graph.edges(data=WEIGHT))
        for a, graph in generalizability_graphs(results).items()
    }
    counts = "; ".join(
        f"{a} {n} of {len(g.columns) * (len(g.columns) - 1)}" for a, n in reached.items()
    )
    within = Section("Threshold analysis (Fig. 5)", "threshold").add(
        Paragraph(formula),
        Paragraph(f"Edges at or above {threshold:g}% (they alone count in G): {counts}."),
        writer.figure(
            "fig5_threshold",
            "Task generalizability within each algorithm",
            f"G per home task for each algorithm at the {threshold:g}% threshold.",
            figures.threshold_figure(g, threshold),
        ),
        writer.table(
            "threshold_G",
            f"G per algorithm and task (%), threshold {threshold:g}%",
            g.rename(index=figures.label),
            default=PERCENT,
        ),
    )
    agnostic = Section("Task ranking (Fig. 6)", "ranking").add(
        Paragraph(
            "The algorithm-agnostic task generalizability: the mean of G over the "
            "algorithms present."
        ),
        writer.figure(
            "fig6_task_ranking",
            "Algorithm-agnostic task generalizability",
            "Mean G over the algorithms, most generalizable task first.",
            figures.task_ranking_figure(ranking, threshold),
        ),
        writer.table(
            "task_ranking", "Task ranking", ranking, {"mean_G": PERCENT}, number("d"), index=False
        ),
    )
    return [within, agnostic], g, ranking


def trials_section(study: StudyOutputs, writer: ReportWriter) -> Section:
    section = Section("Elbow angle and velocity per task (Fig. 3)", "trials")
    if study.trials is None:
        return section.add(Paragraph("No trials.parquet was recorded, so this figure is absent."))
    return section.add(
        writer.figure(
            "fig3_trials",
            "Elbow angle and angular velocity per task",
            "Mean over a task's trials and its 99% band (Student t interval of the mean over "
            "trials), per participant. The trials are those of the study's selection; see the "
            "data caveats for what a trial is here.",
            figures.trials_figure(study.trials),
        )
    )


def timing_section(results: pd.DataFrame, writer: ReportWriter) -> tuple[Section, pd.DataFrame]:
    section = Section("Fit and prediction times", "timing")
    fit = timings(results, "fit_seconds")
    section.add(
        Paragraph(
            "Seconds per fit, over every fit (folds, home tasks, participants): mean and spread."
        ),
        writer.table(
            "fit_seconds",
            "Fit time per model (s)",
            fit.assign(algorithm=fit["algorithm"].map(figures.label)),
            {"fits": number("d")},
            index=False,
        ),
    )
    if _has(results, "predict_seconds"):
        predict = timings(results, "predict_seconds").rename(columns={"fits": "models"})
        section.add(
            writer.table(
                "predict_seconds",
                "Prediction time per fitted model and test task (s)",
                predict.assign(algorithm=predict["algorithm"].map(figures.label)),
                {"models": number("d")},
                index=False,
            )
        )
    return section, fit


COMPARISON_FORMATS: dict[str, Formatter] = {
    "ours": PERCENT,
    "paper": PERCENT,
    "difference": number("+.2f"),
    "our_mean_G": PERCENT,
    "ratio": number(".2f"),
}


def comparison_section(
    study: StudyOutputs, writer: ReportWriter, comparisons: list[Comparison], figure: Any
) -> Section:
    section = Section("Comparison with the paper", "comparison")
    section.add(
        Paragraph(
            f"Our numbers beside those published in {PAPER}. Every difference is stated; "
            "none is hidden. Differences in evaluation choices (below) and in data "
            "selection can explain part of them."
        )
    )
    choices = evaluation_choices(study)
    if choices is None:
        section.add(
            Paragraph(
                "No evaluation choices were recorded (no provenance.json "
                "evaluation entry, no config.yaml)."
            )
        )
    else:
        where, frame = choices
        section.add(
            writer.table(
                "evaluation_choices",
                f"Evaluation choices that produced our numbers ({where})",
                frame,
                index=False,
            )
        )
    if figure is not None:
        section.add(
            writer.figure(
                "comparison_with_paper",
                "Our scores and fit times beside the paper's",
                "Hatched: ours; light: the paper's.",
                figure,
            )
        )
    for number_, comparison in enumerate(comparisons):
        section.add(
            writer.table(
                f"comparison_{number_ + 1}",
                comparison.title,
                comparison.table,
                COMPARISON_FORMATS,
                index=False,
            ),
            Bullets(tuple(comparison.statements)),
            Paragraph(f"Source: {comparison.source}."),
        )
    return section


def paper_tables_section(results: pd.DataFrame, writer: ReportWriter) -> Section:
    section = Section("Tables I-VI: per algorithm, participant and task pair", "tables")
    section.add(
        Paragraph(
            "Rows: participant and training task; columns: metric and test task. "
            "R2 in percent (never clipped), RMSE and MAE averaged over outputs; "
            "each value the mean over the folds."
        )
    )
    for algorithm in algorithms(results):
        section.add(
            writer.table(
                f"table_{algorithm}",
                f"{figures.label(algorithm)}: R2 / RMSE / MAE",
                paper_table(results, algorithm),
                METRIC_FORMATS,
            )
        )
    return section


def caveats_section() -> Section:
    section = Section("Data caveats", "caveats")
    section.add(
        Paragraph(
            "What the recordings are, measured on the PeARL files; read before "
            "trusting any number above."
        )
    )
    for title, text in CAVEATS:
        section.add(Paragraph(f"{title}. {text}"))
    return section


def quality_section(study: StudyOutputs, writer: ReportWriter) -> Section:
    section = Section("Data quality", "quality")
    if study.quality is None:
        return section.add(
            Paragraph("No data-quality findings were recorded for this study (no quality.json).")
        )
    if not study.quality:
        return section.add(Paragraph("quality.json is present and lists no findings."))
    # the required fields first, then whatever else the findings carry (participant, row...)
    columns = list(QUALITY_FIELDS)
    for finding in study.quality:
        columns += [key for key in finding if key not in columns]
    frame = pd.DataFrame.from_records(study.quality, columns=columns)
    rank = {name: i for i, name in enumerate(SEVERITY_ORDER)}
    frame = frame.sort_values(
        "severity", key=lambda s: s.map(lambda v: rank.get(v, len(rank))), kind="stable"
    )
    counts = frame["severity"].value_counts(sort=False)
    section.add(
        Paragraph(
            "Findings by severity: " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + "."
        ),
        writer.table(
            "data_quality",
            "Data-quality findings (quality.json)",
            frame.reset_index(drop=True),
            index=False,
        ),
    )
    return section


def build_document(study: StudyOutputs, report_dir: Path, threshold: float) -> Document:
    """Every section, in reading order; figures and tables are written as they are made."""
    writer = ReportWriter(report_dir)
    results = study.results
    graphs, scores = graphs_section(results, writer)
    threshold_parts, g, ranking = threshold_sections(results, writer, threshold)
    comparisons = [
        compare_algorithm_scores(scores),
        compare_task_order(ranking),
        compare_stated_g(g),
    ]
    sections = [
        overview_section(study, writer, threshold),
        configuration_section(study, writer),
        graphs,
        heatmap_section(results, writer),
        *threshold_parts,
        trials_section(study, writer),
    ]
    figure = None
    if _has(results, "fit_seconds"):
        timing, fit = timing_section(results, writer)
        sections.append(timing)
        fit_comparison = compare_fit_times(fit)
        comparisons.append(fit_comparison)
        figure = figures.comparison_figure(comparisons[0].table, fit_comparison.table)
    sections.append(comparison_section(study, writer, comparisons, figure))
    sensitivity = sensitivity_section(study, writer)  # None without `exogen sensitivity`
    if sensitivity is not None:
        sections.append(sensitivity)
    sections += [
        paper_tables_section(results, writer),
        caveats_section(),
        quality_section(study, writer),
    ]
    return Document(
        "exogen study report",
        f"Study directory `{study.directory}`; exogen {__version__}. Reproduces the analyses of "
        f"{PAPER}.",
        sections,
    )


def build_report(study_dir: Path, *, threshold: float = THRESHOLD) -> Path:
    """Write ``<study_dir>/report/`` (index.html, report.md, figures/, tables/); return the
    path of ``index.html``. A directory without ``results.parquet`` is a ``DataError``."""
    study = load_study(study_dir)
    report_dir = Path(study_dir) / REPORT_DIR
    for folder in ("figures", "tables"):  # ours alone: stale files must not linger
        shutil.rmtree(report_dir / folder, ignore_errors=True)
    report_dir.mkdir(parents=True, exist_ok=True)
    document = build_document(study, report_dir, threshold)
    (report_dir / MARKDOWN_FILE).write_text(render_markdown(document), encoding="utf-8")
    index = report_dir / HTML_FILE
    index.write_text(render_html(document, report_dir), encoding="utf-8")
    return index
