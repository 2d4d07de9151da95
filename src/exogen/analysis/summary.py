"""The end-of-study summary: headline scores per algorithm and everything needed to read them.

First, the unseen-task skill (``exogen.analysis.unseen``: per algorithm, horizon,
prediction and training kind, the skill against each naive reference on the tasks, or
participants, the models never trained on). Per algorithm: the headline scores of the
one-task training sets (``exogen.analysis.scores.headline_scores``: the paper's transfer
matrices) and the mean seconds per fit. Beside them: the evaluation choices and the
preset's label, what was restricted and how, what was tuned to what, the data-quality
counts, the channels the guarded scaler left unscaled, and where the results are.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from exogen.analysis.forecast import skill_table
from exogen.analysis.ranking_tests import rank_test_record
from exogen.analysis.scores import headline_scores
from exogen.analysis.trust import trust_lines, trust_record
from exogen.analysis.uncertainty import Resampling
from exogen.analysis.unseen import unseen_records, unseen_task_skill
from exogen.analysis.unseen_text import unseen_lines
from exogen.layout import MARKDOWN_IDENTITY
from exogen.results import (
    ALL_OUTPUTS,
    TRAIN_SEPARATOR,
    headline_rows,
    one_task_rows,
    paper_algorithm_rows,
)


def algorithm_summary(results: pd.DataFrame, resampling: Resampling | None = None) -> pd.DataFrame:
    """One row per algorithm: the headline scores (with their bootstrap intervals given
    ``resampling``) and the mean seconds per fit and per prediction of a test set."""
    table = headline_scores(results, resampling).set_index("algorithm")
    results = headline_rows(results)
    for metric, column in (("fit_seconds", "fit_seconds"), ("predict_seconds", "predict_seconds")):
        rows = results[results["metric"] == metric].groupby("algorithm")["value"]
        table[column] = rows.mean()
        if metric == "fit_seconds":
            table["fits"] = rows.size()
    table["fits"] = table["fits"].fillna(0).astype(int)
    return table.rename_axis("algorithm").reset_index()


def restriction_notes(
    max_train_samples: Mapping[str, int],
    seed: int,
    fits: Sequence[tuple[str, Mapping[str, Any]]],
) -> list[str]:
    """Exactly what was restricted and how; ``fits`` are (algorithm, fit record) pairs."""
    if not max_train_samples:
        return ["nothing: every fit used its whole training fold"]
    notes = []
    for algorithm, limit in max_train_samples.items():
        records = [record for name, record in fits if name == algorithm]
        if not records:
            notes.append(f"{algorithm}: max_train_samples {limit} (not in this study)")
            continue
        cut = [r for r in records if r["n_train"] < r["n_train_available"]]
        text = (
            f"{algorithm}: max_train_samples {limit}: every training fold larger than "
            f"{limit} samples was replaced by a seeded random subsample of {limit} (kept in "
            f"time order; seed derived from the study seed {seed}, participant, home task "
            "and fold), inner tuning folds likewise; held-out folds and test tasks are "
            f"not cut by it (only by max_test_samples, see the choices); {len(cut)} of "
            f"{len(records)} fits were restricted"
        )
        if cut:
            sizes = [r["n_train_available"] for r in cut]
            text += f" (from {min(sizes)}-{max(sizes)} samples to {limit})"
        notes.append(text)
    return notes


def build_summary(
    *,
    results: pd.DataFrame,
    label: str,
    choices: Mapping[str, Any],
    restrictions: Sequence[str],
    tuning: pd.DataFrame,
    not_requested: Sequence[str],
    warnings: Mapping[str, int],
    quality: Mapping[str, Any],
    unscaled: Sequence[str],
    paths: Mapping[str, str],
    units: Mapping[str, Any],
    wall_seconds: float,
    resampling: Resampling | None = None,
    analyses: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The summary as plain values (written to ``summary.json``): the label and choices,
    the ``summary_analyses`` of ``results`` (``analyses`` when the caller has them: a
    rerun's are kept by ``exogen.experiments.analysis_cache``), then what was restricted
    and tuned, the warnings, the data quality, the unscaled inputs, the units, the wall
    time and the paths."""
    if analyses is None:
        analyses = summary_analyses(results, resampling)
    chosen = tuning[tuning["chosen"]] if len(tuning) else tuning
    return {
        "label": label,
        "choices": dict(choices),
        **analyses,
        "restricted": list(restrictions),
        "tuned": [
            {
                "participant": int(row.participant),
                "algorithm": row.algorithm,
                "home_task": row.home_task,
                "params": json.loads(row.params),
                "inner_r2": float(row.inner_r2),
            }
            for row in chosen.itertuples(index=False)
        ],
        "not_requested": list(not_requested),
        "warnings": dict(warnings),
        "data_quality": dict(quality),
        "unscaled_inputs": list(unscaled),
        "units": dict(units),
        "wall_seconds": wall_seconds,
        "paths": dict(paths),
    }


def summary_analyses(results: pd.DataFrame, resampling: Resampling | None = None) -> dict[str, Any]:
    """The summary's entries that follow from the results table (and ``resampling``)
    alone, as plain values: ``statistics`` (with ``resampling``: how the intervals were
    computed; each headline score and skill then has ``<name>_low`` and ``<name>_high``
    beside it), ``unseen_task_skill``, ``algorithms``, ``skill``, ``rank_test`` and
    ``trust`` (with intervals). ``unseen_task_skill`` reads every training set of
    ``results``, per training kind; the headline R^2 scores, the skill table and the rank
    test only the one-task training sets (``exogen.results.one_task_rows``; none, and no
    intervals, when every training set pools tasks or participants:
    ``unseen_task_skill`` then says it all). Every one of them reads only the
    ``summary_rows``, so they are given those alone."""
    results = summary_rows(results)
    scored = one_task_rows(results)
    scores = algorithm_summary(scored, resampling if len(scored) else None)
    skills = skill_table(scored, resampling if len(scored) else None)
    unseen = unseen_task_skill(results, resampling)
    trust = trust_record(results)
    return {
        **({"statistics": statistics_record(resampling)} if resampling else {}),
        "unseen_task_skill": unseen_records(unseen),
        "algorithms": [_plain(record) for record in scores.to_dict(orient="records")],
        "skill": [_plain(record) for record in skills.to_dict(orient="records")],
        "rank_test": rank_test_record(paper_algorithm_rows(scored)),
        **({"trust": trust} if trust else {}),
    }


def summary_rows(results: pd.DataFrame) -> pd.DataFrame:
    """The rows ``summary_analyses`` read: those averaged over the outputs (output
    ``all``), a fifth of a study's table."""
    return results[results["output"] == ALL_OUTPUTS]


def statistics_record(resampling: Resampling) -> dict[str, Any]:
    """How the summary's intervals were computed, in words and as values."""
    return {
        "method": resampling.describe(),
        "bootstrap": resampling.resamples,
        "confidence": resampling.confidence,
        "resample": resampling.scheme,
        "seed": resampling.seed,
    }


def _plain(record: Mapping[str, Any]) -> dict[str, Any]:
    plain: dict[str, Any] = {}
    for key, value in record.items():
        if isinstance(value, float) and math.isnan(value):
            plain[key] = None
        elif hasattr(value, "item"):
            plain[key] = value.item()
        else:
            plain[key] = value
    return plain


def _number(value: float | None, digits: int = 2) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


SUMMARY_HEADERS = (
    ("algorithm", "algorithm"),
    ("within_task_r2", "within-task R² %"),
    ("cross_task_r2", "cross-task R² % (mean)"),
    ("cross_task_median_r2", "cross-task R² % (median)"),
    ("fit_seconds", "fit s"),
    ("fits", "fits"),
)


def summary_cells(row: Mapping[str, Any]) -> list[str]:
    return [
        row["algorithm"],
        _number(row["within_task_r2"]),
        _number(row["cross_task_r2"]),
        _number(row["cross_task_median_r2"]),
        _number(row["fit_seconds"], 4),
        str(row["fits"]),
    ]


def summary_lines(summary: Mapping[str, Any]) -> list[str]:
    """The notes printed under the table: how to read the numbers."""
    lines = [f"Label: {summary['label']}"]
    lines += [f"{name}: {value}" for name, value in summary["choices"].items()]
    lines += interval_lines(summary)
    lines += rank_test_lines(summary.get("rank_test"))
    lines += [f"Restricted: {note}" for note in summary["restricted"]]
    lines += _tuning_lines(summary["tuned"])
    lines += skill_lines(summary.get("skill", []))
    lines += trust_lines(summary.get("trust"))
    if summary["not_requested"]:
        lines.append(
            "Available but not in this study's algorithms: " + ", ".join(summary["not_requested"])
        )
    lines.append(quality_line(summary["data_quality"]))
    lines += [f"Not scaled: {note}" for note in summary["unscaled_inputs"]] or [
        "Not scaled: none (no input channel was near-constant in a training fold)"
    ]
    for message, count in summary["warnings"].items():
        lines.append(f"Warning x{count}: {message}")
    lines += changed_lines(summary["units"])
    lines.append(units_line(summary["units"], summary["wall_seconds"]))
    lines += [f"{name}: {path}" for name, path in summary["paths"].items()]
    return lines


#: the headline scores with an interval (``scores.HEADLINE_STATISTICS``), as the lines name them
INTERVAL_NAMES = {
    "within_task_r2": "within-task",
    "cross_task_r2": "cross-task mean",
    "cross_task_median_r2": "cross-task median",
}


def _with_interval(row: Mapping[str, Any], key: str) -> str:
    """``77.00 [74.04, 79.94]``, or the number alone when the row has no interval."""
    if f"{key}_low" not in row:
        return _number(row[key])
    return f"{_number(row[key])} [{_number(row[f'{key}_low'])}, {_number(row[f'{key}_high'])}]"


def interval_lines(summary: Mapping[str, Any]) -> list[str]:
    """Per algorithm, each headline R^2 with its interval (none without ``statistics``)."""
    if "statistics" not in summary:
        return []
    return [f"Intervals: {summary['statistics']['method']}"] + [
        f"R² % of {row['algorithm']}: "
        + "; ".join(f"{name} {_with_interval(row, key)}" for key, name in INTERVAL_NAMES.items())
        for row in summary["algorithms"]
    ]


def rank_test_lines(record: Mapping[str, Any] | None) -> list[str]:
    """The Friedman test and the Nemenyi groups in one line (none without a test)."""
    if record is None:
        return []
    ranks = ", ".join(f"{name} {rank:.2f}" for name, rank in record["mean_ranks"].items())
    groups = "; ".join(", ".join(clique) for clique in record["cliques"]) or "none"
    return [
        f"Mean ranks over {record['blocks']} {record['cells']}-task cells ({record['metric']}, "
        f"1 = best): {ranks}; Friedman chi2 {record['friedman_chi2']:.2f} "
        f"(p = {record['friedman_p']:.2g}); Nemenyi critical difference "
        f"{record['critical_difference']:.2f} at alpha {record['alpha']:g}; not told apart: "
        f"{groups}"
    ]


def changed_lines(units: Mapping[str, Any]) -> list[str]:
    """The inputs that changed since the study was last written, and how many units that
    computed again (none for a first run, or a summary written before it was recorded)."""
    changed = units.get("changed_inputs", [])
    if not changed:
        return []
    return [
        f"Changed since this study was written: {'; '.join(changed)}: {units['computed']} "
        f"unit(s) computed again, {units['reused']} reused"
    ]


def units_line(units: Mapping[str, Any], wall_seconds: float) -> str:
    """How many units were computed (and of them recomputed after a change of code or
    libraries, and why), how many reused, and the wall time."""
    because = units.get("recomputed_because", {})
    recomputed = (
        f" ({units['recomputed']} recomputed: "
        + "; ".join(f"{reason} x{count}" for reason, count in because.items())
        + ")"
        if because
        else ""
    )
    return (
        f"Units: {units['computed']} computed{recomputed}, {units['reused']} reused from the "
        f"unit store; wall time {wall_seconds:.1f} s"
    )


def skill_lines(skill: Sequence[Mapping[str, Any]]) -> list[str]:
    """Per prediction kind and reference, each algorithm's cross-task median skill (and
    the share of cross-task cells above 0) at every horizon."""
    lines = []
    groups: dict[tuple[str, str], dict[str, list[str]]] = {}
    for row in skill:
        cells = groups.setdefault((row["prediction"], row["reference"]), {})
        share = row["cross_positive_share"]
        text = f"h{row['horizon']} {_with_interval(row, 'cross_median')}"
        text += f" ({_number(None if share is None else 100 * share, 0)}% > 0)"
        cells.setdefault(row["algorithm"], []).append(text)
    for (prediction, reference), by_algorithm in groups.items():
        lines.append(
            f"Skill vs {reference} ({prediction}), cross-task median and share of cells > 0: "
            + "; ".join(f"{name}: {', '.join(texts)}" for name, texts in by_algorithm.items())
        )
    return lines


def _tuning_lines(tuned: Sequence[Mapping[str, Any]]) -> list[str]:
    """How often each value was chosen, per algorithm (each choice is in ``tuning.csv``)."""
    if not tuned:
        return ["Tuned: nothing (no algorithm of this study has a tuning grid)"]
    what = _sets({str(choice["home_task"]) for choice in tuned})[:-1]  # one of them
    counts: dict[str, Counter[str]] = {}
    for choice in tuned:
        counts.setdefault(choice["algorithm"], Counter())[json.dumps(choice["params"])] += 1
    return [
        f"Tuned by inner CV on each {what}: {algorithm}: "
        + ", ".join(f"{params} x{n}" for params, n in chosen.most_common())
        + f" (of {sum(chosen.values())} participant x {what} choices; see tuning.csv)"
        for algorithm, chosen in counts.items()
    ]


def summary_markdown(summary: Mapping[str, Any]) -> str:
    """The summary as Markdown (``summary.md``)."""
    header = "| " + " | ".join(h for _, h in SUMMARY_HEADERS) + " |"
    rule = "|" + "|".join("---" if k == "algorithm" else "---:" for k, _ in SUMMARY_HEADERS) + "|"
    rows = ["| " + " | ".join(summary_cells(row)) + " |" for row in summary["algorithms"]]
    notes = [f"- {line}" for line in summary_lines(summary)]
    if "study" in summary:
        notes.append(MARKDOWN_IDENTITY + str(summary["study"]))
    unseen = [f"- {line}" for line in headline_lines(summary)]
    head = ["# exogen study", "", "## Unseen tasks", "", *unseen, "", "## Scores", ""]
    return "\n".join([*head, header, rule, *rows, "", *notes, ""])


def headline_lines(summary: Mapping[str, Any]) -> list[str]:
    """What a clinic needs first, and the closing lines of ``exogen study``: the answer
    chosen beside the study (``unseen_task_answer``: a model trained on the other tasks,
    chosen without the task it is scored on), then the skill on unseen tasks of the
    study's own models (``exogen.analysis.unseen_text.unseen_lines``); none for a summary
    written before they existed."""
    answer = summary.get("unseen_task_answer")
    lines = [*answer_lines(answer)] if answer else []
    if "unseen_task_skill" not in summary:
        return lines
    return lines + unseen_lines(summary["unseen_task_skill"])


def answer_lines(answer: Mapping[str, Any]) -> list[str]:
    """The sentences of the unseen-task answer and where the full search is."""
    head = (
        "Trained on the other tasks (every valid sample), a model chosen without the task "
        f"it is scored on ({answer['chosen_by']}; {answer['folder']}):"
    )
    tail = (
        "The full search (gradient boosting on ridge's residual among its candidates): "
        "`exogen choose` (docs/forecasting.md)."
    )
    return [head, *answer["conclusion"], tail]


def quality_line(quality: Mapping[str, Any]) -> str:
    """One line: how many findings, and where to read them."""
    counts = quality["counts"]
    return (
        f"Data quality of the files used: {counts['error']} error(s), {counts['warning']} "
        f"warning(s), {counts['info']} info ({quality['path']}; `exogen data quality` "
        "explains each)"
    )


def unscaled_notes(fits: Sequence[tuple[int, str, Mapping[str, Any]]]) -> list[str]:
    """Per channel, the (participant: home tasks) where it was only centred.

    ``fits`` are (participant, home task, fit record) triples; a record lists the channels
    its scaler left unscaled under ``unscaled_inputs``."""
    where: dict[str, dict[int, set[str]]] = {}
    for participant, home_task, record in fits:
        for column in record.get("unscaled_inputs", []):
            where.setdefault(column, {}).setdefault(participant, set()).add(home_task)
    return [
        f"{column}: near-constant in the training fold, centred but not divided by its "
        "standard deviation, for "
        + "; ".join(
            f"participant {participant} ({_sets(tasks)} {', '.join(sorted(tasks))})"
            for participant, tasks in sorted(by_participant.items())
        )
        for column, by_participant in sorted(where.items())
    ]


def _sets(names: set[str]) -> str:
    """``home tasks``, or ``training sets`` when one of ``names`` pools tasks (``H+V``)."""
    return "training sets" if any(TRAIN_SEPARATOR in name for name in names) else "home tasks"
