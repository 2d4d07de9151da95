"""Why transfer fails: which outputs are predictable, how far a destination task's inputs
lie from its home task's, and whether that distance goes with the transfer score.

- **R^2 per output** (``output_cells``, ``output_summary``): the results table keeps a
  score per output beside the average; a model whose average is negative may still
  predict some state deltas (the angle steps) and not others (the velocity steps).
- **Input shift** (``input_shift``, ``shift_table``): per input and (home, destination)
  pair, the fraction of destination samples outside the range the home task covers (the
  range of the home task's study samples; each fold model trains on 4/5 of them), and the
  standardized mean difference (destination mean minus home mean, over the pooled
  standard deviation). Integrated gyro angles drift by hundreds of degrees, so a model
  trained on one task meets angles it has never seen on another.
- **Shift against transfer** (``pair_shift``, ``shift_transfer_correlation``): across the
  (participant, home, destination) pairs, Spearman's rank correlation between a pair's
  shift and its transfer R^2. A strongly negative rho says transfer fails where the inputs
  leave the home task's range.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from exogen.analysis.matrices import algorithms, cell_means
from exogen.results import ALL_OUTPUTS
from exogen.samples import Samples

PAIR_KEYS = ["participant", "home_task", "test_task"]
#: the pair-level shift measures ``pair_shift`` computes, with what each one means
SHIFT_MEASURES: dict[str, str] = {
    "out_of_range": "mean over the inputs of the fraction of destination samples outside "
    "the home task's range",
    "abs_smd": "mean over the inputs of the absolute standardized mean difference",
}


def output_names(results: pd.DataFrame) -> list[str]:
    """The per-output names of a results table, in order of first appearance."""
    names = pd.unique(results.loc[results["metric"] == "r2", "output"])
    return [str(n) for n in names if n != ALL_OUTPUTS]


def output_cells(results: pd.DataFrame) -> pd.DataFrame:
    """R^2 per output for every (participant, algorithm, home, test) cell, the fold mean:
    columns ``participant, algorithm, home_task, test_task, output, r2``."""
    frames = [
        cell_means(results, "r2", output).assign(output=output).rename(columns={"value": "r2"})
        for output in output_names(results)
    ]
    columns = ["participant", "algorithm", "home_task", "test_task", "output", "r2"]
    if not frames:
        return pd.DataFrame(columns=columns)
    return pd.concat(frames, ignore_index=True)[columns]


def output_summary(results: pd.DataFrame) -> pd.DataFrame:
    """Per algorithm and output: within-task R^2 (mean of the diagonal cells) and
    cross-task R^2 (mean and median of the off-diagonal cells of the participant-averaged
    matrix), as the headline scores are computed for the average over outputs."""
    cells = output_cells(results)
    averaged = cells.groupby(["algorithm", "output", "home_task", "test_task"], sort=False)[
        "r2"
    ].mean()
    averaged = averaged.reset_index()
    diagonal = averaged["home_task"] == averaged["test_task"]
    keys = ["algorithm", "output"]
    within = averaged[diagonal].groupby(keys, sort=False)["r2"].mean()
    off = averaged[~diagonal].groupby(keys, sort=False)["r2"]
    table = pd.DataFrame(
        {
            "within_task_r2": within,
            "cross_task_r2": off.mean(),
            "cross_task_median_r2": off.median(),
        }
    ).reset_index()
    order = {name: i for i, name in enumerate(algorithms(results))}
    outputs = {name: i for i, name in enumerate(output_names(results))}
    table = table.sort_values(
        ["algorithm", "output"],
        key=lambda s: s.map(order) if s.name == "algorithm" else s.map(outputs),
    )
    return table.reset_index(drop=True)


def _pooled_sd(home: np.ndarray, dest: np.ndarray) -> np.ndarray:
    return np.sqrt((np.var(home, axis=0, ddof=1) + np.var(dest, axis=0, ddof=1)) / 2.0)


def input_shift(home: np.ndarray, dest: np.ndarray, names: Sequence[str]) -> pd.DataFrame:
    """Per input: ``out_of_range``, the fraction of ``dest`` rows outside ``home``'s
    [min, max]; ``smd``, (mean dest - mean home) / pooled standard deviation (0 when both
    are constant and equal, +-inf when both are constant and differ)."""
    home = np.asarray(home, dtype=np.float64)
    dest = np.asarray(dest, dtype=np.float64)
    if home.shape[1] != len(names) or dest.shape[1] != len(names):
        raise ValueError(
            f"input_shift: {len(names)} names for arrays of shape {home.shape} and {dest.shape}"
        )
    low, high = home.min(axis=0), home.max(axis=0)
    outside = ((dest < low) | (dest > high)).mean(axis=0)
    difference = dest.mean(axis=0) - home.mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        smd = difference / _pooled_sd(home, dest)
    smd[difference == 0] = 0.0
    return pd.DataFrame({"input": list(names), "out_of_range": outside, "smd": smd})


def shift_table(samples: Mapping[tuple[int, str], Samples]) -> pd.DataFrame:
    """``input_shift`` for every participant and ordered pair of its tasks: columns
    ``participant, home_task, test_task, input, out_of_range, smd``."""
    frames = []
    participants = sorted({p for p, _ in samples})
    for participant in participants:
        tasks = [t for p, t in samples if p == participant]
        for home, dest in itertools.permutations(tasks, 2):
            a, b = samples[(participant, home)], samples[(participant, dest)]
            if a.input_names != b.input_names:
                raise ValueError(f"participant {participant}: {home} and {dest} differ in inputs")
            shift = input_shift(a.X, b.X, a.input_names)
            frames.append(shift.assign(participant=participant, home_task=home, test_task=dest))
    columns = [*PAIR_KEYS, "input", "out_of_range", "smd"]
    if not frames:
        return pd.DataFrame(columns=columns)
    return pd.concat(frames, ignore_index=True)[columns]


def pair_shift(shift: pd.DataFrame, inputs: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per (participant, home, test): the measures of ``SHIFT_MEASURES`` over
    ``inputs`` (default every input of the table), e.g. the inputs a variant's models see."""
    rows = shift if inputs is None else shift[shift["input"].isin(list(inputs))]
    if rows.empty:
        raise ValueError(f"no shift rows for inputs {list(inputs or [])}")
    grouped = rows.assign(abs_smd=rows["smd"].abs()).groupby(PAIR_KEYS, sort=False)
    return grouped.agg(out_of_range=("out_of_range", "mean"), abs_smd=("abs_smd", "mean"))


def shift_transfer_correlation(pairs: pd.DataFrame, results: pd.DataFrame) -> pd.DataFrame:
    """Spearman's rho between each shift measure of ``pairs`` (``pair_shift``) and the
    transfer R^2 (``output: all``, fold mean) of each algorithm, across the off-diagonal
    (participant, home, test) cells both tables hold. Columns ``algorithm, measure, rho,
    p_value, pairs``; rho is NaN with fewer than 3 pairs or a constant side."""
    cells = cell_means(results, "r2")
    cells = cells[cells["home_task"] != cells["test_task"]]
    records = []
    for algorithm in algorithms(results):
        own = cells[cells["algorithm"] == algorithm].set_index(PAIR_KEYS)["value"]
        joined = pairs.join(own.rename("r2"), how="inner").dropna()
        for measure in SHIFT_MEASURES:
            x, y = joined[measure].to_numpy(float), joined["r2"].to_numpy(float)
            finite = np.isfinite(x) & np.isfinite(y)
            x, y = x[finite], y[finite]
            rho = p = math.nan
            if len(x) >= 3 and np.ptp(x) > 0 and np.ptp(y) > 0:
                result = spearmanr(x, y)
                rho, p = float(result.statistic), float(result.pvalue)
            records.append(
                {
                    "algorithm": algorithm,
                    "measure": measure,
                    "rho": rho,
                    "p_value": p,
                    "pairs": len(x),
                }
            )
    return pd.DataFrame.from_records(
        records, columns=["algorithm", "measure", "rho", "p_value", "pairs"]
    )
