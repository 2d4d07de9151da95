"""Run a study: plan, compute the missing units, write the study folder.

The study folder (``exogen.layout.StudyDir``): ``config.yaml`` (resolved config and run
options), ``provenance.json`` (dataset checksums, package versions, label),
``quality.json``, ``trials.parquet``, ``tuning.csv``, ``results.parquet`` (and
``results.csv``), ``summary.json``, ``summary.md``. Each finished unit is stored at once
(``exogen.evaluation.store``), so a study killed at any moment and run again computes
only what is missing and ends with the same table; the results table is written last,
atomically, when every unit is there.
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

import exogen
from exogen.analysis.summary import build_summary, restriction_notes, summary_markdown
from exogen.analysis.summary import unscaled_notes as unscaled_text
from exogen.atomic import replace_atomically, write_atomic
from exogen.data.quality import assess_frames, findings_to_json
from exogen.data.registry import DatasetSource
from exogen.evaluation.config import RunOptions, StudyConfig, config_yaml, load_config
from exogen.evaluation.execute import ProgressCallback, Tally, execute
from exogen.evaluation.identity import package_versions
from exogen.evaluation.plan import (
    ModelRegistry,
    StudyPlan,
    make_plan,
    study_samples,
    study_windows,
)
from exogen.evaluation.store import UnitStore
from exogen.evaluation.table import results_table, tuning_table
from exogen.evaluation.trials import trial_table
from exogen.evaluation.units import UnitData, fit_units, tuning_units
from exogen.evaluation.work import run_fit_unit, run_tune_unit
from exogen.layout import StudyDir
from exogen.results import CONFIG_SHA256_KEY, VERSION_KEY
from exogen.samples import Samples, Windows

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


@dataclass(frozen=True)
class _Computed:
    """The records of a study's units and how many were computed (recomputed after a
    change of code or libraries, and why) or reused."""

    tunes: list
    fits: list
    tune_records: dict[str, dict[str, Any]]
    fit_records: dict[str, dict[str, Any]]
    counts: dict[str, Any]


def run_study(
    config: StudyConfig,
    options: RunOptions | None = None,
    *,
    dataset: DatasetSource | None = None,
    registry: ModelRegistry | None = None,
    progress: ProgressCallback | None = None,
    stage: str = "study",
) -> StudyOutcome:
    """Run (or finish) the study of ``config``, written where ``options`` say (default:
    ``runs/<preset>``, every CPU). ``dataset`` and ``registry`` replace the registered
    ones (tests inject small ones); ``progress`` is called after every unit.

    The config, the data and the samples every unit needs are checked before anything is
    written, so a study that cannot run leaves its folder as it was."""
    started = time.perf_counter()
    options = options if options is not None else RunOptions()
    plan = make_plan(config, dataset=dataset, registry=registry)
    folder = StudyDir(options.output_dir(config))
    frames = {
        (participant, task): plan.dataset.load_task(participant, task)
        for participant in plan.participants
        for task in plan.tasks
    }
    payloads = _payloads(plan, study_samples(plan, frames), study_windows(plan, frames))
    _start_output(plan, options, folder)
    quality = record_quality(frames, folder)
    trials = trial_table(frames, config.selection.n_trials, config.selection.length)
    replace_atomically(folder.trials, lambda path: trials.to_parquet(path, index=False))
    store = UnitStore(options.unit_store_dir(config))
    computed = _compute(plan, payloads, store, options, Tally(stage, 0, progress))

    results = results_table(computed.fits, computed.fit_records, config.r2_averaging)
    tuning = tuning_table(computed.tunes, computed.tune_records)
    paths = _write_tables(folder, plan, (results, tuning), options.csv)
    paths |= {"data quality": quality["path"], "unit store": str(store.directory)}
    summary = _summary(plan, computed, (results, tuning), quality, paths)
    summary["wall_seconds"] = time.perf_counter() - started
    write_atomic(folder.summary_json, json.dumps(summary, indent=2).encode("utf-8"))
    write_atomic(folder.summary_md, summary_markdown(summary).encode("utf-8"))
    return StudyOutcome(results=results, tuning=tuning, summary=summary, out=folder.path)


def _payloads(
    plan: StudyPlan,
    samples: Mapping[tuple[int, str, int], Samples],
    windows: Mapping[tuple[int, str], Windows],
) -> dict[tuple[int, int], UnitData]:
    """What the units of a (participant, horizon) read: that participant's tasks at that
    horizon, and their rollout windows (only the horizon-1 units roll out)."""
    payloads = {}
    for participant, horizon in {(p, h) for p, _, h in samples}:
        payloads[(participant, horizon)] = UnitData(
            samples={task: samples[(participant, task, horizon)] for task in plan.tasks},
            windows={task: windows[(participant, task)] for task in plan.tasks}
            if horizon == 1 and windows
            else {},
        )
    return payloads


def _compute(
    plan: StudyPlan,
    payloads: Mapping[tuple[int, int], UnitData],
    store: UnitStore,
    options: RunOptions,
    tally: Tally,
) -> _Computed:
    """Tuning units first (their choices enter the fit units' keys), then fit units."""
    tunes = tuning_units(plan)
    tally.total = len(tunes) + len(fit_units(plan, {}))
    tune_records = execute(run_tune_unit, tunes, payloads, plan.registry, store, options, tally)
    tuned = {
        (u.participant, u.algorithm, u.home_task, u.forecast.horizon): tune_records[u.key]["chosen"]
        for u in tunes
    }
    fits = fit_units(plan, tuned)
    fit_records = execute(run_fit_unit, fits, payloads, plan.registry, store, options, tally)
    return _Computed(tunes, fits, tune_records, fit_records, tally.counts())


def _summary(
    plan: StudyPlan,
    computed: _Computed,
    tables: tuple[pd.DataFrame, pd.DataFrame],
    quality: Mapping[str, Any],
    paths: Mapping[str, str],
) -> dict[str, Any]:
    """The summary's values (its wall time is set by the caller, last)."""
    config, records = plan.config, computed.fit_records
    results, tuning = tables
    fits = computed.fits
    return build_summary(
        results=results,
        label=config.label(),
        choices=config.choices(),
        restrictions=restriction_notes(
            config.max_train_samples, config.seed, [(u.algorithm, records[u.key]) for u in fits]
        ),
        tuning=tuning,
        not_requested=[n for n in plan.registry.model_names() if n not in plan.algorithms],
        warnings=_warning_counts([*computed.tune_records.values(), *records.values()]),
        quality=quality,
        unscaled=unscaled_text([(u.participant, u.home_task, records[u.key]) for u in fits]),
        paths=paths,
        units=computed.counts,
        wall_seconds=0.0,
    )


# ---- outputs ----------------------------------------------------------------------------


def _start_output(plan: StudyPlan, options: RunOptions, folder: StudyDir) -> None:
    """Remove what a previous run derived, then record the resolved config and provenance."""
    folder.path.mkdir(parents=True, exist_ok=True)
    for path in folder.derived():
        path.unlink(missing_ok=True)
    config = plan.config
    resolved = config.model_copy(
        update={
            "participants": list(plan.participants),
            "tasks": list(plan.tasks),
            "algorithms": plan.params,
        }
    )
    run = options.model_copy(
        update={"out": folder.path, "unit_store": options.unit_store_dir(config)}
    )
    write_atomic(folder.config, config_yaml(resolved, run).encode("utf-8"))
    provenance = {
        "label": config.label(),
        "choices": config.choices(),
        "dataset": plan.provenance,
        "algorithms": {
            name: {"params": plan.resolved_params[name], "tuned": plan.grids[name]}
            for name in plan.algorithms
        },
        "packages": package_versions(PACKAGES),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    text = json.dumps(provenance, indent=2, default=repr)
    write_atomic(folder.provenance, text.encode("utf-8"))


def record_quality(
    frames: Mapping[tuple[int, str], pd.DataFrame], folder: StudyDir
) -> dict[str, Any]:
    """Assess the frames a study uses, write ``quality.json``, return counts and path."""
    findings = assess_frames(frames)
    write_atomic(folder.quality, findings_to_json(findings).encode("utf-8"))
    counts = {severity: 0 for severity in ("error", "warning", "info")}
    for finding in findings:
        counts[str(finding.severity)] = counts.get(str(finding.severity), 0) + 1
    return {"counts": counts, "path": str(folder.quality)}


def _write_tables(
    folder: StudyDir, plan: StudyPlan, tables: tuple[pd.DataFrame, pd.DataFrame], csv: bool
) -> dict[str, str]:
    """The tables as CSV and Parquet. In Parquet, tasks and algorithms are ordered
    categoricals in the plan's order (a reader sorts as the study did), and the results'
    schema metadata holds the config's sha256 and exogen's version (where it came from)."""
    results, tuning = tables
    task_order = pd.CategoricalDtype(list(plan.tasks), ordered=True)
    order = {
        "home_task": task_order,
        "test_task": task_order,
        "algorithm": pd.CategoricalDtype(list(plan.algorithms), ordered=True),
    }

    def parquet(frame: pd.DataFrame, metadata: dict[str, str]) -> pa.Table:
        dtypes = {column: order[column] for column in frame.columns if column in order}
        outside = {c: set(frame[c]) - set(dtype.categories) for c, dtype in dtypes.items()}
        assert not any(outside.values()), f"not in the plan (would be lost): {outside}"
        table = pa.Table.from_pandas(frame.astype(dtypes), preserve_index=False)
        extra = {key.encode(): value.encode() for key, value in metadata.items()}
        return table.replace_schema_metadata({**(table.schema.metadata or {}), **extra})

    origin = {
        # the resolved config, as config.yaml records it (run options left out)
        CONFIG_SHA256_KEY: hashlib.sha256(
            load_config(folder.config).model_dump_json().encode()
        ).hexdigest(),
        VERSION_KEY: exogen.__version__,
    }
    paths = {"results": str(folder.results)}
    replace_atomically(folder.tuning, lambda path: tuning.to_csv(path, index=False))
    replace_atomically(folder.tuning_parquet, lambda p: pq.write_table(parquet(tuning, {}), p))
    if csv:
        replace_atomically(folder.results_csv, lambda path: results.to_csv(path, index=False))
        paths["results (csv)"] = str(folder.results_csv)
    # last: its presence means the study is complete
    replace_atomically(folder.results, lambda p: pq.write_table(parquet(results, origin), p))
    return paths


def _warning_counts(records: list[Mapping[str, Any]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for record in records:
        algorithm = record["description"]["algorithm"]
        for message, count in record.get("warnings", {}).items():
            key = f"{algorithm}: {message}"
            counts[key] = counts.get(key, 0) + count
    return dict(sorted(counts.items(), key=lambda kv: -kv[1])[:10])
