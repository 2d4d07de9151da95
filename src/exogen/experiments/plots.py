"""``exogen plot``: the figures of a fitted model on a recording, or of a predictions CSV,
as PNG and SVG files named for what they hold.

- ``plot_model``: the model predicts the recording (with the intervals of every level
  it carries) and the figures are ``trajectories`` (predicted against recorded states),
  ``rollout`` (``recorded_rollout``: a one-step model of the state changes only) and
  ``reliability`` (a model fitted with intervals only);
- ``plot_predictions``: ``trajectories`` of a predictions CSV of ``exogen predict``, and
  ``reliability`` when it was written with ``--intervals``.

Every file is checked before anything is computed (``exogen.data.outputs``: never over
an input, a recording or another program's file), written atomically and marked as
exogen's figure, so that the next run may replace it; a figure of an earlier run that
this one does not draw is removed (it would describe another model).
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from exogen.data.csv_text import read_csv_text
from exogen.data.outputs import (
    FIGURE,
    check_output_file,
    check_output_folder,
    mark_output,
    remove_output,
)
from exogen.errors import ConfigError, DataError
from exogen.experiments.fit_trust import calibration_of
from exogen.experiments.fitted import FittedModel, load_model
from exogen.experiments.model_file import is_model_file
from exogen.experiments.predicted_states import state_names
from exogen.experiments.recorded_rollout import DEFAULT_STEPS, is_one_step, recorded_rollout
from exogen.report.figures.files import write_figure
from exogen.report.figures.predictions import (
    reliability_figure,
    rollout_figure,
    trajectories_figure,
)
from exogen.report.prediction_data import PredictionColumns, coverage, trajectories

#: the figures, by the name of their files
FIGURES = ("trajectories", "rollout", "reliability")
NO_INTERVALS = "the model carries no intervals (fit it with --intervals, e.g. 0.5,0.8,0.9)"
#: why a model whose interval width is learned per row has no band around its rollout
LEARNED_WIDTH = (
    "the model's interval width is learned per row (interval_calibration scale: learned), "
    "and one width per state is what the rollout's band draws"
)


@dataclass(frozen=True)
class Figures:
    """The figures drawn, by the name of their files, why each other was not, and the
    numbers of the reliability diagram (``prediction_data.coverage``; None without
    intervals)."""

    drawn: dict[str, Figure]
    notes: tuple[str, ...] = ()
    coverage: pd.DataFrame | None = None


@dataclass(frozen=True)
class Plotted:
    """The files written, and the figures they hold."""

    files: tuple[Path, ...]
    figures: Figures


def plot_model(
    model_path: Path, recording: Path, out: Path, *, start: int | None, steps: int | None
) -> Plotted:
    """The figures of the model in ``model_path`` on ``recording``, in ``out``."""
    targets = _targets(out, (model_path, recording))
    model = load_model(model_path)
    frame = model.load_recording(recording)
    title = f"{_described(model)} on {recording.name}"
    figures = model_figures(model, frame, title, start=start, steps=steps)
    return Plotted(_written(figures.drawn, targets), figures)


def model_figures(
    model: FittedModel,
    frame: pd.DataFrame,
    title: str,
    *,
    start: int | None = None,
    steps: int | None = None,
) -> Figures:
    """The figures of ``model`` on a canonical frame: its predictions with the intervals
    of every level it carries, the rollout from ``start`` (``recorded_rollout``)."""
    levels = carried_levels(model)
    table = model.predict_interval(frame, levels) if levels else model.predict(frame)
    figures = _table_figures(table, "the predictions", title)
    drawn = figures.drawn
    notes = [] if levels else [f"no reliability diagram: {NO_INTERVALS}"]
    if is_one_step(model.recipe):
        rollout = recorded_rollout(model, frame, start, DEFAULT_STEPS if steps is None else steps)
        bands = _bands(model, levels) if model.difficulty is None else {}
        if levels and model.difficulty is not None:
            notes.append(f"no interval on the rollout: {LEARNED_WIDTH}")
        drawn["rollout"] = rollout_figure(rollout, bands, title)
    elif start is not None or steps is not None:
        raise ConfigError(f"--start, --steps: no rollout: {_not_one_step(model)}")
    else:
        notes.insert(0, f"no rollout: {_not_one_step(model)}")
    return Figures(drawn, tuple(notes), figures.coverage)


def plot_predictions(predictions: Path, out: Path) -> Plotted:
    """The figures of a predictions CSV of ``exogen predict``, in ``out``."""
    if is_model_file(predictions):
        raise ConfigError(
            f"{predictions} is a model file: give the recording to predict after it "
            "(exogen plot MODEL RECORDING --out DIR)"
        )
    targets = _targets(out, (predictions,))
    figures = _table_figures(read_predictions(predictions), str(predictions), predictions.name)
    notes = ["no rollout: it needs the model (exogen plot MODEL RECORDING --out DIR)"]
    if figures.coverage is None:
        notes.append("no reliability diagram: the CSV has no intervals (predict --intervals)")
    figures = Figures(figures.drawn, tuple(notes), figures.coverage)
    return Plotted(_written(figures.drawn, targets), figures)


def _table_figures(table: pd.DataFrame, source: str, title: str) -> Figures:
    """The trajectories of a predictions table, and its reliability diagram when it
    holds intervals."""
    columns = PredictionColumns.of(table, source)
    drawn = {"trajectories": trajectories_figure(trajectories(table, columns), title)}
    if not columns.levels:
        return Figures(drawn)
    measured = coverage(table, columns)
    drawn["reliability"] = reliability_figure(measured, title)
    return Figures(drawn, coverage=measured)


def read_predictions(path: Path) -> pd.DataFrame:
    """A predictions CSV, its columns numbers but ``reason`` and ``ood``: a cell that is
    neither a number nor empty is a ``DataError`` naming its column and row."""
    text = read_csv_text(path).text
    table = pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=[""], dtype=str)
    for column in table.columns:
        if column in ("reason", "ood"):
            continue
        values = pd.to_numeric(table[column], errors="coerce")
        bad = values.isna() & table[column].notna()
        if bad.any():
            row = int(bad.to_numpy().argmax())
            raise DataError(
                f"{table[column].iloc[row]!r} is not a number", file=path, column=column, row=row
            )
        table[column] = values
    return table


def carried_levels(model: FittedModel) -> list[float]:
    """The levels the model's intervals were calibrated at (none: fitted without)."""
    calibration = model.metadata.get("calibration") or {}
    return [float(name) for name in calibration.get("half_widths", {})]


def _described(model: FittedModel) -> str:
    meta = model.metadata
    return f"{meta['algorithm']} (participant {meta['participant']}, {', '.join(meta['tasks'])})"


def _not_one_step(model: FittedModel) -> str:
    recipe = model.recipe
    return (
        f"the model predicts {recipe.target} at horizon {recipe.horizon}; a rollout feeds a "
        "model of the one-step state changes (forward_delta, horizon 1) its own states"
    )


def _bands(model: FittedModel, levels: Sequence[float]) -> dict[str, dict[str, float]]:
    """Per level, the half-width of each state's one-step interval (the j-th output is
    the change of the j-th state)."""
    if not levels:
        return {}
    calibration = calibration_of(model.metadata, levels)
    names = state_names(model.recipe)
    return {
        level: {name: float(q) for name, q in zip(names, widths, strict=True)}
        for level, widths in calibration.half_widths.items()
    }


def _targets(out: Path, inputs: Sequence[Path]) -> dict[str, tuple[Path, Path]]:
    """The PNG and SVG of every figure in ``out``, each checked before anything runs."""
    check_output_folder(out)
    return {
        name: (
            check_output_file(out / f"{name}.png", FIGURE, inputs=inputs),
            check_output_file(out / f"{name}.svg", FIGURE, inputs=inputs),
        )
        for name in FIGURES
    }


def _written(
    figures: Mapping[str, Figure], targets: Mapping[str, tuple[Path, Path]]
) -> tuple[Path, ...]:
    """Write the figures drawn and remove exogen's figures of an earlier run that were
    not; the files written."""
    written: list[Path] = []
    for name, (png, svg) in targets.items():
        if name not in figures:
            for stale in (png, svg):
                remove_output(stale, FIGURE)
            continue
        png.parent.mkdir(parents=True, exist_ok=True)
        write_figure(figures[name], png, svg)
        for path in (png, svg):
            mark_output(path, FIGURE)
        written += [png, svg]
    return tuple(written)
