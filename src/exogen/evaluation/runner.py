"""Run a study: plan, compute the missing units in parallel, write the outputs.

Work units run with joblib (``backend: joblib``, processes, ``n_jobs`` workers) or on a
dask.distributed cluster (``backend: dask``, optional extra ``cluster``). Every fit is
single-threaded (``n_threads=1`` to the model, BLAS limited by threadpoolctl in the
worker), so that ``n_jobs`` workers use ``n_jobs`` cores and timings are comparable.

A worker writes its unit to the unit store as soon as it is done, so a study killed at
any moment and run again computes only what is missing and ends with the same table.
The results table is written once, atomically, when every unit is there. Output files in
``out``: ``config.yaml`` (resolved config), ``provenance.json`` (dataset checksums,
package versions, label), ``trials.parquet``, ``tuning.csv``, ``results.parquet`` (and
``results.csv``), ``summary.json``, ``summary.md``.
"""

from __future__ import annotations

import json
import platform
import time
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd
from joblib import Parallel, delayed
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from threadpoolctl import threadpool_limits

import exogen
from exogen.atomic import replace_atomically, write_atomic
from exogen.data.registry import DatasetSource
from exogen.errors import ConfigError
from exogen.evaluation.config import StudyConfig
from exogen.evaluation.protocol import (
    FitUnit,
    ModelRegistry,
    StudyPlan,
    TuneUnit,
    fit_units,
    make_plan,
    results_table,
    run_fit_unit,
    run_tune_unit,
    study_samples,
    tuning_units,
)
from exogen.evaluation.quality_notes import quality_line, record_quality, unscaled_notes
from exogen.evaluation.store import UnitStore
from exogen.evaluation.summary import (
    build_summary,
    restriction_notes,
    summary_lines,
    summary_markdown,
    summary_table,
)
from exogen.evaluation.trials import trial_table

CONFIG_FILE = "config.yaml"
PROVENANCE_FILE = "provenance.json"
TRIALS_FILE = "trials.parquet"
TUNING_FILE = "tuning.csv"
RESULTS_FILE = "results.parquet"
RESULTS_CSV = "results.csv"
SUMMARY_JSON = "summary.json"
SUMMARY_MD = "summary.md"
#: files derived from the units: removed when a study starts, written when it is complete
DERIVED_FILES = (RESULTS_FILE, RESULTS_CSV, TUNING_FILE, SUMMARY_JSON, SUMMARY_MD)
PACKAGES = (
    "exogen",
    "numpy",
    "scipy",
    "pandas",
    "pyarrow",
    "scikit-learn",
    "xgboost",
    "joblib",
    "threadpoolctl",
    "pydantic",
)


@dataclass(frozen=True)
class StudyOutcome:
    """What a finished study produced (also on disk in ``out``)."""

    results: pd.DataFrame
    tuning: pd.DataFrame
    summary: dict[str, Any]
    out: Path


Work = Callable[..., dict[str, Any]]


def run_study(
    config: StudyConfig,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    console: Console | None = None,
    show_progress: bool = True,
) -> StudyOutcome:
    """Run (or finish) the study of ``config``; ``dataset`` and ``registry`` replace the
    registered ones (tests inject small ones)."""
    started = time.perf_counter()
    console = console if console is not None else Console(stderr=True)
    plan = make_plan(config, dataset=dataset, registry=registry)
    out = config.output_dir
    _start_output(plan, out)

    frames = {
        (participant, task): plan.dataset.load_task(participant, task)
        for participant in plan.participants
        for task in plan.tasks
    }
    quality = record_quality(frames, out)
    console.print(quality_line(quality), highlight=False, soft_wrap=True)
    samples = study_samples(plan, frames)
    trials = trial_table(frames, config.selection.n_trials, config.selection.length)
    replace_atomically(out / TRIALS_FILE, lambda path: trials.to_parquet(path, index=False))
    payloads = {
        participant: {task: samples[(participant, task)] for task in plan.tasks}
        for participant in plan.participants
    }
    store = UnitStore(config.unit_store_dir)

    tunes = tuning_units(plan)
    n_fits = len(plan.participants) * len(plan.algorithms) * len(plan.tasks) * config.n_folds
    counts: Counter[str] = Counter()
    with _progress(console, show_progress) as progress:
        bar = progress.add_task("study", total=len(tunes) + n_fits)

        def advance(reused: bool) -> None:
            counts["reused" if reused else "computed"] += 1
            progress.update(bar, advance=1, description=f"study ({counts['reused']} reused)")

        tune_records = _execute(run_tune_unit, tunes, payloads, plan, store, advance)
        tuned = {
            (u.participant, u.algorithm, u.home_task): tune_records[u.key]["chosen"] for u in tunes
        }
        fits = fit_units(plan, tuned)
        fit_records = _execute(run_fit_unit, fits, payloads, plan, store, advance)

    results = results_table(fits, fit_records, config.r2_averaging)
    tuning = tuning_table(tunes, tune_records)
    paths = _write_tables(out, results, tuning, config.csv)
    summary = build_summary(
        results=results,
        label=config.label(),
        choices=config.choices(),
        restrictions=restriction_notes(
            config.max_train_samples, config.seed, [(u.algorithm, fit_records[u.key]) for u in fits]
        ),
        tuning=tuning,
        pending=plan.pending,
        not_requested=[
            name
            for name in plan.registry.model_names(available_only=True)
            if name not in plan.algorithms
        ],
        warnings=_warning_counts([*tune_records.values(), *fit_records.values()]),
        quality=quality,
        unscaled=unscaled_notes([(u.participant, u.home_task, fit_records[u.key]) for u in fits]),
        paths={**paths, "data quality": quality["path"], "unit store": str(store.directory)},
        units={"computed": counts["computed"], "reused": counts["reused"]},
        wall_seconds=time.perf_counter() - started,
    )
    write_atomic(out / SUMMARY_JSON, json.dumps(summary, indent=2).encode("utf-8"))
    write_atomic(out / SUMMARY_MD, summary_markdown(summary).encode("utf-8"))
    return StudyOutcome(results=results, tuning=tuning, summary=summary, out=out)


def print_summary(summary: Mapping[str, Any], console: Console) -> None:
    """The summary table and its notes."""
    console.print(summary_table(summary))
    for line in summary_lines(summary):
        console.print(line, highlight=False, soft_wrap=True)


# ---- outputs ----------------------------------------------------------------------------


def _start_output(plan: StudyPlan, out: Path) -> None:
    """Remove what a previous run derived, then record the resolved config and provenance."""
    out.mkdir(parents=True, exist_ok=True)
    for name in DERIVED_FILES:
        (out / name).unlink(missing_ok=True)
    config = plan.config
    resolved = config.model_copy(
        update={
            "participants": list(plan.participants),
            "tasks": list(plan.tasks),
            "algorithms": plan.params,
            "out": out,
            "unit_store": config.unit_store_dir,
        }
    )
    write_atomic(out / CONFIG_FILE, resolved.to_yaml().encode("utf-8"))
    provenance = {
        "label": config.label(),
        "choices": config.choices(),
        "dataset": plan.provenance,
        "algorithms": {
            name: {"params": plan.resolved_params[name], "tuned": plan.grids[name]}
            for name in plan.algorithms
        },
        "pending": plan.pending,
        "packages": _versions(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    text = json.dumps(provenance, indent=2, default=repr)
    write_atomic(out / PROVENANCE_FILE, text.encode("utf-8"))


def _versions() -> dict[str, str]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = exogen.__version__ if name == "exogen" else "not installed"
    return versions


def _write_tables(out: Path, results: pd.DataFrame, tuning: pd.DataFrame, csv: bool) -> dict:
    paths = {"results": str(out / RESULTS_FILE)}
    replace_atomically(out / TUNING_FILE, lambda path: tuning.to_csv(path, index=False))
    if csv:
        replace_atomically(out / RESULTS_CSV, lambda path: results.to_csv(path, index=False))
        paths["results (csv)"] = str(out / RESULTS_CSV)
    # last: its presence means the study is complete
    replace_atomically(out / RESULTS_FILE, lambda path: results.to_parquet(path, index=False))
    return paths


def tuning_table(units: Sequence[TuneUnit], records: Mapping[str, Mapping]) -> pd.DataFrame:
    """One row per tuning candidate: its inner-CV R^2 and whether it was chosen."""
    rows = []
    for unit in units:
        record = records[unit.key]
        for candidate in record["candidates"]:
            rows.append(
                {
                    "participant": unit.participant,
                    "algorithm": unit.algorithm,
                    "home_task": unit.home_task,
                    "params": json.dumps(candidate["params"], sort_keys=True),
                    "inner_r2": candidate["inner_r2"],
                    "chosen": candidate["params"] == record["chosen"],
                }
            )
    columns = ["participant", "algorithm", "home_task", "params", "inner_r2", "chosen"]
    return pd.DataFrame(rows, columns=columns)


def _warning_counts(records: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    counts: Counter[str] = Counter()
    for record in records:
        algorithm = record["description"]["algorithm"]
        for message, count in record.get("warnings", {}).items():
            counts[f"{algorithm}: {message}"] += count
    return dict(counts.most_common(10))


# ---- execution --------------------------------------------------------------------------


def _progress(console: Console, show: bool) -> Progress:
    return Progress(
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        disable=not show,
    )


def _execute(
    work: Work,
    units: Sequence[TuneUnit | FitUnit],
    payloads: Mapping[int, Mapping[str, Any]],
    plan: StudyPlan,
    store: UnitStore,
    advance: Callable[[bool], None],
) -> dict[str, dict[str, Any]]:
    """Records of ``units``: loaded from the store where done, computed otherwise."""
    records: dict[str, dict[str, Any]] = {}
    missing = []
    for unit in units:
        record = store.load(unit.key)
        if record is None:
            missing.append(unit)
        else:
            records[unit.key] = record
            advance(True)
    config = plan.config
    run = _dask_map if config.backend == "dask" else _joblib_map
    for record in run(work, missing, payloads, plan.registry, store, config):
        records[record["key"]] = record
        advance(False)
    return records


#: the thread limit of a worker process, set by its first unit
_WORKER_LIMITS: threadpool_limits | None = None


def _single_threaded(work: Work, *args: Any) -> dict[str, Any]:
    """``work(*args)`` in a worker process whose BLAS/OpenMP pools are limited to one
    thread (set once per process: the limit stays for the worker's life)."""
    global _WORKER_LIMITS
    if _WORKER_LIMITS is None:
        _WORKER_LIMITS = threadpool_limits(limits=1)
    return work(*args)


def _joblib_map(
    work: Work,
    units: Sequence[Any],
    payloads: Mapping[int, Any],
    registry: ModelRegistry,
    store: UnitStore,
    config: StudyConfig,
) -> Iterator[dict[str, Any]]:
    if not units:
        return
    if config.n_jobs == 1:  # in this process: no pickling, tracebacks as they are
        with threadpool_limits(limits=1):
            for unit in units:
                yield work(unit, payloads[unit.participant], registry, store)
        return
    parallel = Parallel(n_jobs=config.n_jobs, return_as="generator_unordered")
    yield from parallel(
        delayed(_single_threaded)(work, u, payloads[u.participant], registry, store) for u in units
    )


def _dask_map(
    work: Work,
    units: Sequence[Any],
    payloads: Mapping[int, Any],
    registry: ModelRegistry,
    store: UnitStore,
    config: StudyConfig,
) -> Iterator[dict[str, Any]]:
    if not units:
        return
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ConfigError(
            "field 'backend': 'dask' needs dask.distributed, which is not installed; "
            "install the extra: pip install 'exogen[cluster]' (or use backend: joblib)"
        ) from None
    if config.dask_address:
        client = Client(config.dask_address)
    else:
        workers = None if config.n_jobs == -1 else config.n_jobs
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        # a list of one: scattering a dict would name the data by its keys (the task
        # codes), and every participant's tasks would share one name
        shared = {p: client.scatter([data], broadcast=True)[0] for p, data in payloads.items()}
        futures = [
            client.submit(
                _single_threaded, work, u, shared[u.participant], registry, store, pure=False
            )
            for u in units
        ]
        for future in as_completed(futures):
            yield future.result()
    finally:
        client.close()
        if not config.dask_address:
            cluster.close()
