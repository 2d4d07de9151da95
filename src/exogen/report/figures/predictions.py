"""The figures of one fitted model on one recording (``exogen plot``): the predicted
against the recorded states over time, a rollout from a recorded row beside what was
recorded (with the one-step conformal band around each simulated step), and the
reliability diagram of the intervals (nominal level against measured coverage).

They draw what ``exogen.report.prediction_data`` reads from a predictions table and
what ``exogen.experiments.recorded_rollout`` simulates; nothing here computes a number.
Recorded is always black and solid, the model's dashed and coloured, so the figures read
in greyscale too.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from exogen.data.schema import UNITS
from exogen.report.figures.headline import OURS_COLOUR
from exogen.report.figures.style import MARKERS, panel_grid
from exogen.report.prediction_data import TIME

RECORDED: dict[str, Any] = {"color": "black", "linewidth": 0.9, "label": "recorded"}
#: the panels of the trajectory figure, in rows of this many
_COLUMNS = 2


def _axis_label(quantity: str) -> str:
    unit = UNITS.get(quantity)
    return f"{quantity} ({unit})" if unit else quantity


def trajectories_figure(series: Mapping[str, pd.DataFrame], title: str) -> Figure:
    """One panel per quantity (``prediction_data.trajectories``): the recorded state and
    the predicted one against time."""
    columns = 1 if len(series) <= 4 else _COLUMNS
    figure, axes = panel_grid(len(series), columns, (9.0 if columns == 1 else 6.0, 2.1))
    for axis, (quantity, frame) in zip(axes, series.items(), strict=True):
        axis.plot(frame[TIME], frame["recorded"], **RECORDED)
        axis.plot(
            frame[TIME],
            frame["predicted"],
            color=OURS_COLOUR,
            linestyle="--",
            linewidth=0.9,
            label="predicted",
        )
        axis.set_ylabel(_axis_label(quantity), fontsize=8)
        axis.grid(alpha=0.3)
    for axis in axes[-columns:]:
        axis.set_xlabel("time from the file's first row (s)")
    axes[0].legend(fontsize=8, ncol=2, loc="upper right")
    figure.suptitle(title, fontsize=10)
    return figure


def rollout_figure(
    rollout: pd.DataFrame, bands: Mapping[str, Mapping[str, float]], title: str
) -> Figure:
    """One panel per state of ``rollout`` (``recorded_rollout``'s table: ``time_s``,
    ``simulated``, ``recorded_<state>``, ``simulated_<state>``): the recorded states,
    the simulated ones from the first simulated row, and per level of ``bands`` (level ->
    state -> half-width) the one-step interval around each simulated step."""
    states = [c.removeprefix("simulated_") for c in rollout.columns if c.startswith("simulated_")]
    figure, axes = panel_grid(len(states), 2, (5.2, 2.6))
    ahead = rollout["simulated"].to_numpy(dtype=bool)
    time = rollout[TIME].to_numpy(dtype=np.float64)
    start = time[max(int(np.argmax(ahead)) - 1, 0)]  # the last recorded state fed in
    for axis, state in zip(axes, states, strict=True):
        simulated = rollout[f"simulated_{state}"].to_numpy(dtype=np.float64)
        _bands(axis, time[ahead], simulated[ahead], {k: v[state] for k, v in bands.items()})
        axis.plot(time, rollout[f"recorded_{state}"], **RECORDED)
        axis.plot(
            time, simulated, color=OURS_COLOUR, linestyle="--", linewidth=1.1, label="simulated"
        )
        axis.axvline(start, color="0.5", linestyle=":", linewidth=0.8)
        axis.set_ylabel(_axis_label(state), fontsize=8)
        axis.set_xlabel("time from the file's first row (s)", fontsize=8)
        axis.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    figure.suptitle(title, fontsize=10)
    return figure


def _bands(axis: Axes, time: np.ndarray, centre: np.ndarray, widths: Mapping[str, float]) -> None:
    """The interval of each level around the simulated steps, the widest lightest."""
    ordered = sorted(widths.items(), key=lambda item: -float(item[0]))
    for k, (level, half) in enumerate(ordered):
        axis.fill_between(
            time,
            centre - half,
            centre + half,
            color=OURS_COLOUR,
            alpha=0.15 + 0.15 * k,
            linewidth=0,
            label=f"one-step {float(level):.0%} interval",
        )


def reliability_figure(coverage: pd.DataFrame, title: str) -> Figure:
    """Measured coverage against the nominal level (``prediction_data.coverage``), one
    line per quantity, with the diagonal a calibrated interval lies on."""
    figure = Figure(figsize=(5.2, 4.6), layout="constrained")
    axis = figure.subplots()
    axis.plot([0, 1], [0, 1], color="0.5", linestyle="--", linewidth=0.9, label="nominal")
    for k, (quantity, rows) in enumerate(coverage.groupby("quantity", sort=False)):
        rows = rows.sort_values("level")
        axis.plot(
            rows["level"],
            rows["coverage"],
            marker=MARKERS[k % len(MARKERS)],
            linewidth=1.0,
            label=f"{quantity} (n = {int(rows['n'].max()):,})",
        )
    axis.set_xlim(0, 1)
    axis.set_ylim(0, 1.02)
    axis.set_aspect("equal")
    axis.set_xlabel("nominal level of the interval")
    axis.set_ylabel("measured coverage on this recording")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, loc="upper left")
    axis.set_title(title, fontsize=10)
    return figure
