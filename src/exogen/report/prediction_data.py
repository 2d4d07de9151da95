"""What the figures of ``exogen plot`` draw, read from a predictions table (the CSV
``exogen predict`` writes, or ``FittedModel.predict_interval``'s frame).

The table names what it holds: ``row``, the output columns (the predicted changes),
then per quantity ``predicted_<quantity>``, ``recorded_<quantity>`` and
``residual_<quantity>`` (``exogen.experiments.predicted_states``), in the outputs'
order, and with intervals ``lower_<level>_<output>`` and ``upper_<level>_<output>``.
So the table alone says which output is of which quantity (the j-th output column is of
the j-th quantity) and which levels it carries.

A row's interval is of its output (``prediction +- q``); the residual is recorded minus
predicted, of the state and of the output alike, so a row is covered when
``lower - output <= residual <= upper - output``. Coverage counts the rows with a
prediction, a recorded value and bounds (the last rows of a threshold block have no
recorded value ``horizon`` rows ahead).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from exogen.data.schema import ROW
from exogen.errors import DataError
from exogen.samples import STEPS_PER_SECOND

#: the column of the time axis the figures add: seconds from the file's first row
TIME = "time_s"


@dataclass(frozen=True)
class PredictionColumns:
    """The columns of a predictions table: its outputs, the quantity of each, and the
    levels of its intervals (as the columns name them, e.g. ``0.9``)."""

    outputs: tuple[str, ...]
    quantities: tuple[str, ...]
    levels: tuple[str, ...]

    @classmethod
    def of(cls, table: pd.DataFrame, source: str) -> PredictionColumns:
        """The columns of ``table``, or a ``DataError`` naming ``source`` and the column
        a predictions table lacks."""
        names = [str(c) for c in table.columns]
        if ROW not in names:
            raise DataError(
                "no 'row' column: not a predictions CSV of exogen predict (a recording? "
                "give the model before it: exogen plot MODEL RECORDING)",
                file=source,
            )
        quantities = tuple(
            c.removeprefix("predicted_") for c in names if c.startswith("predicted_")
        )
        if not quantities:
            raise DataError(
                "no predicted_<quantity> column: not a predictions CSV of exogen predict (or "
                "one written before it held the predicted states)",
                file=source,
            )
        first = names.index(f"predicted_{quantities[0]}")
        outputs = tuple(names[names.index(ROW) + 1 : first])
        if len(outputs) != len(quantities):
            raise DataError(
                f"{len(outputs)} output column(s) before predicted_{quantities[0]} for "
                f"{len(quantities)} predicted quantities: not the layout of exogen predict",
                file=source,
            )
        for quantity in quantities:
            for prefix in ("recorded_", "residual_"):
                if prefix + quantity not in names:
                    raise DataError(
                        f"missing beside predicted_{quantity} (exogen predict writes both)",
                        file=source,
                        column=prefix + quantity,
                    )
        suffix = f"_{outputs[0]}"
        levels = tuple(
            c.removeprefix("lower_").removesuffix(suffix)
            for c in names
            if c.startswith("lower_") and c.endswith(suffix)
        )
        return cls(outputs, quantities, levels)


def time_axis(rows: pd.Series) -> np.ndarray:
    """Seconds from the file's first row: the recordings hold 20 rows per second."""
    return rows.to_numpy(dtype=np.float64) / STEPS_PER_SECOND


def trajectories(table: pd.DataFrame, columns: PredictionColumns) -> dict[str, pd.DataFrame]:
    """Per quantity, the time and the recorded and predicted states of every row, as
    the table holds them (NaN where it has none: the lines break there)."""
    time = time_axis(table[ROW])
    return {
        quantity: pd.DataFrame(
            {
                TIME: time,
                "recorded": table[f"recorded_{quantity}"].to_numpy(dtype=np.float64),
                "predicted": table[f"predicted_{quantity}"].to_numpy(dtype=np.float64),
            }
        )
        for quantity in columns.quantities
    }


def coverage(table: pd.DataFrame, columns: PredictionColumns) -> pd.DataFrame:
    """Per level and quantity: the nominal level, the rows counted (a prediction, a
    recorded value and bounds), how many of them the interval covers, and the share."""
    records = []
    for level in columns.levels:
        for output, quantity in zip(columns.outputs, columns.quantities, strict=True):
            predicted = table[output].to_numpy(dtype=np.float64)
            residual = table[f"residual_{quantity}"].to_numpy(dtype=np.float64)
            low = table[f"lower_{level}_{output}"].to_numpy(dtype=np.float64) - predicted
            high = table[f"upper_{level}_{output}"].to_numpy(dtype=np.float64) - predicted
            counted = np.isfinite(residual) & np.isfinite(low) & np.isfinite(high)
            covered = int(np.sum((low <= residual) & (residual <= high) & counted))
            n = int(counted.sum())
            records.append(
                {
                    "level": float(level),
                    "quantity": quantity,
                    "n": n,
                    "covered": covered,
                    "coverage": covered / n if n else float("nan"),
                }
            )
    return pd.DataFrame(records, columns=["level", "quantity", "n", "covered", "coverage"])
