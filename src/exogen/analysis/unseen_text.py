"""The unseen-task headline in words: the summary's lines, the CLI's closing lines and the
report's first finding, each computed from ``summary.json``'s ``unseen_task_skill``
records (``exogen.analysis.unseen``), so none can contradict the numbers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from exogen.analysis.forecast import REFERENCE_NAMES, REFERENCES, ROUNDING, STEP_MS, is_learned
from exogen.analysis.names import display_name

Record = Mapping[str, Any]

#: what a study without skill rows would set to have them, and to train on several tasks
NO_SKILL = (
    "the results hold no skill against a naive reference: set `references: [same_step, "
    "zero_delta]` to score every model against constant velocity and persistence, and "
    "`training: {kind: leave_one_task_out}` to train each model on every task but the one "
    "it is scored on"
)


def _skill(value: float | None) -> str:
    return "n/a" if value is None else f"{value:+.2f}"


def _interval(record: Record) -> str:
    low, high = record.get("median_low"), record.get("median_high")
    return "" if low is None or high is None else f" [{_skill(low)}, {_skill(high)}]"


def _groups(records: Sequence[Record]) -> dict[tuple[str, str, str], list[Record]]:
    """The records by (training kind, prediction, reference), in the records' order."""
    groups: dict[tuple[str, str, str], list[Record]] = {}
    for record in records:
        key = (record["training"], record["prediction"], record["reference"])
        groups.setdefault(key, []).append(record)
    return groups


def unseen_lines(records: Sequence[Record]) -> list[str]:
    """One line per training kind, prediction kind and reference: each algorithm's median
    unseen-task skill at every horizon, its interval, share above 0 and cells."""
    if not records:
        return [f"Unseen-task skill: none; {NO_SKILL}."]
    lines = []
    for (training, prediction, reference), group in _groups(records).items():
        by_algorithm: dict[str, list[str]] = {}
        for r in group:
            by_algorithm.setdefault(r["algorithm"], []).append(
                f"h{r['horizon']} {_skill(r['median'])}{_interval(r)} "
                f"({r['positive_share']:.0%} > 0 of {r['cells']})"
            )
        lines.append(
            f"Unseen-task skill vs {REFERENCE_NAMES[reference]}, trained on {training} "
            f"({prediction}), median [interval] and share of cells > 0: "
            + "; ".join(f"{name}: {', '.join(texts)}" for name, texts in by_algorithm.items())
        )
    return lines


def _trained_on(record: Record) -> str:
    """``Trained on 5 tasks``, ``Trained on other participants' recordings of 1 task``."""
    n = int(record["n_train_tasks"])
    tasks = "one task" if n == 1 else f"{n} tasks"
    text = f"other participants' recordings of {tasks}" if record["other_participants"] else tasks
    shots = int(record["shots"])
    return f"Trained on {text}" + (f" and {shots} samples of the test task" if shots else "")


def _never_saw(record: Record) -> str:
    if record["other_participants"]:
        return "the participant it never saw"
    return "the rest of the task" if int(record["shots"]) else "the task it never saw"


def _horizons(values: Sequence[int]) -> str:
    steps = " and ".join(str(h) for h in values)
    ms = " and ".join(str(h * STEP_MS) for h in values)
    return f"horizon{'s' if len(values) > 1 else ''} {steps} ({ms} ms)"


def _best(group: Sequence[Record]) -> tuple[str, list[Record]]:
    """The learned algorithm above 0 at the most horizons (then the highest median), and
    its records above 0; or the best median of all with no record when none is above."""
    learned = [r for r in group if is_learned(r["algorithm"]) and r["median"] is not None]
    winners: dict[str, list[Record]] = {}
    for record in learned:
        if record["median"] > ROUNDING:
            winners.setdefault(record["algorithm"], []).append(record)
    if not winners:
        return "", []
    name = max(winners, key=lambda a: (len(winners[a]), sum(r["median"] for r in winners[a])))
    return name, winners[name]


def _unsettled(won: Sequence[Record]) -> str:
    """The horizons where a median above 0 has an interval that reaches 0 or below: there
    the cells do not settle that the model beats the reference."""
    open_at = [
        int(r["horizon"])
        for r in won
        if r.get("median_low") is not None and r["median_low"] <= ROUNDING
    ]
    if not open_at:
        return ""
    return f" At {_horizons(open_at)} the interval reaches 0: not settled there."


def _finding(group: Sequence[Record]) -> str | None:
    """The sentence of one (training kind, prediction, reference) group."""
    learned = [r for r in group if is_learned(r["algorithm"]) and r["median"] is not None]
    if not learned:
        return None
    first = learned[0]
    opening = f"{_trained_on(first)}, "
    reference = REFERENCE_NAMES[first["reference"]]
    name, won = _best(learned)
    if won:
        medians = " and ".join(f"{_skill(r['median'])}{_interval(r)}" for r in won)
        shares = " and ".join(f"{r['positive_share']:.0%}" for r in won)
        cells = sorted({int(r["cells"]) for r in won})
        return (
            f"{opening}{display_name(name)} beats {reference} on {_never_saw(first)} at "
            f"{_horizons([int(r['horizon']) for r in won])} (median skill {medians}, above 0 "
            f"on {shares} of its {' / '.join(map(str, cells))} cells; {first['prediction']} "
            "prediction)." + _unsettled(won)
        )
    top = max(learned, key=lambda r: r["median"])
    horizons = sorted({int(r["horizon"]) for r in learned})
    return (
        f"{opening}no learned model beats {reference} on {_never_saw(first)} at any tested "
        f"horizon ({', '.join(map(str, horizons))} step{'' if horizons == [1] else 's'}, "
        f"{first['prediction']} prediction); "
        f"the best median skill is {_skill(top['median'])}{_interval(top)} "
        f"({display_name(top['algorithm'])}, horizon {int(top['horizon'])})."
    )


def unseen_findings(records: Sequence[Record] | None) -> list[str]:
    """The report's first findings: per training kind and prediction kind, against the
    hardest reference present (constant velocity first), which learned model beats it
    on the unseen cells and where, or that none does; without skill rows, what would add
    them. None (no records known, e.g. an old summary): no sentence."""
    if records is None:
        return []
    if not records:
        return [f"No headline on unseen tasks: {NO_SKILL}."]
    sentences = []
    groups = _groups(records)
    for training, prediction in dict.fromkeys((k[0], k[1]) for k in groups):
        for reference in REFERENCES:  # the hardest present alone
            if (training, prediction, reference) in groups:
                sentence = _finding(groups[(training, prediction, reference)])
                if sentence is not None:
                    sentences.append(sentence)
                break
    return sentences
