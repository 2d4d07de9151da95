"""Threshold analysis (the paper's Fig. 5): task generalizability G within each
algorithm, where only the edges at or above the threshold count."""

from __future__ import annotations

import numpy as np

from exogen.analysis.findings import reaching
from exogen.analysis.threshold_sweep import SWEEP, below_sweep, best_transfers, reach_sweep
from exogen.report.context import ReportContext
from exogen.report.document import FigureBlock, Paragraph, Section
from exogen.report.figures.bars import threshold_figure
from exogen.report.figures.threshold_sweep import threshold_sweep_figure
from exogen.report.labels import label
from exogen.report.tables import PERCENT


def build(context: ReportContext) -> Section:
    g, threshold = context.generalizability, context.threshold
    formula = (
        f"G(home) = (1/(T-1)) * sum over dest != home of R²(home->dest) * "
        f"[R²(home->dest) >= {threshold:g}], with T = {len(g.columns)} tasks."
    )
    counts = "; ".join(
        f"{label(r.algorithm)} {r.reached} of {r.transfers}"
        for r in reaching(context.matrices, threshold).itertuples()
    )
    section = Section(
        f"Which transfers reach {threshold:g}% R²: threshold analysis (Fig. 5)", "threshold"
    ).add(
        Paragraph(formula),
        Paragraph(f"Edges at or above {threshold:g}% (they alone count in G): {counts}."),
    )
    sweep = _sweep_figure(context)
    if not np.nanmax(g.to_numpy(float), initial=0.0) > 0:
        below = "; the figure below shows where each algorithm's transfers stop" if sweep else ""
        section.add(
            Paragraph(
                f"No transfer reaches {threshold:g}%, so G is 0 for every algorithm and task "
                f"and Fig. 5 would be empty bars: it is not drawn{below}."
            )
        )
    else:
        section.add(_fig5(context))
    if sweep is not None:
        section.add(sweep)
    return section.add(
        context.writer.table(
            "threshold_G",
            f"G per algorithm and task (%), threshold {threshold:g}%",
            g.rename(index=label),
            default=PERCENT,
            source="results.parquet",
        ),
    )


def _fig5(context: ReportContext) -> FigureBlock:
    g, threshold = context.generalizability, context.threshold
    return context.writer.figure(
        "fig5_threshold",
        "Task generalizability within each algorithm",
        f"G per home task for each algorithm at the {threshold:g}% threshold.",
        threshold_figure(g, threshold),
        f"Bar charts of G (%) per home task, one panel per algorithm ({len(g)}), at the "
        f"{threshold:g}% threshold; G from {np.nanmin(g.to_numpy(float)):.2f}% to "
        f"{np.nanmax(g.to_numpy(float)):.2f}%.",
    )


def _sweep_figure(context: ReportContext) -> FigureBlock | None:
    """The share of transfers and held-out scores reaching every threshold, with a caption
    naming each algorithm's best transfer (None when no matrix holds a transfer)."""
    best = best_transfers(context.matrices)
    if best.empty:
        return None
    threshold = context.threshold
    top = best.loc[best["r2"].idxmax()]
    below, total = below_sweep(context.matrices)
    bests = "; ".join(
        f"{label(r.algorithm)} {r.home_task}→{r.test_task} {r.r2:.1f}%" for r in best.itertuples()
    )
    return context.writer.figure(
        "threshold_sweep",
        "Which transfers reach each R² threshold",
        f"For every threshold from {SWEEP[0]:g}% to {SWEEP[-1]:g}% R², the share of each "
        f"algorithm's task transfers (left) and held-out scores (right) at or above it; the "
        f"dashed line is the threshold of this analysis ({threshold:g}%). Each algorithm's "
        f"best transfer: {bests}. {below} of the {total} transfers lie below "
        f"{SWEEP[0]:g}%, left of the axis.",
        threshold_sweep_figure(reach_sweep(context.matrices), threshold),
        f"Step lines, two panels, one line per algorithm ({len(context.matrices)}): the share "
        f"(%) of transfers and of held-out scores with R² at or above each threshold; the "
        f"best transfer of any algorithm is {label(top['algorithm'])} {top['home_task']}→"
        f"{top['test_task']} at {top['r2']:.1f}%.",
    )
