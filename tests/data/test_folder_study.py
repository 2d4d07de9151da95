"""A study on a folder of copies of PeARL files gives PeARL's numbers, and editing one
file recomputes only its participant's units."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exogen.config.run_options import RunOptions
from exogen.config.study import build_config
from exogen.data.folder import FolderDataset
from exogen.data.pearl import CACHE_DIR_ENV
from exogen.experiments.study import run_study
from tests.data.folder_helpers import describe

#: folder participant -> the PeARL participant its files are copies of
RENAMED = {7: 1, 9: 2}
TASKS = ["H", "RL"]
ALGORITHMS = {"knn": {}, "ridge": {}}
#: the units of one participant: per algorithm, 2 home tasks x 5 folds fit units; ridge
#: also tunes its alpha once per home task
UNITS_PER_PARTICIPANT = 2 * (2 * 5) + 2
#: the file's own names for some columns, and the units it records them in
MAPPING = {
    "ElbowAngle": "elbow_angle",
    "EMG_biceps": {"column": "biceps_effort", "unit": "effort"},
    "wrist_rad": {"column": "wrist_angle", "unit": "rad"},
    "wrist_rate_rad": {"column": "wrist_velocity", "unit": "rad/s"},
    "d_wrist_rad": {"column": "wrist_angle_backward_delta", "unit": "rad"},
}
TIMINGS = ("fit_seconds", "predict_seconds")


@pytest.fixture(scope="module")
def cache_env():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


def study(dataset: dict, participants: list[int], out: Path, store: Path):
    config = build_config(
        {"dataset": dataset, "participants": participants, "tasks": TASKS, "algorithms": ALGORITHMS}
    )
    options = RunOptions(out=out, unit_store=store, n_jobs=1)
    return run_study(config, options)


def numbers(results: pd.DataFrame) -> pd.DataFrame:
    """The results without timings, participants as PeARL numbers them, in one order."""
    table = results[~results["metric"].isin(TIMINGS)].copy()
    table["participant"] = table["participant"].map(lambda p: RENAMED.get(p, p))
    table["train_participants"] = table["train_participants"].map(
        lambda joined: "+".join(str(RENAMED.get(int(p), p)) for p in str(joined).split("+"))
    )
    for column in ("algorithm", "home_task", "test_task"):
        table[column] = table[column].astype(str)
    keys = [c for c in table.columns if c != "value"]
    return table.sort_values(keys).reset_index(drop=True)


@pytest.fixture(scope="module")
def folder_study(tmp_path_factory, pearl_root, cache_env):
    """Folder A: PeARL participants 1 and 2 renamed 7 and 9; participant 9's H file with
    its own column names; and the study on it."""
    base = tmp_path_factory.mktemp("folder")
    cache_env.setenv(CACHE_DIR_ENV, str(base / "cache"))
    root = base / "lab"
    files = []
    for mine, theirs in RENAMED.items():
        for task in TASKS:
            relative = f"subject-{mine}/{task.lower()}.csv"
            (root / relative).parent.mkdir(parents=True, exist_ok=True)
            source = pearl_root / f"participant{theirs}" / f"Processed_data_{task}.csv"
            shutil.copyfile(source, root / relative)
            files.append({"participant": mine, "task": task, "path": relative})
    renamed = root / "subject-9" / "h.csv"
    raw = pd.read_csv(renamed)
    raw.rename(columns={"psi_gyro_E": "ElbowAngle", "Bi_cl_effort": "EMG_biceps"}).to_csv(
        renamed, index=False
    )
    describe(root, {"name": "renamed-pearl", "files": files, "columns": MAPPING})
    outcome = study(
        {"name": "folder", "params": {"path": str(root)}}, [7, 9], base / "run", base / "units"
    )
    return root, base / "units", outcome


def test_a_folder_of_pearl_copies_gives_exactly_pearls_numbers(folder_study, tmp_path):
    _, _, outcome = folder_study
    pearl = study({"name": "pearl-myopro-2023"}, [1, 2], tmp_path / "run", tmp_path / "units")
    ours, theirs = numbers(outcome.results), numbers(pearl.results)
    assert len(ours) == len(theirs) > 0
    pd.testing.assert_frame_equal(ours, theirs, check_exact=True)


def copied(folder_study, tmp_path):
    """Folder A and its unit store copied elsewhere (a folder is identified by its files'
    checksums, not by where it is, so the copy reuses every unit)."""
    root, store, outcome = folder_study
    shutil.copytree(root, tmp_path / "lab")
    shutil.copytree(store, tmp_path / "units")
    return tmp_path / "lab", tmp_path / "units", outcome


def run_copy(root: Path, store: Path, out: Path):
    return study({"name": "folder", "params": {"path": str(root)}}, [7, 9], out, store)


def test_a_moved_folder_reuses_every_unit(folder_study, tmp_path):
    root, store, outcome = copied(folder_study, tmp_path)
    again = run_copy(root, store, tmp_path / "run")
    assert again.summary["units"]["computed"] == 0
    assert again.summary["units"]["reused"] == 2 * UNITS_PER_PARTICIPANT
    pd.testing.assert_frame_equal(numbers(again.results), numbers(outcome.results))


def test_editing_one_value_recomputes_only_that_participants_units(folder_study, tmp_path):
    root, store, outcome = copied(folder_study, tmp_path)
    path = root / "subject-7" / "rl.csv"
    before = FolderDataset(root).provenance()["sha256"]
    raw = pd.read_csv(path)
    # row 0: the first point of the first averaged trial, so the edit counts
    raw.loc[0, "Bi_cl_effort"] += 1.0
    raw.to_csv(path, index=False)
    after = FolderDataset(root).provenance()["sha256"]
    assert after["subject-7/rl.csv"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert {k for k in before if before[k] != after[k]} == {"subject-7/rl.csv"}
    edited = run_copy(root, store, tmp_path / "run")
    assert edited.summary["units"]["computed"] == UNITS_PER_PARTICIPANT
    assert edited.summary["units"]["reused"] == UNITS_PER_PARTICIPANT
    ours, first = numbers(edited.results), numbers(outcome.results)
    nine = ours["participant"] == RENAMED[9]
    pd.testing.assert_frame_equal(ours[nine], first[nine], check_exact=True)
    assert not np.array_equal(ours[~nine]["value"], first[~nine]["value"])


def test_a_file_in_radians_gives_pearls_numbers_to_rounding(folder_study, tmp_path):
    root, store, outcome = copied(folder_study, tmp_path)
    path = root / "subject-9" / "rl.csv"
    raw = pd.read_csv(path)
    radians = {
        "psi_gyro_H": "wrist_rad",
        "filtered_gyro_z_H": "wrist_rate_rad",
        "del_psi_gyro_H": "d_wrist_rad",
    }
    for degrees in radians:
        raw[degrees] = np.deg2rad(raw[degrees])
    raw.rename(columns=radians).to_csv(path, index=False)
    converted = run_copy(root, store, tmp_path / "run")
    # only participant 9 read the changed file
    assert converted.summary["units"]["computed"] == UNITS_PER_PARTICIPANT
    ours, first = numbers(converted.results), numbers(outcome.results)
    # degrees -> radians -> degrees moves a value by at most an ulp or two: the scores
    # agree to far below their printed precision, not bit for bit
    np.testing.assert_allclose(ours["value"], first["value"], rtol=1e-9, atol=1e-12)
    seven = ours["participant"] == RENAMED[7]
    pd.testing.assert_frame_equal(ours[seven], first[seven], check_exact=True)
