"""Forecast skill against naive references: does a learned model beat extrapolation?

On the PeARL recordings "the next step equals the last one" already explains most of the
variance of a one-step change, so an R^2 cannot tell a useful model from none. The skill
rows of the results table (``skill_vs_<reference>`` = 1 - MSE_model / MSE_reference on
the same samples; 0 = no better than the reference, 1 = perfect, negative = worse) can.
The references are persistence (``zero_delta``: x[t+h] = x[t]) and constant velocity
(``same_step``: x[t+h] - x[t] = h (x[t] - x[t-1])); they are algorithms of the table, but
not learned ones. A cell is, as for R^2, the fold mean of one (participant, algorithm,
training set, test task), here also per horizon and prediction kind. A cell is *seen*
(the held-out folds of a task the set trained on: the diagonal of a one-task study) or
*unseen* (the fold models on a whole task, or participant, they never trained on);
``exogen.results.unseen_rows`` decides. The skill table's ``within_*`` columns are the
seen cells and its ``cross_*`` columns the unseen ones, of every training set of the
table without shots; ``exogen.analysis.unseen`` gives the unseen cells per training kind.
"""

from __future__ import annotations

import pandas as pd

from exogen.analysis.matrices import algorithms
from exogen.analysis.names import display_name
from exogen.analysis.uncertainty import (
    CellBootstrap,
    Resampling,
    Statistic,
    cell_bootstrap,
    pooled_mean,
    pooled_median,
)
from exogen.references import REFERENCE_NAMES as NAIVE_NAMES
from exogen.references import REFERENCES as NAIVE
from exogen.results import (
    ALL_OUTPUTS,
    KIND_COLUMNS,
    training_kind,
    unseen_rows,
    with_added_columns,
)

#: the naive predictors (``exogen.references``), the strongest on one-step PeARL changes
#: (constant velocity) first
REFERENCES: tuple[str, ...] = tuple(reversed(NAIVE_NAMES))
REFERENCE_NAMES = {name: f"{NAIVE[name].label} ({name})" for name in REFERENCES}
#: milliseconds per step of the horizon (the devices log rows at 20 Hz)
STEP_MS = 50
#: the order prediction kinds are shown in; other kinds follow alphabetically
PREDICTIONS: tuple[str, ...] = ("direct", "rollout")
SKILL_CELL_KEYS = ["participant", "algorithm", "home_task", "test_task", "horizon", "prediction"]
#: what else a cell is of: its training set (given the keys, one value in a study's table)
CELL_CONTEXT = ["train_participants", "train_tasks", "shots"]
TABLE_KEYS = ["algorithm", "prediction", "horizon", "reference"]
SKILL_TABLE_COLUMNS = [
    *TABLE_KEYS,
    "within_mean",
    "within_median",
    "within_cells",
    "cross_mean",
    "cross_median",
    "cross_positive_share",
    "cross_cells",
]


#: a skill this close to 0 is a tie up to rounding (a reference rolled out against its
#: direct self differs by ~1e-16), not a win
ROUNDING = 1e-9


def skill_metric(reference: str) -> str:
    """The metric name of the skill against ``reference`` (``skill_vs_same_step``)."""
    return f"skill_vs_{reference}"


def is_learned(algorithm: str) -> bool:
    """Whether ``algorithm`` is fitted to data (every algorithm but the references)."""
    return algorithm not in REFERENCES


def skill_rows(results: pd.DataFrame, reference: str) -> pd.DataFrame:
    """The rows of the skill against ``reference`` averaged over the outputs (``all``),
    with the columns an older table lacks filled in and ``unseen`` (``unseen_rows``)."""
    rows = results[
        (results["metric"] == skill_metric(reference)) & (results["output"] == ALL_OUTPUTS)
    ]
    rows = with_added_columns(rows)
    return rows.assign(unseen=unseen_rows(rows))


def skill_cells(results: pd.DataFrame, reference: str) -> pd.DataFrame:
    """One row per (participant, algorithm, training set, test task, shots, horizon,
    prediction): the fold mean of the skill against ``reference`` (output ``all``, the
    mean over the outputs), the fold count, whether the cell is ``unseen`` and its
    training kind (``exogen.results.training_kind``); no rows (with these columns) when
    the table holds no such skill."""
    return metric_cells(results, skill_metric(reference))


def metric_cells(results: pd.DataFrame, metric: str) -> pd.DataFrame:
    """``skill_cells`` of any metric averaged over the outputs (output ``all``)."""
    rows = results[(results["metric"] == metric) & (results["output"] == ALL_OUTPUTS)]
    if rows.empty:  # checked first: a table without skill rows may lack the horizon column
        columns = [*SKILL_CELL_KEYS, *CELL_CONTEXT, "value", "folds", "unseen", *KIND_COLUMNS]
        return pd.DataFrame(columns=columns)
    keys = [*SKILL_CELL_KEYS, *CELL_CONTEXT]
    grouped = with_added_columns(rows).groupby(keys, sort=False)["value"]
    cells = grouped.agg(value="mean", folds="count").reset_index()
    return pd.concat([cells.assign(unseen=unseen_rows(cells)), training_kind(cells)], axis=1)


def skill_table(results: pd.DataFrame, resampling: Resampling | None = None) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon, reference): the skill of the seen cells
    (``within_*``: held-out folds of a training task, the diagonal of a one-task study)
    and of the unseen cells (``cross_*``), and how many cells each; rows with shots of the
    test task are left out (``exogen.analysis.few_shot`` reads them).

    A cell is one participant's fold mean, so three participants and six tasks of
    one-task training give 18 within-task and 90 cross-task cells. Medians and the share
    of cross-task cells with skill > 0 stand beside the means because a destination
    whose output barely varies has a tiny reference MSE: one such cell can score -10^4
    and drag a mean below zero although the model beats the reference almost everywhere.
    The mean says how bad the worst destinations are, the median and the share how often
    the model helps.
    Algorithms in the order of ``matrices.algorithms``; no rows (with the columns) when
    the table holds no skill metric. With ``resampling``, each mean and median also has
    its bootstrap interval (``INTERVAL_COLUMNS``: ``<column>_low``, ``<column>_high``).
    """
    frames = [
        skill_cells(results, reference).assign(reference=reference) for reference in REFERENCES
    ]
    frames = [frame for frame in frames if not frame.empty]  # an empty one would spoil dtypes
    if not frames:
        extra = INTERVAL_COLUMNS if resampling is not None else []
        return pd.DataFrame(columns=[*SKILL_TABLE_COLUMNS, *extra])
    cells = pd.concat(frames, ignore_index=True)
    cells = cells[cells["shots"] == 0]
    diagonal = ~cells["unseen"].astype(bool)
    within = (
        cells[diagonal]
        .groupby(TABLE_KEYS)["value"]
        .agg(within_mean="mean", within_median="median", within_cells="count")
    )
    cross_cells = cells[~diagonal].assign(positive=cells["value"] > ROUNDING)
    cross = cross_cells.groupby(TABLE_KEYS).agg(
        cross_mean=("value", "mean"),
        cross_median=("value", "median"),
        cross_positive=("positive", "sum"),
        cross_cells=("value", "count"),
    )
    cross["cross_positive_share"] = cross.pop("cross_positive") / cross["cross_cells"]
    table = within.join(cross, how="outer").reset_index()
    for count in ("within_cells", "cross_cells"):
        table[count] = table[count].fillna(0).astype("int64")
    table = _sorted(table, algorithms(cells))[SKILL_TABLE_COLUMNS]
    if resampling is None:
        return table
    return table.join(skill_intervals(results, resampling), on=TABLE_KEYS)


#: the skill-table columns with an interval, and the statistic of the (participant)
#: cells that gives each: within (diagonal) or cross-task (off-diagonal) cells
INTERVAL_STATISTICS: dict[str, tuple[bool, Statistic]] = {
    "within_mean": (True, pooled_mean),
    "within_median": (True, pooled_median),
    "cross_mean": (False, pooled_mean),
    "cross_median": (False, pooled_median),
}
INTERVAL_COLUMNS = [f"{name}_{end}" for name in INTERVAL_STATISTICS for end in ("low", "high")]
#: the keys of a bootstrap cell (``unseen`` is one value per training set and test task)
BOOT_KEYS = ["algorithm", "home_task", "test_task", "unseen"]


def skill_intervals(results: pd.DataFrame, resampling: Resampling) -> pd.DataFrame:
    """Per (algorithm, prediction, horizon, reference) (the index): the bootstrap interval
    of each mean and median of ``skill_table``, the algorithms of one prediction kind,
    horizon and reference on the same resamples of participants and folds."""
    records = []
    for reference in REFERENCES:
        rows = skill_rows(results, reference)
        rows = rows[rows["shots"] == 0]
        for (prediction, horizon), group in rows.groupby(["prediction", "horizon"]):
            boot = cell_bootstrap(group, BOOT_KEYS, ["home_task"], resampling)
            records += _algorithm_intervals(boot, prediction, int(horizon), reference)
    table = pd.DataFrame.from_records(records, columns=[*TABLE_KEYS, *INTERVAL_COLUMNS])
    return table.set_index(TABLE_KEYS)


def _algorithm_intervals(
    boot: CellBootstrap, prediction: str, horizon: int, reference: str
) -> list[dict[str, object]]:
    """One record per algorithm of ``boot``: the interval of each skill-table statistic."""
    diagonal = ~boot.cells["unseen"].to_numpy(bool)
    records = []
    for algorithm in boot.cells["algorithm"].unique():
        own = (boot.cells["algorithm"] == algorithm).to_numpy()
        record: dict[str, object] = {"algorithm": algorithm, "prediction": prediction}
        record |= {"horizon": horizon, "reference": reference}
        for name, (on_diagonal, statistic) in INTERVAL_STATISTICS.items():
            interval = boot.interval(statistic, own & (diagonal == on_diagonal))
            record |= {f"{name}_low": interval.low, f"{name}_high": interval.high}
        records.append(record)
    return records


def _rank(values: pd.Series, order: list[str] | tuple[str, ...]) -> pd.Series:
    """Each value's position in ``order``; values not in it after, alphabetically."""
    extra = sorted(set(values) - set(order))
    position = {name: i for i, name in enumerate([*order, *extra])}
    return values.map(position)


def _sorted(table: pd.DataFrame, algorithm_order: list[str]) -> pd.DataFrame:
    keys = {
        "a": _rank(table["algorithm"], algorithm_order),
        "p": _rank(table["prediction"], PREDICTIONS),
        "h": table["horizon"],
        "r": _rank(table["reference"], REFERENCES),
    }
    order = pd.DataFrame(keys).sort_values(["a", "p", "h", "r"]).index
    return table.loc[order].reset_index(drop=True)


def prediction_order(table: pd.DataFrame) -> list[str]:
    """The prediction kinds of a skill table, ``direct`` before ``rollout``."""
    kinds = pd.Series(pd.unique(table["prediction"]))
    return list(kinds.iloc[_rank(kinds, PREDICTIONS).argsort()])


def reference_order(table: pd.DataFrame) -> list[str]:
    """The references of a skill table, in the order of ``REFERENCES``."""
    return [reference for reference in REFERENCES if (table["reference"] == reference).any()]


def _skill(value: float) -> str:
    return "n/a" if pd.isna(value) else f"{value:+.2f}"


def _horizons(values: list[int]) -> str:
    """``horizon 5`` or ``horizons 1, 5``."""
    return ("horizon " if len(values) == 1 else "horizons ") + ", ".join(map(str, values))


def forecast_conclusion(table: pd.DataFrame) -> list[str]:
    """The sentences of the forecasting conclusion, each computed from ``skill_table``'s
    numbers (none written by hand, so none can contradict them): per prediction kind, the
    best learned algorithm at each horizon, the horizons at which a learned model beats
    each reference on most cross-task cells, the within- against cross-task gap, and how
    the two references compare."""
    if table.empty:
        return []
    sentences = []
    learned = table["algorithm"].map(is_learned)
    if not learned.any():
        sentences.append("The table holds no learned algorithm, only the references.")
    for prediction in prediction_order(table):
        rows = table[(table["prediction"] == prediction) & learned]
        references = reference_order(table[table["prediction"] == prediction])
        if not rows.empty:
            for horizon in sorted(rows["horizon"].unique()):
                sentences.append(_best_sentence(rows, int(horizon), prediction, references))
            for reference in references:
                own = rows[rows["reference"] == reference]
                sentences += [_majority_sentence(own, reference, prediction)]
                sentences += [_gap_sentence(own, reference, prediction)]
        sentences += _reference_sentence(table[table["prediction"] == prediction], prediction)
    return sentences


def _best_sentence(rows: pd.DataFrame, horizon: int, prediction: str, refs: list[str]) -> str:
    """At one horizon, per reference: the learned algorithm with the best cross median."""
    parts = []
    for reference in refs:
        own = rows[(rows["horizon"] == horizon) & (rows["reference"] == reference)]
        own = own.dropna(subset=["cross_median"])
        if own.empty:
            parts.append(f"against {REFERENCE_NAMES[reference]} no learned cross-task cell")
            continue
        best = own.loc[own["cross_median"].idxmax()]
        parts.append(
            f"against {REFERENCE_NAMES[reference]} the best learned algorithm across tasks is "
            f"{display_name(best['algorithm'])}, median cross-task skill "
            f"{_skill(best['cross_median'])} "
            f"(mean {_skill(best['cross_mean'])}), above zero on "
            f"{best['cross_positive_share']:.0%} of its {best['cross_cells']} cells"
        )
    return (
        f"Horizon {horizon} ({horizon * STEP_MS} ms ahead, {prediction} prediction): "
        + "; ".join(parts)
        + "."
    )


def _majority_sentence(rows: pd.DataFrame, reference: str, prediction: str) -> str:
    """The horizons at which some learned model beats ``reference`` on most cross cells."""
    horizons = sorted(int(h) for h in rows["horizon"].unique())
    winners = rows[rows["cross_positive_share"] > 0.5]
    name = REFERENCE_NAMES[reference]
    if winners.empty:
        top = rows.dropna(subset=["cross_positive_share"])
        if top.empty:
            return f"No learned model has a cross-task cell against {name} ({prediction})."
        best = top.loc[top["cross_positive_share"].idxmax()]
        return (
            f"No learned model beats {name} on more than half of the cross-task cells at any "
            f"tested horizon ({_horizons(horizons)}, {prediction} prediction); the highest "
            f"share is {best['cross_positive_share']:.0%} ({display_name(best['algorithm'])}, "
            f"horizon {int(best['horizon'])})."
        )
    per_horizon = (
        winners.assign(
            text=[
                f"{display_name(r.algorithm)} ({r.cross_positive_share:.0%})"
                for r in winners.itertuples()
            ]
        )
        .groupby("horizon")["text"]
        .agg(" and ".join)
    )
    return (
        f"A learned model beats {name} on more than half of the cross-task cells at "
        f"{len(per_horizon)} of the tested horizons ({_horizons(horizons)}, {prediction} "
        "prediction): "
        + ", ".join(f"{names} at horizon {int(h)}" for h, names in per_horizon.items())
        + "."
    )


def _gap_sentence(rows: pd.DataFrame, reference: str, prediction: str) -> str:
    """Per horizon, the best learned median skill within the home task and across tasks."""
    best = rows.groupby("horizon")[["within_median", "cross_median"]].max()
    parts = [
        f"horizon {int(h)}: {_skill(r.within_median)} within, {_skill(r.cross_median)} across"
        f" (gap {_skill(r.within_median - r.cross_median)})"
        for h, r in best.iterrows()
    ]
    return (
        f"Within against across tasks ({prediction} prediction, skill against "
        f"{REFERENCE_NAMES[reference]}), the best learned median skill: " + "; ".join(parts) + "."
    )


def _reference_sentence(rows: pd.DataFrame, prediction: str) -> list[str]:
    """Constant velocity against persistence: which reference is the harder one, by horizon."""
    pair = rows[(rows["algorithm"] == "same_step") & (rows["reference"] == "zero_delta")]
    pair = pair.dropna(subset=["cross_median"]).sort_values("horizon")
    if pair.empty:
        return []
    return [
        f"Constant velocity against persistence ({prediction} prediction): median cross-task "
        "skill "
        + ", ".join(
            f"{_skill(r.cross_median)} at horizon {int(r.horizon)}" for r in pair.itertuples()
        )
        + "; the harder reference to beat is "
        + ", ".join(
            f"{_harder(r.cross_median)} at horizon {int(r.horizon)}" for r in pair.itertuples()
        )
        + "."
    ]


def _harder(same_step_skill: float) -> str:
    """The harder reference, given the skill of constant velocity against persistence."""
    if same_step_skill == 0:
        return "neither"
    return "constant velocity" if same_step_skill > 0 else "persistence"
