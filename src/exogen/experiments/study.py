"""Run a study: plan, compute the missing units, write the study folder.

The study folder (``exogen.layout.StudyDir``): ``config.yaml`` (resolved config and run
options), ``provenance.json`` (dataset checksums, package versions, label),
``quality.json``, ``trials.parquet``, ``tuning.csv``, ``results.parquet`` (and
``results.csv``), ``summary.json``, ``summary.md``. Each finished unit is stored at once
(``exogen.store.unit_store``), so a study killed at any moment and run again computes
only what is missing and ends with the same table.

Only a study that will finish writing its folder changes it
(``exogen.experiments.study_folder``): the folder is locked for the run, one of another
config is refused (unless ``force``), and every file is written at the end, when every
unit is there, each atomically and the results table last.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.analysis.summary import build_summary, restriction_notes, summary_markdown
from exogen.analysis.summary import unscaled_notes as unscaled_text
from exogen.analysis.uncertainty import Resampling
from exogen.atomic import replace_atomically, replace_folder_atomically, write_atomic
from exogen.config.identity import study_identity
from exogen.config.run_options import RunOptions
from exogen.config.study import StudyConfig, config_yaml, load_config
from exogen.data.quality import assess_frames, findings_to_json
from exogen.data.registry import DatasetSource, changed_inputs
from exogen.errors import DataError
from exogen.evaluation.resolved import (
    ModelRegistry,
    ResolvedStudy,
    check_rollout_calibration,
    interpolation_notes,
    resolve_study,
    size_notes,
    study_samples,
    study_windows,
)
from exogen.evaluation.sizes import check_training_sizes
from exogen.evaluation.table import results_table, tuning_table
from exogen.evaluation.trials import trial_table
from exogen.evaluation.units import UnitData, fit_units, tuning_units
from exogen.evaluation.work import run_fit_unit, run_tune_unit
from exogen.execution.execute import ProgressCallback, UnitCounter, execute
from exogen.experiments.analysis_cache import cached_analyses
from exogen.experiments.study_folder import check_writable, clear, locked, replaces_other_study
from exogen.layout import StudyDir
from exogen.parquet import write_parquet
from exogen.results import CONFIG_SHA256_KEY, STUDY_KEY, VERSION_KEY
from exogen.samples import Samples, Windows
from exogen.store.unit_store import Rejected, UnitStore
from exogen.version import __version__, package_versions

#: how many rejected unit files the summary names
SHOWN_REJECTED = 5
#: the warning of units this study computed twice itself
LOST_WORKER = (
    "unit store: units computed twice by this study: a worker was lost (a dask worker "
    "that dies takes the results it held, and the cluster computes them again)"
)


@dataclass(frozen=True)
class StudyOutcome:
    """What a finished study produced (also on disk in ``out``): the tidy ``results``
    table (``exogen.results``), the ``tuning`` table, the ``summary`` (as
    ``summary.json``) and the folder.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {
    ...         "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...         "algorithms": ["ridge"],
    ...         "tasks": ["H", "V"],
    ...     }
    ... )
    >>> outcome = exogen.run_study(config, exogen.RunOptions(out="runs/doc-study", n_jobs=1))
    >>> list(outcome.results.columns[:3]), outcome.out.name
    (['participant', 'algorithm', 'train_participants'], 'doc-study')
    """

    results: pd.DataFrame
    tuning: pd.DataFrame
    summary: dict[str, Any]
    out: Path

    def _repr_html_(self) -> str:
        """In a notebook: what the study found and the headline figure (from ``out``)."""
        from exogen.report.notebook import findings_html  # the report only when shown

        return findings_html(self.out)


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

    The output folder, the config, the data and the samples every unit needs are checked
    before any unit runs, and the folder is written only at the end, so a study that
    cannot run or is stopped leaves its folder as it was (and its finished units).

    Returns
    -------
    StudyOutcome
        The results table, the tuning table, the summary and the output folder.

    Examples
    --------
    >>> import exogen
    >>> config = exogen.build_config(
    ...     {
    ...         "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    ...         "algorithms": ["ridge"],
    ...         "tasks": ["H", "V"],
    ...     }
    ... )
    >>> outcome = exogen.run_study(config, exogen.RunOptions(out="runs/doc-study", n_jobs=1))
    >>> sorted(outcome.results["test_task"].unique())
    ['H', 'V']
    >>> units = outcome.summary["units"]  # 2 home tasks x 5 folds, and ridge's alpha tuned
    >>> units["computed"] + units["reused"]  # once per home task
    12
    """
    started = time.perf_counter()
    tally = UnitCounter(stage, 0, progress)
    tally.step("loading")
    options = options if options is not None else RunOptions()
    folder = StudyDir(options.output_dir(config))
    check_writable(folder.path, "out")
    check_writable(options.unit_store_dir(config), "unit_store")
    plan = resolve_study(config, dataset=dataset, registry=registry)
    frames = {
        (participant, task): plan.dataset.load_task(participant, task)
        for participant in plan.participants
        for task in plan.tasks
    }
    samples = study_samples(plan, frames)
    rows = {key: len(frame) for key, frame in frames.items()}
    notes = [*size_notes(config, samples), *interpolation_notes(config, rows)]
    label = "; ".join([config.label(), *notes])
    windows = study_windows(plan, frames)
    check_rollout_calibration(config, samples, windows)
    unit_data = _unit_data(plan, samples, windows)
    check_training_sizes(plan, unit_data)
    quality = assess_frames(frames)
    trials = trial_table(frames, config.selection.n_trials, config.selection.length)
    store_dir = options.unit_store_dir(config)
    replaces_other_study(folder, _resolved(plan), options.force, store_dir)
    changed = _changed_since(folder, plan)
    with locked(folder):
        # again, as the only writer
        replaces = replaces_other_study(folder, _resolved(plan), options.force, store_dir)
        store = UnitStore(store_dir, writer=_writer())
        computed = _compute(plan, unit_data, store, options, tally)
        tally.step("analysing")
        results = results_table(computed.fits, computed.fit_records, config.r2_averaging)
        tuning = tuning_table(computed.tunes, computed.tune_records)
        paths = _paths(folder, store, options.csv)
        tables = (results, tuning)
        if changed and not replaces:
            computed.counts["changed_inputs"] = changed
        context = (_counts(quality, folder), paths, label)
        summary = _summary(plan, computed, tables, context, store.directory)
        summary["store"] = _store_notes(store, summary["warnings"])
        summary["wall_seconds"] = time.perf_counter() - started
        outcome = StudyOutcome(results=results, tuning=tuning, summary=summary, out=folder.path)
        tally.step("writing")
        _write_folder(plan, options, outcome, (findings_to_json(quality), trials), replaces)
    return outcome


def _changed_since(folder: StudyDir, plan: ResolvedStudy) -> list[str]:
    """The inputs that changed since the study in ``folder`` was written (from its
    ``provenance.json``): named in the summary, with the units computed again. None for
    a new folder, one of another study, or one whose provenance is damaged (the study
    rewrites it)."""
    if not folder.results.is_file():
        return []
    try:
        old = (folder.read_provenance() or {}).get("dataset")
    except DataError:
        return []
    if not isinstance(old, dict):
        return []
    # as provenance.json holds it (tuples as lists, other values as their repr)
    current = json.loads(json.dumps(plan.provenance, default=repr))
    return changed_inputs(plan.dataset, old, current)


def _writer() -> str:
    """A name of this run unique among the studies sharing a unit store."""
    return f"{os.getpid()}-{uuid.uuid4().hex[:12]}"


def _store_notes(store: UnitStore, warnings: dict[str, int]) -> dict[str, Any]:
    """The unit files this run refused (and recomputed) and the units another study
    computed at the same time; each also as a line among ``warnings`` when it happened."""
    rejected: list[Rejected] = store.rejected
    twice = store.computed_twice()
    if rejected:
        first = "; ".join(f"{r.path}: {r.reason}" for r in rejected[:SHOWN_REJECTED])
        warnings[f"unit store: unit files rejected and recomputed (first: {first})"] = len(rejected)
    if twice.by_others:
        warnings["unit store: units also computed by another study at the same time"] = (
            twice.by_others
        )
    if twice.by_itself:
        warnings[LOST_WORKER] = twice.by_itself
    return {
        "rejected": len(rejected),
        "rejected_first": [
            {"path": str(r.path), "reason": r.reason} for r in rejected[:SHOWN_REJECTED]
        ],
        "computed_twice": twice.by_others,
        "computed_again": twice.by_itself,
    }


def _unit_data(
    plan: ResolvedStudy,
    samples: Mapping[tuple[int, str, int], Samples],
    windows: Mapping[tuple[int, str], Windows],
) -> dict[tuple[int, int], UnitData]:
    """What the units of a (participant, horizon) read: that participant's tasks at that
    horizon, and their rollout windows (only the horizon-1 units roll out); the other
    participants' tasks too when a training set holds them (``cross_participant``)."""
    unit_data = {}
    others = plan.reads_other_participants()
    for participant, horizon in {(p, h) for p, _, h in samples}:
        unit_data[(participant, horizon)] = UnitData(
            samples={task: samples[(participant, task, horizon)] for task in plan.tasks},
            windows={task: windows[(participant, task)] for task in plan.tasks}
            if horizon == 1 and windows
            else {},
            others={
                (p, t): samples[(p, t, h)]
                for p, t, h in samples
                if p != participant and h == horizon
            }
            if others
            else {},
        )
    return unit_data


def _compute(
    plan: ResolvedStudy,
    unit_data: Mapping[tuple[int, int], UnitData],
    store: UnitStore,
    options: RunOptions,
    tally: UnitCounter,
) -> _Computed:
    """Tuning units first (their choices enter the fit units' keys), then fit units, each
    in this process or in workers that end with it (``exogen.execution.orphans``)."""
    tunes = tuning_units(plan)
    tally.step("tuning", len(tunes))
    tune_records = execute(run_tune_unit, tunes, unit_data, plan.registry, store, options, tally)
    tuned = {
        (u.participant, u.algorithm, u.home_task, u.forecast.horizon): tune_records[u.key]["chosen"]
        for u in tunes
    }
    fits = fit_units(plan, tuned)
    tally.step("fitting", len(fits))
    fit_records = execute(run_fit_unit, fits, unit_data, plan.registry, store, options, tally)
    return _Computed(tunes, fits, tune_records, fit_records, tally.counts())


def _summary(
    plan: ResolvedStudy,
    computed: _Computed,
    tables: tuple[pd.DataFrame, pd.DataFrame],
    context: tuple[Mapping[str, Any], Mapping[str, str], str],
    store: Path,
) -> dict[str, Any]:
    """The summary's values (its wall time is set by the caller, last): its R^2 scores
    are those of the one-task training sets, its skills of every training set
    (``build_summary``), its analyses those a run before kept in the unit ``store`` when
    they follow from the same table (``analysis_cache``). ``context``: the data-quality
    counts, the paths and the label, the config's with what its sizes did not do to the
    data (``size_notes``)."""
    config, records = plan.config, computed.fit_records
    results, tuning = tables
    quality, paths, label = context
    fits = computed.fits
    resampling = Resampling.of(config) if len(results) else None
    return build_summary(
        results=results,
        label=label,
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
        resampling=resampling,
        analyses=cached_analyses(store, results, resampling),
    )


# ---- outputs ----------------------------------------------------------------------------


def _resolved(plan: ResolvedStudy) -> StudyConfig:
    """The config with its participants, tasks and algorithms written out."""
    return plan.config.model_copy(
        update={
            "participants": list(plan.participants),
            "tasks": list(plan.tasks),
            "algorithms": plan.params,
        }
    )


def _write_folder(
    plan: ResolvedStudy,
    options: RunOptions,
    outcome: StudyOutcome,
    data: tuple[str, pd.DataFrame],
    replaces: bool,
) -> None:
    """Write every file of the folder (``data``: the quality findings as JSON and the
    trial table): built together beside it, then moved in with SIGINT and SIGTERM held
    back (``replace_folder_atomically``, the folder's other entries, its unit store among
    them, kept), so that an interrupted or failing run leaves the previous tables,
    summary and config whole, never a mix of two runs. A study that ``replaces`` another
    removes that one's tables and report only once its own are built."""
    quality, trials = data
    target = StudyDir(outcome.out)
    with replace_folder_atomically(target.path, whole=False) as building:
        folder = StudyDir(building)
        _write_start(plan, options, folder, outcome.summary["label"], target)
        # every file written after config.yaml records its identity (``exogen.config.identity``)
        outcome.summary["study"] = study_identity(folder)
        write_atomic(folder.quality, quality.encode("utf-8"))
        replace_atomically(folder.trials, lambda path: write_parquet(trials, path))
        summary = outcome.summary
        write_atomic(folder.summary_json, json.dumps(summary, indent=2).encode("utf-8"))
        write_atomic(folder.summary_md, summary_markdown(summary).encode("utf-8"))
        _write_tables(folder, plan, (outcome.results, outcome.tuning), options.csv)
        if replaces:
            clear(target)


def _write_start(
    plan: ResolvedStudy, options: RunOptions, folder: StudyDir, label: str, target: StudyDir
) -> None:
    """Record the resolved config and the provenance, each headed by the label, in
    ``folder``; the config names ``target`` as its ``out``, where the files go."""
    config = plan.config
    run = options.model_copy(
        update={"out": target.path, "unit_store": options.unit_store_dir(config)}
    )
    write_atomic(folder.config, config_yaml(_resolved(plan), run, label).encode("utf-8"))
    provenance = {
        "label": label,
        "choices": config.choices(),
        "dataset": plan.provenance,
        "algorithms": {
            name: {"params": plan.resolved_params[name], "tuned": plan.grids[name]}
            for name in plan.algorithms
        },
        "packages": package_versions(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    text = json.dumps(provenance, indent=2, default=repr)
    write_atomic(folder.provenance, text.encode("utf-8"))


def _counts(findings: list[Any], folder: StudyDir) -> dict[str, Any]:
    """The data-quality findings of a study counted by severity, and their file."""
    counts = {severity: 0 for severity in ("error", "warning", "info")}
    for finding in findings:
        counts[str(finding.severity)] = counts.get(str(finding.severity), 0) + 1
    return {"counts": counts, "path": str(folder.quality)}


def _paths(folder: StudyDir, store: UnitStore, csv: bool) -> dict[str, str]:
    """The files a study writes, as its summary lists them."""
    paths = {"results": str(folder.results)}
    if csv:
        paths["results (csv)"] = str(folder.results_csv)
    return paths | {"data quality": str(folder.quality), "unit store": str(store.directory)}


def _write_tables(
    folder: StudyDir, plan: ResolvedStudy, tables: tuple[pd.DataFrame, pd.DataFrame], csv: bool
) -> None:
    """The tables as CSV and Parquet. In Parquet, tasks and algorithms are ordered
    categoricals in the plan's order (a reader sorts as the study did), and the results'
    key-value metadata holds the config's sha256 and exogen's version (where it came from).
    Tasks are categorical only in one-task training: a pooled set's name (``H+V``) is not
    a task, and it is also the ``test_task`` of its ``fit_seconds`` rows."""
    results, tuning = tables
    task_order = pd.CategoricalDtype(list(plan.tasks), ordered=True)
    one_task = plan.config.training.sets_are_tasks
    names = [plan.result_name(name) for name in plan.algorithms]
    order = {
        **({"home_task": task_order, "test_task": task_order} if one_task else {}),
        "algorithm": pd.CategoricalDtype(names, ordered=True),
    }

    def ordered(frame: pd.DataFrame) -> pd.DataFrame:
        dtypes = {column: order[column] for column in frame.columns if column in order}
        outside = {c: set(frame[c].unique()) - set(dtype.categories) for c, dtype in dtypes.items()}
        assert not any(outside.values()), f"not in the plan (would be lost): {outside}"
        return frame.astype(dtypes)

    origin = {
        # the resolved config, as config.yaml records it (run options left out)
        CONFIG_SHA256_KEY: hashlib.sha256(
            load_config(folder.config).model_dump_json().encode()
        ).hexdigest(),
        VERSION_KEY: __version__,
        STUDY_KEY: str(study_identity(folder)),
    }
    replace_atomically(folder.tuning, lambda path: tuning.to_csv(path, index=False))
    replace_atomically(folder.tuning_parquet, lambda p: write_parquet(ordered(tuning), p))
    if csv:
        replace_atomically(folder.results_csv, lambda path: results.to_csv(path, index=False))
    # last: its presence means the study is complete
    replace_atomically(folder.results, lambda p: write_parquet(ordered(results), p, origin))


def _warning_counts(records: list[Mapping[str, Any]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for record in records:
        algorithm = record["description"]["algorithm"]
        for message, count in record.get("warnings", {}).items():
            key = f"{algorithm}: {message}"
            counts[key] = counts.get(key, 0) + count
    return dict(sorted(counts.items(), key=lambda kv: -kv[1])[:10])
