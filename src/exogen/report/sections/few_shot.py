"""How much of the new task? The few-shot curve (``training: few_shot``): the score on a
destination task against the first n of its samples added to training (refitted, or the
home-task model adapted online), and per task pair the smallest n reaching the config's
target, with an interval over the folds."""

from __future__ import annotations

from exogen.analysis.few_shot import few_shot_curve, fold_bootstrap, shots_to_reach
from exogen.analysis.uncertainty import Resampling
from exogen.config.study import build_config
from exogen.report.context import ReportContext
from exogen.report.document import Paragraph, Section
from exogen.report.figures.few_shot import few_shot_alt, few_shot_figure
from exogen.report.tables import PERCENT
from exogen.training.kinds.few_shot import DEFAULT_TARGET

METRIC_LABEL = "R² (%)"


def build(context: ReportContext) -> Section | None:
    """None unless the study added samples of the destination tasks (shots > 0)."""
    results = context.results
    if "shots" not in results or not (results["shots"] > 0).any() or not context.study.config:
        return None
    config = build_config(context.study.config)
    # the shots of a cross_participant study are scored against the few-shot default
    target = getattr(config.training, "target", DEFAULT_TARGET)
    curve = few_shot_curve(results)
    reach = shots_to_reach(results, target, interval=fold_bootstrap(Resampling.of(config)))
    reached = int(reach["reached"].sum())
    return Section("How much of the new task? Few-shot curves", "few-shot").add(
        Paragraph(
            f"The first n samples (in time order) of each destination task are added to the "
            f"home task's training folds and the model is scored on the rest of that task; "
            f"'adapted' is the home-task model updated online on them. {reached} of "
            f"{len(reach)} task pairs reach the target R² of {target:g}% at one of the "
            f"tested counts."
        ),
        context.writer.figure(
            "few_shot",
            "Score on a new task against its samples added to training",
            "Mean over participants and task pairs; the dotted line is the target.",
            few_shot_figure(curve, METRIC_LABEL, target),
            few_shot_alt(curve, METRIC_LABEL),
        ),
        context.writer.table(
            "shots_to_reach",
            f"Smallest number of samples reaching R² {target:g}% per task pair",
            reach,
            {"value": PERCENT},
            index=False,
            source="results.parquet",
        ),
    )
