"""Folder datasets: layout, description, column mapping and units, checksums, Model files."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pandas as pd
import pytest

from exogen.data.folder import FolderDataset
from exogen.data.folder.checksums import CACHE_FILE, file_checksums
from exogen.data.pearl import CACHE_DIR_ENV, PearlDataset
from exogen.data.processed import load_processed
from exogen.data.registry import participant_provenance
from exogen.datasets import get_dataset, open_dataset
from exogen.errors import ConfigError, DataError
from tests.data.folder_helpers import (
    describe,
    hashes,
    processed_folder,
    processed_frame,
    write_csv,
)


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    """Checksums cached in the test's own folder, never the user's cache."""
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_folder_laid_out_like_pearl_needs_no_description(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(3, 1), tasks=("V", "H", "CUP"))
    dataset = open_dataset(root)
    assert isinstance(dataset, FolderDataset)
    assert dataset.participants() == (1, 3)
    # PeARL's codes in PeARL's order first, then any other code
    assert dataset.tasks() == ("H", "V", "CUP")
    assert dataset.task_names() == {"H": "Horizontal", "V": "Vertical", "CUP": "CUP"}
    path = root / "participant3" / "Processed_data_CUP.csv"
    frame = dataset.load_task(3, "CUP")
    expected = load_processed(path, participant=3, task="H")
    pd.testing.assert_frame_equal(
        frame.drop(columns="task"), expected.drop(columns="task"), check_exact=True
    )
    assert set(frame["task"]) == {"CUP"}


def test_a_description_names_files_participants_tasks_and_columns(tmp_path):
    root = tmp_path / "lab"
    raw = processed_frame(10)
    renamed = raw.rename(columns={"psi_gyro_E": "ElbowDeg", "Bi_cl_effort": "emg_biceps"})
    write_csv(renamed, root / "s07" / "drinking.csv")
    write_csv(raw, root / "s07" / "reach.csv")
    describe(
        root,
        {
            "name": "my-lab",
            "tasks": [{"code": "DR", "name": "Drinking"}, {"code": "RE"}],
            "participants": [7],
            "files": [
                {"participant": 7, "task": "DR", "path": "s07/drinking.csv"},
                {"participant": 7, "task": "RE", "path": "s07/reach.csv"},
            ],
            "columns": {
                "ElbowDeg": "elbow_angle",
                "emg_biceps": {"column": "biceps_effort", "unit": "effort"},
            },
        },
    )
    dataset = FolderDataset(root)
    assert (dataset.name, dataset.participants(), dataset.tasks()) == ("my-lab", (7,), ("DR", "RE"))
    assert dataset.task_names() == {"DR": "Drinking", "RE": "RE"}
    drinking, reach = dataset.load_task(7, "DR"), dataset.load_task(7, "RE")
    assert np.array_equal(drinking["elbow_angle"], raw["psi_gyro_E"])
    assert np.array_equal(drinking["biceps_effort"], raw["Bi_cl_effort"])
    signals = [c for c in reach.columns if c not in ("task",)]
    pd.testing.assert_frame_equal(drinking[signals], reach[signals], check_exact=True)


def test_radians_are_converted_to_degrees(tmp_path):
    root = tmp_path / "lab"
    raw = processed_frame(10)
    radians = raw.assign(
        psi_gyro_H=raw["psi_gyro_H"] * np.pi / 180, filtered_gyro_z_H=raw["filtered_gyro_z_H"]
    )
    write_csv(radians, root / "participant1" / "Processed_data_H.csv")
    describe(
        root,
        {
            "columns": {
                "psi_gyro_H": {"column": "wrist_angle", "unit": "rad"},
                "filtered_gyro_z_H": {"column": "wrist_velocity", "unit": "deg/s"},
            }
        },
    )
    frame = FolderDataset(root).load_task(1, "H")
    on_disk = pd.read_csv(root / "participant1" / "Processed_data_H.csv")["psi_gyro_H"]
    # 1 rad = 180/pi degrees (hand conversion of what the file holds)
    np.testing.assert_array_equal(frame["wrist_angle"], on_disk.to_numpy() * (180 / np.pi))
    np.testing.assert_allclose(frame["wrist_angle"], raw["psi_gyro_H"], rtol=1e-14)
    np.testing.assert_array_equal(frame["wrist_velocity"], raw["filtered_gyro_z_H"])


@pytest.mark.parametrize(
    ("description", "words"),
    [
        ({"colour": "red"}, "field 'colour' is not a field; valid at the top level: name,"),
        (
            {"files": [{"participant": 1, "task": "H", "path": "a.csv", "kind": "x"}]},
            "field 'files.0.kind' is not a field; valid in files: participant, task, path, format",
        ),
        ({"sampling_rate": 100}, "field 'sampling_rate': 100 Hz; exogen's study runs at 20 Hz"),
        ({"delimiter": ":"}, "field 'delimiter'"),
        ({"columns": {"a": "elbow"}}, "field 'columns.a': unknown canonical column 'elbow'"),
        (
            {"columns": {"a": {"column": "elbow_angle", "unit": "grad"}}},
            "field 'columns.a': unit 'grad' is not one of elbow_angle's: deg, rad",
        ),
        (
            {"columns": {"a": "elbow_angle", "b": "elbow_angle"}},
            "field 'columns.b': 'elbow_angle' is also the target of column 'a'",
        ),
        ({"tasks": [{"code": "H H"}]}, "field 'tasks.0.code'"),
        # no field 'files': the files were found by their paths, and the message says so
        (
            {"tasks": [{"code": "V"}]},
            "(files found by their paths, participant<N>/Processed_data_<TASK>.csv): task 'H' "
            "is not in field 'tasks' of ",
        ),
        (
            {"participants": [2]},
            "(files found by their paths, participant<N>/Processed_data_<TASK>.csv): "
            "participant 1 is not in field 'participants' of ",
        ),
    ],
)
def test_a_bad_description_is_one_line_naming_the_field(tmp_path, description, words):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    describe(root, description)
    before = hashes(root)
    with pytest.raises(ConfigError) as info:
        FolderDataset(root)
    assert words in str(info.value)
    assert "\n" not in str(info.value)
    assert hashes(root) == before


def test_open_dataset_takes_a_folder_or_a_name(tmp_path, monkeypatch):
    assert isinstance(open_dataset("pearl-myopro-2023"), PearlDataset)
    with pytest.raises(ConfigError, match="unknown dataset 'no-such-thing'"):
        open_dataset("no-such-thing")
    with pytest.raises(ConfigError, match="no such folder"):
        FolderDataset(tmp_path / "missing")
    with pytest.raises(DataError, match=r"no participant<N>/Processed_data_<TASK>\.csv"):
        FolderDataset(tmp_path)


def test_checksums_are_cached_by_path_size_and_mtime(tmp_path, cache_dir, monkeypatch):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    path = root / "participant1" / "Processed_data_H.csv"
    truth = hashlib.sha256(path.read_bytes()).hexdigest()
    assert file_checksums([path]) == {path: truth}
    entry = json.loads((cache_dir / CACHE_FILE).read_text())[str(path.resolve())]
    assert entry == {
        "size": path.stat().st_size,
        "mtime_ns": path.stat().st_mtime_ns,
        "sha256": truth,
    }
    import exogen.data.folder.checksums as checksums

    monkeypatch.setattr(checksums, "sha256_of", lambda p: pytest.fail("hashed again"))
    assert file_checksums([path]) == {path: truth}  # from the cache
    monkeypatch.undo()
    monkeypatch.setenv(CACHE_DIR_ENV, str(cache_dir))
    path.write_bytes(path.read_bytes().replace(b"50", b"40", 1))
    edited = hashlib.sha256(path.read_bytes()).hexdigest()
    assert edited != truth and file_checksums([path]) == {path: edited}


def test_a_damaged_cache_is_ignored(tmp_path, cache_dir):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    cache_dir.mkdir()
    (cache_dir / CACHE_FILE).write_text("{not json")
    path = root / "participant1" / "Processed_data_H.csv"
    assert file_checksums([path]) == {path: hashlib.sha256(path.read_bytes()).hexdigest()}


def test_provenance_names_every_file_and_each_participant_only_its_own(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1, 2), tasks=("H", "V"))
    dataset = FolderDataset(root)
    truth = hashes(root)
    assert dataset.provenance()["sha256"] == truth
    own = participant_provenance(dataset, 2)["sha256"]
    assert own == {k: v for k, v in truth.items() if k.startswith("participant2/")}
    # a dataset without the method: its whole provenance
    pearl = PearlDataset()
    assert participant_provenance(pearl, 1) == pearl.provenance()


def test_a_file_edited_after_its_checksum_is_refused(tmp_path):
    root = processed_folder(tmp_path / "data", participants=(1,), tasks=("H",))
    dataset = FolderDataset(root)
    dataset.provenance()
    path = root / "participant1" / "Processed_data_H.csv"
    path.write_bytes(path.read_bytes() + b"\n")
    with pytest.raises(DataError, match="changed after its checksum was taken"):
        dataset.load_task(1, "H")


def test_model_files_go_through_the_preprocessing_pipeline(tmp_path, pearl_root):
    from exogen.data.model_files import load_model_file
    from exogen.preprocess.pipeline import process_task

    name = "Model_data_20231212-114813_LeftFootRightEye.csv"
    copy = tmp_path / "lab" / "p1" / name
    copy.parent.mkdir(parents=True)
    copy.write_bytes((pearl_root / "participant1" / name).read_bytes())
    describe(
        tmp_path / "lab",
        {"files": [{"participant": 1, "task": "LR", "path": f"p1/{name}", "format": "model"}]},
    )
    frame = open_dataset(tmp_path / "lab").load_task(1, "LR")
    by_name = get_dataset("folder", path=str(tmp_path / "lab")).load_task(1, "LR")
    pd.testing.assert_frame_equal(by_name, frame)  # the registry opens it alike
    expected = process_task([load_model_file(pearl_root / "participant1" / name)]).frame
    np.testing.assert_array_equal(frame["elbow_angle"], expected["psi_gyro_E"])
    np.testing.assert_array_equal(frame["hand_open_threshold"], expected["Op_op_E_T"])
    assert len(frame) == len(expected)


def test_model_files_without_the_pipeline_are_a_clear_error(tmp_path):
    root = tmp_path / "lab"
    (root / "Model_data_20240101-000000_X.csv").parent.mkdir(parents=True)
    (root / "Model_data_20240101-000000_X.csv").write_text("x\n1\n")
    describe(
        root,
        {
            "files": [
                {
                    "participant": 1,
                    "task": "X",
                    "path": "Model_data_20240101-000000_X.csv",
                    "format": "model",
                }
            ]
        },
    )
    with pytest.raises(ConfigError, match="Model files need the preprocessing pipeline"):
        FolderDataset(root).load_task(1, "X")


def test_exogen_load_dataset_reads_a_folder_with_model_files(tmp_path, pearl_root):
    import exogen

    name = "Model_data_20231212-114813_LeftFootRightEye.csv"
    copy = tmp_path / "lab" / name
    copy.parent.mkdir(parents=True)
    copy.write_bytes((pearl_root / "participant1" / name).read_bytes())
    describe(
        tmp_path / "lab",
        {"files": [{"participant": 1, "task": "LR", "path": name, "format": "model"}]},
    )
    dataset = exogen.load_dataset(tmp_path / "lab")
    assert isinstance(dataset.source, FolderDataset)  # load_dataset adds frame()
    assert len(dataset.load_task(1, "LR")) > 0
    assert len(dataset.frame()) == len(dataset.load_task(1, "LR"))
    assert isinstance(exogen.load_dataset("pearl-myopro-2023").source, PearlDataset)


def test_concurrent_writers_of_the_cache_lose_no_entry(tmp_path, cache_dir):
    from concurrent.futures import ThreadPoolExecutor

    root = processed_folder(tmp_path / "data", participants=tuple(range(1, 9)), tasks=("H",))
    paths = sorted(root.glob("participant*/Processed_data_H.csv"))
    with ThreadPoolExecutor(8) as pool:
        list(pool.map(lambda path: file_checksums([path]), paths))
    entries = json.loads((cache_dir / CACHE_FILE).read_text())
    assert {str(p.resolve()) for p in paths} <= set(entries)
