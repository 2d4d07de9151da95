"""Bootstrap confidence intervals for the numbers computed from fold scores.

Every headline number of exogen is a mean or a median over *cells*, and a cell is the mean
over the folds of one participant's scores (``exogen.analysis.matrices``). Its
uncertainty has two sources: which people were recorded, and which stretches of their
home task the folds happened to hold out. The bootstrap here redraws both, in that
order (``docs/protocol.md`` section 6.5): the participants with replacement, then, for
each drawn participant (a participant drawn twice is two independent draws), the folds of
each fold group with replacement. A fold group is the set of cells that share fold models
(one home task: its held-out folds and the same fold models scored on every other task),
so resampling a fold redraws one fitted model with all of its scores. The statistic is
recomputed on every resample and the interval is the percentile interval.

The draws depend only on the seed and the shape of the data (participants, fold groups,
folds per group), not on the values: two statistics of the same study (two algorithms,
two horizons) are computed on the same resamples, so their intervals are paired.

Any number computed from such cells can use it, for example the mean score of one
training set over the tasks it did not record::

    boot = cell_bootstrap(rows, ["train_tasks", "test_task"], ["train_tasks"],
                          Resampling.of(config))
    boot.interval(participant_averaged_mean, where=unrecorded_mask)  # Interval(...)

With three participants, as in PeARL, a participant resample takes one of only ten
distinct multisets of people; the interval then says how much the numbers move with the
people at hand and is no population claim. ``StatisticsConfig.resample`` can fix the
participants (``folds``) or the folds (``participants``) to see each source alone.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from exogen.config.parts import Resample, StatisticsConfig
from exogen.config.study import StudyConfig
from exogen.errors import DataError

#: a statistic: (resamples, participants, cells) fold means -> one value per resample
Statistic = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Resampling:
    """How many resamples, the interval's confidence, what is redrawn, and the seed."""

    resamples: int = 1000
    confidence: float = 0.95
    scheme: Resample = "participants_then_folds"
    seed: int = 0

    @classmethod
    def of(cls, config: StudyConfig) -> Resampling:
        """The resampling a study config asks for (its ``statistics``, its seed)."""
        statistics: StatisticsConfig = config.statistics
        return cls(statistics.bootstrap, statistics.confidence, statistics.resample, config.seed)

    def describe(self) -> str:
        """One line for the summary: what the intervals are."""
        what = {
            "participants_then_folds": "participants, then the folds within each participant",
            "folds": "the folds within each participant (the participants fixed)",
            "participants": "the participants (their folds fixed)",
        }[self.scheme]
        return (
            f"{self.confidence:.0%} percentile bootstrap intervals, {self.resamples} resamples "
            f"of {what}, seed {self.seed}"
        )


@dataclass(frozen=True)
class Interval:
    """A number computed from the data, and its bootstrap interval."""

    estimate: float
    low: float
    high: float


@dataclass(frozen=True)
class CellBootstrap:
    """Fold-mean cells of the data and of every resample.

    ``cells`` has one row per cell (its key columns, participant excluded); ``point`` is
    (participants, cells), ``draws`` (resamples, participants, cells); a participant
    without a cell holds NaN there."""

    cells: pd.DataFrame
    point: np.ndarray
    draws: np.ndarray
    confidence: float

    def interval(self, statistic: Statistic, where: np.ndarray | None = None) -> Interval:
        """``statistic`` on the data and its percentile interval over the resamples,
        using only the cells in the boolean mask ``where`` (every cell if None)."""
        mask = np.ones(len(self.cells), dtype=bool) if where is None else np.asarray(where)
        estimate = float(_quiet(statistic, self.point[None][:, :, mask])[0])
        values = _quiet(statistic, self.draws[:, :, mask])
        low, high = percentile_interval(values, self.confidence)
        return Interval(estimate, low, high)


def percentile_interval(values: np.ndarray, confidence: float) -> tuple[float, float]:
    """The central ``confidence`` share of the resampled values: order statistics (no
    interpolation, so an infinite value stays infinite rather than turning into NaN).
    A resample whose statistic is undefined (NaN: none of its cells has a score) is left
    out; NaN if every one is."""
    defined = values[~np.isnan(values)]
    if not len(defined):
        return float("nan"), float("nan")
    tail = round((1 - confidence) / 2, 12)  # 0.025, not 0.025000000000000022
    low, high = np.quantile(defined, [tail, 1 - tail], method="inverted_cdf")
    return float(low), float(high)


def bootstrap_interval(
    values: np.ndarray,
    statistic: Callable[[np.ndarray], float],
    resamples: int,
    confidence: float,
    seed: int,
) -> tuple[float, float]:
    """The seeded percentile bootstrap interval (``scipy.stats.bootstrap``) of a statistic
    of independent ``values``; NaN for fewer than two values (no spread to resample), the
    value itself when all are equal (scipy refuses degenerate samples)."""
    if len(values) < 2:
        return float("nan"), float("nan")
    if np.all(values == values[0]):
        return float(values[0]), float(values[0])
    from scipy import stats  # scipy.stats takes a second to import; a rerun needs none

    result = stats.bootstrap(
        (values,),
        statistic,
        n_resamples=resamples,
        confidence_level=confidence,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def pooled_mean(values: np.ndarray) -> np.ndarray:
    """The mean over every participant's cells (each participant-cell counts once)."""
    return np.nanmean(values.reshape(len(values), -1), axis=1)


def pooled_median(values: np.ndarray) -> np.ndarray:
    """The median over every participant's cells."""
    return np.nanmedian(values.reshape(len(values), -1), axis=1)


def participant_averaged_mean(values: np.ndarray) -> np.ndarray:
    """The mean over cells of the participant-averaged cells (a transfer matrix's mean)."""
    return np.nanmean(np.nanmean(values, axis=1), axis=1)


def participant_averaged_median(values: np.ndarray) -> np.ndarray:
    """The median over cells of the participant-averaged cells."""
    return np.nanmedian(np.nanmean(values, axis=1), axis=1)


def _quiet(statistic: Statistic, values: np.ndarray) -> np.ndarray:
    """``statistic`` without numpy's warning about an all-NaN slice (it gives NaN)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        return np.asarray(statistic(values), dtype=float)


@dataclass(frozen=True)
class _Layout:
    """The observations as arrays: ``values`` (participants, cells, fold slots), the
    fold group of each cell, and how many folds each participant has in each group."""

    cells: pd.DataFrame
    values: np.ndarray
    group_of_cell: np.ndarray
    folds: np.ndarray  # (participants, groups)


def _layout(observations: pd.DataFrame, cell_keys: list[str], fold_group: list[str]) -> _Layout:
    missing = [c for c in ["participant", "fold", "value", *cell_keys] if c not in observations]
    if missing:
        raise DataError(f"missing column(s) {missing}", file="observations", column=missing[0])
    if not set(fold_group) <= set(cell_keys):
        raise ValueError(f"fold_group {fold_group} must be among the cell keys {cell_keys}")
    participant = _codes(observations, ["participant"])[0]
    cell, cells = _codes(observations, cell_keys)
    group = _codes(observations, fold_group)[0]
    fold = _codes(observations, ["fold"])[0]
    # a fold's slot: its position among the folds its participant has in its group
    triples, where = np.unique(np.stack([participant, group, fold]), axis=1, return_inverse=True)
    _, first, pair = np.unique(triples[:2], axis=1, return_index=True, return_inverse=True)
    slot = (np.arange(triples.shape[1]) - first[pair.ravel()])[where.ravel()]
    n_participants, n_groups, slots = participant.max() + 1, group.max() + 1, slot.max() + 1
    total = np.zeros((n_participants, len(cells), slots))
    count = np.zeros_like(total)
    np.add.at(total, (participant, cell, slot), observations["value"].to_numpy(float))
    np.add.at(count, (participant, cell, slot), 1.0)
    with np.errstate(invalid="ignore"):
        values = np.where(count > 0, total / count, np.nan)  # a repeated row: its mean
    folds = np.zeros((n_participants, n_groups), dtype=int)
    np.maximum.at(folds, (participant, group), slot + 1)
    group_of_cell = np.zeros(len(cells), dtype=int)
    group_of_cell[cell] = group
    return _Layout(cells, values, group_of_cell, folds)


def _codes(rows: pd.DataFrame, keys: list[str]) -> tuple[np.ndarray, pd.DataFrame]:
    """Each row's index among the distinct combinations of ``keys`` (in sorted order),
    and those combinations."""
    columns = [pd.factorize(rows[key], sort=True) for key in keys]
    stacked = np.stack([codes for codes, _ in columns])
    combos, inverse = np.unique(stacked, axis=1, return_inverse=True)
    labels = [np.asarray(uniques) for _, uniques in columns]
    table = pd.DataFrame({key: labels[i][combos[i]] for i, key in enumerate(keys)})
    return inverse.ravel(), table


def _draws(layout: _Layout, resampling: Resampling) -> tuple[np.ndarray, np.ndarray]:
    """Which participant each draw is, (resamples, participants), and how many times each
    fold slot is drawn, (resamples, participants, groups, slots)."""
    rng = np.random.default_rng(resampling.seed)
    n_participants, n_groups = layout.folds.shape
    slots = layout.values.shape[2]
    shape = (resampling.resamples, n_participants)
    if resampling.scheme == "folds":
        who = np.broadcast_to(np.arange(n_participants), shape)
    else:
        who = rng.integers(n_participants, size=shape)
    available = layout.folds[who]  # (resamples, participants, groups)
    if resampling.scheme == "participants":
        counts = (np.arange(slots) < available[..., None]).astype(float)
        return who, counts
    picks = np.floor(rng.random((*shape, n_groups, slots)) * available[..., None]).astype(int)
    drawn = np.arange(slots) < available[..., None]
    onehot = (picks[..., None] == np.arange(slots)) & drawn[..., None]
    return who, onehot.sum(axis=3).astype(float)


def _fold_means(layout: _Layout, who: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per resample, drawn participant and cell, the mean of the drawn folds' scores,
    each counted as often as it was drawn: (r, participants, cells), NaN where no drawn
    fold has a score. One matrix product per participant and fold group."""
    present = ~np.isnan(layout.values)
    filled = np.where(present, layout.values, 0.0)
    total = np.zeros((*who.shape, len(layout.cells)))
    weight = np.zeros_like(total)
    for participant in range(layout.values.shape[0]):
        chosen = who == participant
        drawn = counts[chosen]  # (draws of this participant, groups, slots)
        block_total = np.zeros((len(drawn), len(layout.cells)))
        block_weight = np.zeros_like(block_total)
        for group in range(layout.folds.shape[1]):
            cells = layout.group_of_cell == group
            block_total[:, cells] = drawn[:, group, :] @ filled[participant, cells, :].T
            block_weight[:, cells] = drawn[:, group, :] @ present[participant, cells, :].T
        total[chosen], weight[chosen] = block_total, block_weight
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(weight > 0, total / weight, np.nan)


def cell_bootstrap(
    observations: pd.DataFrame,
    cell_keys: Sequence[str],
    fold_group: Sequence[str],
    resampling: Resampling,
) -> CellBootstrap:
    """Fold-mean cells of ``observations`` (columns ``participant``, ``fold``, ``value``
    and ``cell_keys``) for the data and for each resample of ``resampling``.

    ``fold_group`` (a subset of ``cell_keys``) names the cells that share fold models, so
    that one drawn fold counts in all of them: ``["home_task"]`` for a transfer matrix
    (every algorithm's fold k of a home task holds out the same samples)."""
    if resampling.resamples < 1:
        raise ValueError(f"resamples must be >= 1, got {resampling.resamples}")
    layout = _layout(observations, list(cell_keys), list(fold_group))
    who, counts = _draws(layout, resampling)
    draws = _fold_means(layout, who, counts)
    n_participants, _, slots = layout.values.shape
    every_fold = (np.arange(slots) < layout.folds[:, :, None]).astype(float)
    point = _fold_means(layout, np.arange(n_participants)[None], every_fold[None])[0]
    return CellBootstrap(layout.cells, point, draws, resampling.confidence)
