"""The section "Does the published result hold?", shown when the study directory holds
the output of ``exogen sensitivity`` (``DIR/sensitivity/``): the grid, a conclusion
computed from its tables (``sensitivity_text``), the scores of every variant and
algorithm, and the three diagnoses (outputs, input shift, shift against transfer)."""

from __future__ import annotations

import pandas as pd

from exogen.analysis.diagnosis import SHIFT_MEASURES
from exogen.layout import StudyDir
from exogen.report.context import ReportContext
from exogen.report.document import Block, Bullets, Paragraph, Section
from exogen.report.figures.sensitivity import scores_figure, shift_figure
from exogen.report.labels import label
from exogen.report.sections.sensitivity_text import conclusion, grid_text, restriction_text
from exogen.report.sensitivity_data import SensitivityOutputs, load_sensitivity, score_matrix
from exogen.report.study import StudyOutputs
from exogen.report.tables import PERCENT, Formatter, number
from exogen.report.writer import ReportWriter

TITLE = "Does the published result hold?"
#: where the tables of the section come from (the grid's folder in the study folder)
SOURCE = "sensitivity/"
ANCHOR = "sensitivity"
VARIANT_FORMATS = {
    "best_cross_task_r2": PERCENT,
    "mean_within_task_r2": PERCENT,
    "kendall_tau": number(".2f"),
    "kendall_p": number(".3f"),
    "mean_abs_difference": PERCENT,
    "algorithms": number("d"),
    "below_zero": number("d"),
    "median_below_zero": number("d"),
    "algorithms_compared": number("d"),
    "history": number("d"),
    "horizon": number("d"),
}
#: an axis value is a name or a number of steps, shown as it is (not as a change)
EFFECT_FORMATS: dict[str, Formatter] = {
    "value": str,
    "reference": str,
    "pairs": number("d"),
    "algorithm_pairs": number("d"),
}


def build(context: ReportContext) -> Section | None:
    """The section, or None when the study directory holds no sensitivity results."""
    data = load_sensitivity(context.study.directory)
    if data is None:
        return None
    writer = context.writer
    return Section(TITLE, ANCHOR).add(
        Paragraph(grid_text(data)),
        Paragraph(restriction_text(data)),
        Paragraph("Conclusion, every sentence computed from the tables below:"),
        Bullets(tuple(conclusion(data))),
        writer.figure(
            "sensitivity_scores",
            "Scores per variant and algorithm",
            "Left: within-task R² (held-out folds of the home task). Right: the cross-task "
            "score (mean off-diagonal R² of the participant-averaged transfer matrix, the "
            "paper's graph score), the paper's published scores in the first row. Negative "
            "cells are hatched; labels keep the true values.",
            scores_figure(data.table),
            f"Two heat-maps, within-task R² and cross-task score (%) per variant "
            f"({len(data.variants)} rows) and algorithm ({data.table['algorithm'].nunique()} "
            f"columns), the paper's scores in the first row; cross-task scores from "
            f"{data.table['cross_task_r2'].min():.2f}% to "
            f"{data.table['cross_task_r2'].max():.2f}%.",
        ),
        *_score_tables(data, writer),
        *_output_blocks(data, context),
        *_shift_blocks(data, context.study, writer),
    )


def _score_tables(data: SensitivityOutputs, writer: ReportWriter) -> list[Block]:
    summary = data.variants.assign(best_algorithm=data.variants["best_algorithm"].map(label))
    return [
        writer.table(
            "sensitivity_variants",
            "Variants: algorithms below zero across tasks, best algorithm, agreement with the "
            "paper (Kendall tau of the ranking, mean absolute difference in points)",
            summary,
            VARIANT_FORMATS,
            index=False,
            source=SOURCE,
        ),
        writer.table(
            "sensitivity_cross_task",
            "Cross-task score per variant and algorithm (%)",
            score_matrix(data.table, "cross_task_r2"),
            default=PERCENT,
            source=SOURCE,
        ),
        writer.table(
            "sensitivity_within_task",
            "Within-task R² per variant and algorithm (%)",
            score_matrix(data.table, "within_task_r2"),
            default=PERCENT,
            source=SOURCE,
        ),
        writer.table(
            "sensitivity_axis_effects",
            "What one choice changes, all else equal (median over variant pairs, points)",
            data.effects,
            EFFECT_FORMATS,
            default=number("+.2f"),
            index=False,
            source=SOURCE,
        ),
    ]


def _output_blocks(data: SensitivityOutputs, context: ReportContext) -> list[Block]:
    """Diagnosis 1: R^2 per output in the default variant (none if it has no rows)."""
    default = data.default
    outputs = data.output_r2[data.output_r2["variant"] == default["variant"]]
    if outputs.empty:
        return []
    wide = outputs.assign(algorithm=outputs["algorithm"].map(label)).pivot(
        index="output", columns="algorithm", values=["within_task_r2", "cross_task_r2"]
    )
    wide = wide.reindex(index=pd.unique(outputs["output"]))
    folder = StudyDir(context.study.directory).sensitivity
    return [
        Paragraph(
            "Diagnosis 1, which outputs are predictable at all: R² per output in the "
            f"default variant ({default['variant']}); the other variants are in "
            f"`sensitivity/{folder.output_summary_csv.name}`, every participant and task pair "
            f"in `sensitivity/{folder.output_cells.name}`."
        ),
        context.writer.table(
            "sensitivity_output_r2",
            "R² per output, default variant (%): within-task and cross-task",
            wide,
            default=PERCENT,
            source=SOURCE,
        ),
    ]


def _shift_blocks(
    data: SensitivityOutputs, study: StudyOutputs, writer: ReportWriter
) -> list[Block]:
    """Diagnoses 2 and 3: input shift per input, and its correlation with transfer."""
    default = data.default
    shift = data.shift[data.shift["selection"] == default["selection"]]
    if shift.empty:
        return [Paragraph("No input-shift table was recorded for the default selection.")]
    rho = data.correlation[data.correlation["variant"] == default["variant"]]
    return [
        Paragraph(
            "Diagnosis 2, input shift: per input and (participant, home, destination) pair, "
            "the fraction of destination samples outside the range of the home task's "
            "samples, and the standardized mean difference (destination minus home mean, "
            f"over the pooled standard deviation), on the {default['selection']} samples. "
            "Diagnosis 3: Spearman's rho across pairs between a pair's shift ("
            + "; ".join(f"{k}: {v}" for k, v in SHIFT_MEASURES.items())
            + ") and its transfer R²."
        ),
        writer.figure(
            "sensitivity_shift",
            "Input shift and transfer",
            "Left: mean over pairs per input. Right: each participant x task pair of the "
            "default variant, its out-of-range fraction (over the inputs its models use) "
            "against the transfer R² of each algorithm.",
            shift_figure(shift, study.results, _default_inputs(study, shift), rho),
            "Left: bar chart of the mean fraction of destination samples outside the home "
            f"task's range, per input ({shift['input'].nunique()} inputs). Right: scatter "
            "of each participant and task pair's out-of-range fraction against its transfer "
            "R², one marker per algorithm.",
        ),
        writer.table(
            "sensitivity_shift",
            f"Input shift per input over the pairs ({default['selection']} samples)",
            _shift_per_input(shift),
            {"smd_mean": number(".2f"), "abs_smd_mean": number(".2f")},
            default=number(".3f"),
            source=SOURCE,
        ),
        writer.table(
            "sensitivity_shift_correlation",
            "Spearman's rho between shift and transfer R², default variant",
            rho.assign(algorithm=rho["algorithm"].map(label)).drop(columns="variant"),
            {"rho": number(".3f"), "p_value": number(".3g"), "pairs": number("d")},
            index=False,
            source=SOURCE,
        ),
    ]


def _shift_per_input(shift: pd.DataFrame) -> pd.DataFrame:
    """Per input, the out-of-range fraction (mean, max) and the SMD (mean, mean |SMD|)."""
    return (
        shift.assign(abs_smd=shift["smd"].abs())
        .groupby("input", sort=False)
        .agg(
            out_of_range_mean=("out_of_range", "mean"),
            out_of_range_max=("out_of_range", "max"),
            smd_mean=("smd", "mean"),
            abs_smd_mean=("abs_smd", "mean"),
        )
    )


def _default_inputs(study: StudyOutputs, shift: pd.DataFrame) -> list[str]:
    """The inputs of the default variant's models (from its choices), else every input."""
    recorded = (study.provenance or {}).get("choices", {}).get("inputs")
    if isinstance(recorded, list) and recorded:
        return [str(name) for name in recorded]
    return list(pd.unique(shift["input"]))
