"""``exogen data process | check-processing | imu-timing``: Model recordings -> Processed.

Registered on the ``exogen data`` group by ``register(app)`` (see ``data_cmd``).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, get_args

import typer
from rich import box
from rich.table import Table

from exogen.cli.common import EXIT_CHECK_FAILED, command, console
from exogen.cli.readable import ReadableCommand
from exogen.kalman_params import FilterName, KalmanParams

if TYPE_CHECKING:  # the pipeline (numba, pandas) only when a command runs
    from exogen.preprocess.pipeline import PipelineConfig

_DEFAULTS = KalmanParams()
METHOD_OPTION = typer.Option(
    "linear",
    "--method",
    metavar="|".join(get_args(FilterName)),
    help=f"Kalman filter implementation: {' or '.join(get_args(FilterName))}.",
)


def _config(
    method: str, dt: float, r: float, q_angle: float, q_rate: float, p0: float
) -> PipelineConfig:
    from exogen.preprocess.pipeline import PipelineConfig, filter_name

    params = KalmanParams(dt=dt, R=r, Q_angle=q_angle, Q_rate=q_rate, P0=p0)
    return PipelineConfig(elbow=params, hand=params, method=filter_name(method))


@command()
def process(
    model_csv: list[Path] = typer.Argument(..., help="Model_data_*.csv files of one task."),
    out: Path = typer.Option(..., "--out", "-o", metavar="PATH", help="Processed CSV to write."),
    method: str = METHOD_OPTION,
    dt: float = typer.Option(
        _DEFAULTS.dt, metavar="SECONDS", help="Filter time step, s (constant)."
    ),
    r: float = typer.Option(
        _DEFAULTS.R, "--r", metavar="NUMBER", help="Measurement noise variance, (deg/s)^2."
    ),
    q_angle: float = typer.Option(
        _DEFAULTS.Q_angle, metavar="NUMBER", help="Process noise of the angle."
    ),
    q_rate: float = typer.Option(
        _DEFAULTS.Q_rate, metavar="NUMBER", help="Process noise of the rate."
    ),
    p0: float = typer.Option(_DEFAULTS.P0, metavar="NUMBER", help="Initial covariance P0 * I."),
) -> None:
    """Filter Model recordings of one task into a drop-in Processed file (time-stamp order)."""
    from exogen.data.model_files import load_model_file
    from exogen.preprocess.pipeline import process_task, write_processed_csv

    config = _config(method, dt, r, q_angle, q_rate, p0)
    recordings = [load_model_file(path) for path in model_csv]
    result = process_task(recordings, config)
    write_processed_csv(result.frame, out, inputs=model_csv)
    for recording in result.sources:
        dropped = ", ".join(
            f"row {d.row} ({d.device_type!r}: {d.reason})" for d in recording.dropped
        )
        console.print(
            f"{recording.name}: {len(recording.frame)} rows"
            + (f"; dropped {dropped}" if dropped else ""),
            highlight=False,
            soft_wrap=True,
        )
    console.print(
        f"wrote {out}: {len(result.frame)} rows, {len(result.sources)} recording(s), "
        f"{int(result.block.max()) + 1} threshold blocks, task {result.task}",
        highlight=False,
        soft_wrap=True,
    )


@command()
def check_processing(
    tolerance: float = typer.Option(
        1e-6,
        metavar="NUMBER",
        help="Max abs error allowed on the filtered columns (efforts, thresholds: 0).",
    ),
    method: str = METHOD_OPTION,
) -> None:
    """Re-make every available Model file and compare it with the published Processed rows."""
    from exogen.preprocess.pipeline import PipelineConfig, filter_name
    from exogen.preprocess.reproduction import reproduction_errors

    errors = reproduction_errors(
        config=PipelineConfig(method=filter_name(method)), tolerance=tolerance
    )
    keys = ["participant", "task", "stamp", "processed_file", "offset", "rows"]
    recordings = errors.drop_duplicates(keys)[keys].reset_index(drop=True)
    legend = Table(title="recordings, and where each is in its published Processed file")
    for label in ("#", "p", "task", "stamp", "Processed file", "its rows"):
        legend.add_column(label, justify="left" if label == "Processed file" else "right")
    for number, rec in enumerate(recordings.itertuples(index=False), start=1):
        legend.add_row(
            str(number),
            str(rec.participant),
            rec.task,
            rec.stamp,
            Path(rec.processed_file).name,
            f"[{rec.offset}, {rec.offset + rec.rows})",
        )
    console.print(legend)
    table = Table(
        title=f"max abs error ({method} filter)",
        box=box.SIMPLE_HEAD,
        collapse_padding=True,
        pad_edge=False,
    )
    table.add_column("column", no_wrap=True, min_width=17)
    for number in range(1, len(recordings) + 1):
        table.add_column(f"#{number}", justify="right", no_wrap=True, min_width=5)
    for column, group in errors.groupby("column", sort=False):
        cells = [
            _error_cell(e) if ok else f"[bold red]{_error_cell(e)}[/]"
            for e, ok in zip(group["max_abs_error"], group["ok"], strict=True)
        ]
        table.add_row(column, *cells)
    console.print(table)
    failed = errors.loc[~errors["ok"]]
    if len(failed):
        console.print(
            f"[bold red]{len(failed)} column(s) over tolerance[/] "
            f"(filtered columns {tolerance:g}, efforts and thresholds exact)"
        )
        raise typer.Exit(code=EXIT_CHECK_FAILED)
    worst = errors["max_abs_error"].max()
    console.print(
        f"all {len(recordings)} recordings reproduced: efforts and thresholds exactly, "
        f"filtered columns to {worst:.1e} (tolerance {tolerance:g})",
        highlight=False,
        soft_wrap=True,
    )


@command()
def imu_timing(
    model_csv: list[Path] = typer.Argument(
        None, help="Model_data_*.csv files (default: every available Model file)."
    ),
) -> None:
    """Is the IMU aligned with the rest of each line? Interpolated rows and correlations."""
    from exogen.data.model_files import load_model_file
    from exogen.data.pearl import fetch_file
    from exogen.preprocess.imu_timing import TimingParams
    from exogen.preprocess.imu_timing import imu_timing as timing_table
    from exogen.preprocess.reproduction import available_model_files

    paths = model_csv or [fetch_file(relative) for relative in available_model_files()]
    params = TimingParams()
    frame = timing_table([load_model_file(path) for path in paths], params)
    table = Table(
        title=f"IMU timing: |d pose/dt| vs |gyro|, {params.bin_s:g} s bins. 'log': IMU at its "
        f"line's time; '8ms': IMU line k at t0 + {params.imu_period_s * 1000:g} ms * k; "
        f"best: over lags of +-{params.max_lag_s:g} s",
        box=box.SIMPLE_HEAD,
        collapse_padding=True,
        pad_edge=False,
    )
    columns = {
        "participant": "p",
        "task": "task",
        "stamp": "rec",
        "side": "side",
        "rows": "rows",
        "interpolated_fraction": "interp",
        "corr_logged": "r log",
        "corr_stream": "r 8ms",
        "corr_logged_best": "best log",
        "corr_stream_best": "best 8ms",
        "best_lag_stream_s": "lag 8ms",
    }
    for label in columns.values():
        table.add_column(label, justify="right", no_wrap=True)
    for record in frame.loc[:, list(columns)].itertuples(index=False):
        cells = [f"{v:.2f}" if isinstance(v, float) else str(v) for v in record]
        cells[2] = cells[2][-6:]  # the time of day identifies a recording within a task
        table.add_row(*cells)
    console.print(table)


def _error_cell(error: float) -> str:
    """One significant digit fits 8 recordings in 80 columns; exact agreement shows as 0."""
    return "0" if error == 0 else f"{error:.0e}"


def register(app: typer.Typer) -> None:
    """Add the commands to the ``exogen data`` group."""
    app.command("process", cls=ReadableCommand)(process)
    app.command("check-processing", cls=ReadableCommand)(check_processing)
    app.command("imu-timing", cls=ReadableCommand)(imu_timing)
