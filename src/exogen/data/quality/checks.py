"""The checks on loaded task frames (``exogen.data.processed``), one function each.

Every check reads a canonical frame (participant, task, the 16 signals, recording, block,
row) and returns findings; none of them changes the frame. ``FRAME_CHECKS`` is the list
``assess_frame`` runs; ``participant_checks`` compares one participant's tasks.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from exogen.data.quality.findings import Finding, Where
from exogen.data.quality_limits import QualityLimits, Severity
from exogen.data.schema import (
    BLOCK,
    INPUTS,
    INTEGRATED_ANGLES,
    PARTICIPANT,
    RECORDING,
    ROW,
    TASK,
    USER_ACTION,
)

WARNING = Severity.WARNING


def where_of(frame: pd.DataFrame) -> Where:
    """Participant, task and file of a loaded frame."""
    source = frame.attrs.get("source")
    return Where(
        participant=int(frame[PARTICIPANT].iloc[0]),
        task=str(frame[TASK].iloc[0]),
        file=None if source is None else str(source),
    )


@dataclass(frozen=True)
class Spread:
    """How much a channel varies: population std and its most common value's share."""

    std: float
    mode: float
    mode_fraction: float

    def near_constant(self, limits: QualityLimits) -> bool:
        return self.std < limits.min_std or self.mode_fraction >= limits.max_mode_fraction


def spread_of(values: np.ndarray) -> Spread:
    uniques, counts = np.unique(values, return_counts=True)
    top = int(np.argmax(counts))
    return Spread(float(np.std(values)), float(uniques[top]), float(counts[top] / len(values)))


def constant_channel(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    findings = []
    for column in INPUTS:
        spread = spread_of(frame[column].to_numpy())
        if spread.near_constant(limits):
            findings.append(
                where.finding(
                    WARNING,
                    "constant_channel",
                    f"{column} is near-constant (std {spread.std:.3g}; {spread.mode:g} on "
                    f"{spread.mode_fraction:.1%} of rows): a dead or stuck channel carries no "
                    "information here, and a scaler fitted on this file divides by almost "
                    "nothing",
                    column=column,
                    value=spread.std,
                )
            )
    return findings


def _saturation(
    frame: pd.DataFrame, limits: QualityLimits
) -> Iterator[tuple[str, str, float, float]]:
    """(column, side, bound, fraction of rows at it) of each effort at a bound often enough
    to report (``saturation_info``)."""
    low, high = limits.effort_bounds
    for column in USER_ACTION:
        values = frame[column].to_numpy()
        for side, bound, at_bound in (
            ("upper", high, values >= high),
            ("lower", low, values <= low),
        ):
            fraction = float(at_bound.mean())
            if fraction >= limits.saturation_info:
                yield column, side, bound, fraction


def saturated_channel(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    return [
        where.finding(
            WARNING if fraction >= limits.saturation_warning else Severity.INFO,
            "saturated_channel",
            f"{column} sits at its {side} bound {bound:g} on {fraction:.1%} of rows: the effort "
            "is clipped there, so a model cannot see how hard the wearer works, and errors on "
            "the clipped rows flatter it",
            column=column,
            value=fraction,
        )
        for column, side, bound, fraction in _saturation(frame, limits)
    ]


def _copies(frame: pd.DataFrame) -> list[tuple[str, str]]:
    """(copy, original) of every input equal on every row to an earlier input, each copy
    named once, against the first column it copies."""
    pairs: list[tuple[str, str]] = []
    copies: set[str] = set()
    values = {column: frame[column].to_numpy() for column in INPUTS}  # each read once
    for i, original in enumerate(INPUTS):
        if original in copies:
            continue
        for column in INPUTS[i + 1 :]:
            if column not in copies and np.array_equal(values[original], values[column]):
                copies.add(column)
                pairs.append((column, original))
    return pairs


def duplicate_column(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    return [
        where.finding(
            WARNING,
            "duplicate_column",
            f"{column} is an exact copy of {original} on every row: one input less than it "
            "seems (collinear inputs; an importance or threshold analysis cannot tell the two "
            "apart)",
            column=column,
            value=original,
        )
        for column, original in _copies(frame)
    ]


def angle_drift(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    """Range and end-minus-start of each integrated angle, per recording."""
    findings = []
    for recording, rows in frame.groupby(RECORDING, sort=True):
        first_row = int(rows[ROW].iloc[0])
        for column in INTEGRATED_ANGLES:
            angle = rows[column].to_numpy()
            spread = float(angle.max() - angle.min())
            net = float(angle[-1] - angle[0])
            if spread > limits.max_angle_range:
                findings.append(
                    where.finding(
                        WARNING,
                        "angle_range",
                        f"{column} spans {spread:.0f} deg in recording {recording}, more than "
                        f"a joint can move ({limits.max_angle_range:g}): the open-loop gyro "
                        "integral drifts, so the angle as an input encodes time, not posture",
                        column=column,
                        row=first_row,
                        value=spread,
                    )
                )
            if abs(net) > limits.max_angle_drift:
                findings.append(
                    where.finding(
                        WARNING,
                        "angle_drift",
                        f"{column} ends {net:+.0f} deg from where recording {recording} "
                        "started although the task is cyclic: integration drift; tasks and "
                        "folds see different angle ranges, which decides cross-task scores",
                        column=column,
                        row=first_row,
                        value=net,
                    )
                )
    return findings


def recording_starts(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    """Each recording start after row 0: a join if the angles restart at 0, else a NaN row.

    The loader starts a recording wherever the backward deltas are NaN. A true join
    restarts the filters, so the angles are back near 0; if they are not, the NaN is a
    missing value inside one recording and the loader has split it in two.
    """
    starts = np.flatnonzero(np.diff(frame[RECORDING].to_numpy()) != 0) + 1
    findings = []
    for position in starts:
        row = int(frame[ROW].iloc[position])
        here = frame[list(INTEGRATED_ANGLES)].iloc[position].to_numpy()
        before = frame[list(INTEGRATED_ANGLES)].iloc[position - 1].to_numpy()
        angles = ", ".join(
            f"{b:.0f} -> {abs(h) if round(h, 1) == 0 else h:.1f}"
            for b, h in zip(before, here, strict=True)
        )
        if np.all(np.abs(here) <= limits.restart_tolerance):
            findings.append(
                where.finding(
                    WARNING,
                    "recording_join",
                    f"two recordings are joined at row {row} (angles restart: {angles} deg): "
                    "no difference, window or contiguous fold may span it",
                    row=row,
                    value=float(here[0] - before[0]),
                )
            )
        else:
            findings.append(
                where.finding(
                    WARNING,
                    "nan_row",
                    f"row {row} has NaN backward deltas but the angles continue ({angles} "
                    "deg): a missing value inside a recording, which the loader treats as a "
                    "recording start and so splits the recording",
                    row=row,
                    value=float(here[0]),
                )
            )
    return findings


def _blocks(frame: pd.DataFrame) -> pd.DataFrame:
    """Per threshold block (by number, ascending; every loader numbers them with
    integers): its rows, its first row and its first biceps and triceps thresholds that
    are not NaN, as ``groupby(block).first()`` gives them, computed with numpy (a
    frame's groupby cost more than the rest of its checks)."""
    block = frame[BLOCK].to_numpy()
    numbers, first, rows = np.unique(block, return_index=True, return_counts=True)
    columns = {"rows": rows, "first_row": frame[ROW].to_numpy()[first]}
    for name, column in (("biceps", "biceps_threshold"), ("triceps", "triceps_threshold")):
        columns[name] = _first_valid(numbers, block, frame[column].to_numpy())
    return pd.DataFrame(columns, index=pd.Index(numbers, name=BLOCK))


def _first_valid(numbers: np.ndarray, block: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Per block of ``numbers``, its first value that is not NaN (NaN if it has none)."""
    valid = ~np.isnan(values)
    having, first = np.unique(block[valid], return_index=True)
    found = np.full(len(numbers), np.nan)
    found[np.searchsorted(numbers, having)] = values[valid][first]
    return found


def short_block(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    blocks = _blocks(frame)
    median = float(blocks["rows"].median())
    return [
        where.finding(
            WARNING,
            "short_block",
            f"threshold block ({block.biceps:g}, {block.triceps:g}) at row {block.first_row} "
            f"has {block.rows} rows (median {median:.0f}): less than a movement cycle, so "
            "per-block statistics and trial averages from it are noise",
            row=int(block.first_row),
            value=int(block.rows),
        )
        for block in blocks.itertuples()
        if block.rows < limits.min_block_rows
    ]


def threshold_grid(frame: pd.DataFrame, where: Where, limits: QualityLimits) -> list[Finding]:
    """The biceps x triceps sweep against the expected grid: off-grid, missing, repeated."""
    blocks = _blocks(frame)
    combos = list(zip(blocks["biceps"], blocks["triceps"], strict=True))
    first_rows = blocks["first_row"].tolist()
    grid = [(b, t) for b in limits.threshold_grid for t in limits.threshold_grid]
    on_grid = set(grid)
    findings = []

    off = [(c, r) for c, r in zip(combos, first_rows, strict=True) if c not in on_grid]
    if off:
        findings.append(
            where.finding(
                WARNING,
                "threshold_off_grid",
                f"{len(off)} threshold block(s) off the {len(limits.threshold_grid)}x"
                f"{len(limits.threshold_grid)} sweep grid, e.g. {_pairs(c for c, _ in off)}: "
                "a threshold analysis per grid cell has no place for them",
                row=int(off[0][1]),
                value=len(off),
            )
        )
    present = set(combos)
    missing = [c for c in grid if c not in present]
    if missing:
        findings.append(
            where.finding(
                WARNING,
                "threshold_missing",
                f"{len(missing)} of {len(grid)} threshold combinations never recorded, e.g. "
                f"{_pairs(missing)}: this task is not the full sweep, so tasks are compared "
                "on different robot actions",
                value=len(missing),
            )
        )
    counts = Counter(combos)
    repeated = [c for c in counts if counts[c] > 1]
    if repeated:
        findings.append(
            where.finding(
                WARNING,
                "threshold_repeated",
                f"{len(repeated)} threshold combination(s) recorded in more than one block, "
                f"e.g. {_pairs(repeated)}: split or restarted sweeps weight those settings "
                "twice in a fit and in any average over blocks",
                row=int(_first_repeat_row(combos, first_rows)),
                value=len(repeated),
            )
        )
    return findings


def _first_repeat_row(combos: list[tuple[float, float]], rows: list[int]) -> int:
    """The first row of the first block whose combination an earlier block already had."""
    seen: set[tuple[float, float]] = set()
    for combo, row in zip(combos, rows, strict=True):
        if combo in seen:
            return row
        seen.add(combo)
    raise ValueError("no repeated combination")


def _pairs(combos, limit: int = 4) -> str:
    combos = list(combos)
    shown = ", ".join(f"({b:g}, {t:g})" for b, t in combos[:limit])
    return shown + (f" and {len(combos) - limit} more" if len(combos) > limit else "")


FrameCheck = Callable[[pd.DataFrame, Where, QualityLimits], list[Finding]]

#: the checks ``assess_frame`` runs on every loaded frame, in report order
FRAME_CHECKS: tuple[FrameCheck, ...] = (
    constant_channel,
    saturated_channel,
    duplicate_column,
    angle_drift,
    recording_starts,
    short_block,
    threshold_grid,
)


def participant_checks(frames: Mapping[str, pd.DataFrame], limits: QualityLimits) -> list[Finding]:
    """Cross-task checks of one participant's frames (task code -> loaded frame).

    ``constant_in_home_task``: a channel near-constant in one task but not in another. A
    scaler fitted on the first (plain standardization, dividing by 1 where the std is 0,
    as scikit-learn does) puts the other's rows ``value`` standard deviations away.
    ``constant_for_participant``: near-constant over all the participant's tasks pooled.
    """
    if len(frames) < 2:
        return []
    where = where_of(next(iter(frames.values())))
    findings = []
    for column in INPUTS:
        values = {task: frame[column].to_numpy() for task, frame in frames.items()}
        constant = {task: spread_of(v).near_constant(limits) for task, v in values.items()}
        varying = [task for task, flag in constant.items() if not flag]
        for home in (task for task, flag in constant.items() if flag and varying):
            mean, std = float(values[home].mean()), float(values[home].std())
            scale = std if std > 0 else 1.0
            distance = max(float(np.abs(values[t] - mean).max()) / scale for t in varying)
            away = (
                f"puts their rows up to {distance:.3g} standard deviations away"
                if std > 0
                else f"cannot divide by its zero std; their rows lie up to {distance:.3g} "
                "units from its constant value"
            )
            findings.append(
                where_of(frames[home]).finding(
                    WARNING,
                    "constant_in_home_task",
                    f"{column} is near-constant in {home} (std {std:.3g}) but varies in "
                    f"{', '.join(varying)}: a scaler fitted on {home} {away}, where linear "
                    "and MLP models extrapolate wildly",
                    column=column,
                    value=distance,
                )
            )
        pooled = np.concatenate(list(values.values()))
        spread = spread_of(pooled)
        if spread.near_constant(limits):
            std = spread.std
            findings.append(
                Where(participant=where.participant).finding(
                    WARNING,
                    "constant_for_participant",
                    f"{column} is near-constant over all of participant {where.participant}'s "
                    f"tasks ({', '.join(frames)}; std {std:.3g}): the channel is dead for "
                    "this participant and no model can learn its effect",
                    column=column,
                    value=std,
                )
            )
    return findings
