"""``exogen fit`` and ``exogen predict``: train one model with a study's preprocessing,
keep it in a model file, and apply it to a Processed-format CSV."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import typer

from exogen.cli import common as flags
from exogen.cli.common import command, console, err_console, is_quiet, split_list
from exogen.cli.progress import announce
from exogen.errors import ConfigError

PARAMS_FLAG = typer.Option(
    None,
    "--params",
    metavar="KEY=VALUE",
    help="Model parameters: a JSON object ('{\"n_neighbors\": 3}') or key=value (the value "
    "read as JSON when it is, e.g. n_neighbors=3); repeatable.",
)


ALGORITHM_FLAG = typer.Option(
    ..., "--algorithm", "-a", metavar="NAME", help="The algorithm to train."
)
PARTICIPANT_FLAG = typer.Option(..., "--participant", "-p", metavar="N", help="The participant.")
TASKS_FLAG = typer.Option(
    ...,
    "--tasks",
    "-t",
    metavar="TASK,...",
    help="Tasks to train on (pooled), comma-separated or repeated.",
)
MODEL_OUT_FLAG = typer.Option(
    ..., "--out", "-o", metavar="PATH", help="The model file to write (.skops)."
)
CONFIG_FLAG = typer.Option(
    None,
    "--config",
    "-c",
    metavar="FILE",
    help="Study config whose preprocessing the model uses.",
)
HORIZON_FLAG = typer.Option(
    None,
    "--horizon",
    metavar="N",
    help="Steps ahead (needed when the config has several horizons).",
)
#: the preset of a model built without ``--config``: the one a lab would deploy learns
#: from every valid sample (preset ``full``), not from the paper's averaged trials
FIT_PRESET = "full"
FIT_PRESET_FLAG = typer.Option(
    None,
    "--preset",
    metavar=flags.PRESETS,
    help=f"The preset (default {FIT_PRESET}: every valid sample; paper: the paper's averaged "
    "trials); with --config, replaces the config's.",
)
FIT_INTERVALS_FLAG = typer.Option(
    None,
    "--intervals",
    metavar="LEVEL,...",
    help="Calibrate conformal intervals at these levels (e.g. 0.9; comma-separated or "
    "repeated; replaces the config's `intervals`), and the OOD flag.",
)


@command()
def fit(
    algorithm: str = ALGORITHM_FLAG,
    participant: int = PARTICIPANT_FLAG,
    tasks: list[str] = TASKS_FLAG,
    out: Path = MODEL_OUT_FLAG,
    params: list[str] | None = PARAMS_FLAG,
    dataset: str | None = flags.DATASET_FLAG,
    data: Path | None = flags.DATA_FLAG,
    config: Path | None = CONFIG_FLAG,
    horizon: int | None = HORIZON_FLAG,
    preset: str | None = FIT_PRESET_FLAG,
    intervals: list[str] | None = FIT_INTERVALS_FLAG,
) -> None:
    """Train one model on a participant's tasks, preprocessed as the study config says,
    and write it with its metadata (see `exogen models show`)."""
    announce("fit")
    from exogen.config.study import build_config, load_config
    from exogen.experiments.fitted import fit_model

    _check_algorithm(algorithm)
    target = _check_model_out(out)
    overrides = _dataset_override(dataset, data)
    levels = parse_levels(intervals)
    if levels is not None:
        overrides["intervals"] = levels
    if preset is not None or config is None:
        overrides["preset"] = preset or FIT_PRESET
    resolved = (
        load_config(config, overrides)
        if config is not None
        else build_config(overrides, source="command line")
    )
    model = fit_model(
        algorithm,
        participant=participant,
        tasks=split_list(tasks) or [],
        params=parse_params(params),
        config=resolved,
        horizon=horizon,
        progress=None if is_quiet() else _progress_line,
    )
    model.save(target)
    meta = model.metadata
    console.print(
        f"{out}: {meta['algorithm']} on participant {meta['participant']}, tasks "
        f"{', '.join(meta['tasks'])} ({_sample_count(meta)}), predicts "
        f"{', '.join(meta['outputs'])}",
        highlight=False,
        soft_wrap=True,
    )


def _sample_count(meta: Mapping[str, Any]) -> str:
    """How much of the recordings the model learned from: its samples against the
    training files' rows, and the preset and selection that chose them."""
    rows = sum(entry["rows"] for entry in meta["training_data"])
    config = meta["config"]
    return (
        f"{meta['n_train']:,} samples of the recordings' {rows:,} rows: preset "
        f"{config['preset']}, selection {config['selection']['kind']}"
    )


def _check_algorithm(algorithm: str) -> None:
    """An unknown ``--algorithm`` is refused naming the flag (the config's field is
    ``algorithms``, which the user never wrote), before any data is read."""
    from exogen.models.registry import model_names

    if algorithm not in model_names():
        raise ConfigError(
            f"--algorithm: unknown algorithm {algorithm!r}; valid: {', '.join(model_names())}"
        )


#: the one extension of a model file (what `exogen predict` and `exogen models show` read)
MODEL_SUFFIX = ".skops"


def _check_model_out(out: Path) -> Path:
    """The model file to write, checked before training: a folder, a file other than an
    exogen model file (a recording named by mistake), or a name without ``.skops`` is
    refused."""
    from exogen.data.outputs import MODEL, check_output_file
    from exogen.experiments.model_file import is_model_file

    target = check_output_file(out, MODEL, same_kind=is_model_file)
    if out.suffix != MODEL_SUFFIX:
        raise ConfigError(
            f"--out: {out} is not a model file name; a model file ends in {MODEL_SUFFIX} "
            f"(e.g. {out.with_suffix(MODEL_SUFFIX)})"
        )
    return target


def _progress_line(line: str) -> None:
    err_console.print(line, highlight=False, soft_wrap=True)


def _dataset_override(dataset: str | None, data: Path | None) -> dict[str, Any]:
    """The config's dataset as the flags name it (``--data DIR``: dataset ``folder``)."""
    if dataset is not None and data is not None:
        raise ConfigError("--dataset and --data name the data twice: give one of them")
    if data is not None:
        return {"dataset": {"name": "folder", "params": {"path": str(data)}}}
    return {} if dataset is None else {"dataset": {"name": dataset}}


def parse_params(values: list[str] | None) -> dict[str, Any]:
    """``--params`` values as one mapping: JSON objects and ``key=value`` pairs, later
    ones winning; anything else is a usage error naming the flag."""
    params: dict[str, Any] = {}
    for value in values or []:
        text = value.strip()
        if text.startswith("{"):
            try:
                parsed = json.loads(text)
            except json.JSONDecodeError as exc:
                raise ConfigError(f"--params: {text!r} is not a JSON object: {exc}") from None
            except RecursionError:
                raise ConfigError(_TOO_DEEP) from None
            if not isinstance(parsed, dict):
                raise ConfigError(f"--params: {text!r} is not a JSON object")
            params.update(parsed)
            continue
        key, equals, raw = text.partition("=")
        if not equals or not key.strip():
            raise ConfigError(f"--params: {text!r} is neither a JSON object nor key=value")
        params[key.strip()] = _json_or_text(raw.strip())
    return params


def parse_levels(values: list[str] | None) -> list[float] | None:
    """The levels of ``--intervals`` (None when the flag is left out); a value that is no
    level is a usage error naming the flag."""
    parts = split_list(values)
    if parts is None:
        return None
    levels = []
    for part in parts:
        try:
            level = float(part)
        except ValueError:
            level = float("nan")
        if not 0 < level < 1:
            raise ConfigError(
                f"option '--intervals': {part!r} is not a coverage level; valid: numbers "
                "strictly between 0 and 1, e.g. 0.9"
            )
        levels.append(level)
    return levels


#: a ``--params`` value nested past the JSON parser's recursion
_TOO_DEEP = "--params: a value nested too deeply to read (lists or objects within one another)"


def _json_or_text(raw: str) -> Any:
    try:
        return json.loads(raw)
    except json.JSONDecodeError:
        return raw
    except RecursionError:
        raise ConfigError(_TOO_DEEP) from None


@command()
def predict(
    model: Path = typer.Argument(..., help="A model file written by `exogen fit`."),
    input_csv: Path = typer.Argument(
        ..., metavar="INPUT", help="A Processed-format CSV to predict."
    ),
    out: Path = typer.Option(
        ..., "--out", "-o", metavar="PATH", help="The predictions CSV to write."
    ),
    intervals: list[str] | None = typer.Option(
        None,
        "--intervals",
        metavar="LEVEL,...",
        help="Add the model's conformal intervals at these levels (lower_<level>_<output>, "
        "upper_<level>_<output>) and the OOD score and flag (ood_score, ood); for a "
        "model fitted with a learned scale, each row's difficulty per output, its score "
        "and flag (difficulty_<output>, difficulty_score, difficult).",
    ),
) -> None:
    """Predict every row of INPUT: one output row per input row, with the predicted
    changes, per output the predicted and recorded states and their residual, and NaN
    and a reason where the row lacks the history the model reads."""
    announce("predict")
    from exogen.atomic import write_atomic
    from exogen.data.outputs import PREDICTIONS, check_output_file, mark_output
    from exogen.experiments.fitted import load_model

    levels = parse_levels(intervals) or []
    target = check_output_file(out, PREDICTIONS, inputs=(model, input_csv))
    fitted = load_model(model)
    table = fitted.predict_file(input_csv, levels)
    write_atomic(target, table.to_csv(index=False).encode("utf-8"))
    mark_output(target, PREDICTIONS)
    missing = int((table["reason"] != "").sum())
    console.print(
        f"{out}: {len(table)} rows, {len(table) - missing} predicted, {missing} without the "
        "history the model reads",
        highlight=False,
        soft_wrap=True,
    )
