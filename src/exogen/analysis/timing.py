"""What the timings say in one sentence: the fastest and the slowest algorithm by their
median seconds per fit (or per prediction), and how many times as long the slowest
takes (``scores.timings`` gives the table)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd


@dataclass(frozen=True)
class TimingExtremes:
    """The fastest and slowest algorithm of a ``scores.timings`` table, by its median."""

    fastest: str
    fastest_seconds: float
    slowest: str
    slowest_seconds: float
    #: the slowest median over the fastest (NaN when the fastest took no measurable time)
    ratio: float
    #: the fewest and the most fits (or predictions) an algorithm's numbers are made of
    fewest: int
    most: int


def timing_extremes(table: pd.DataFrame) -> TimingExtremes | None:
    """The extremes of ``table`` (``scores.timings``: algorithm, fits, median, ...), the
    first algorithm winning a tie; None for a table with no finite median."""
    medians = table.set_index("algorithm")["median"].astype(float).dropna()
    if medians.empty:
        return None
    fastest, slowest = str(medians.idxmin()), str(medians.idxmax())
    low, high = float(medians[fastest]), float(medians[slowest])
    return TimingExtremes(
        fastest=fastest,
        fastest_seconds=low,
        slowest=slowest,
        slowest_seconds=high,
        ratio=high / low if low > 0 else math.nan,
        fewest=int(table["fits"].min()),
        most=int(table["fits"].max()),
    )
