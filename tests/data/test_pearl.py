"""The real PeARL files: registry, checksums, shapes, recordings and blocks."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.data import pearl
from exogen.data.schema import BACKWARD_DELTAS, INPUTS, TASK_CODES
from exogen.errors import DataError

# rows per participant and task, as published (counted independently with `wc -l` - 1)
ROWS = {
    1: {"H": 15767, "V": 20905, "LR": 14798, "RL": 13613, "E": 15531, "P": 14311},
    2: {"H": 15830, "V": 15848, "LR": 15861, "RL": 15890, "E": 15880, "P": 17204},
    3: {"H": 15896, "V": 15878, "LR": 15448, "RL": 15891, "E": 15833, "P": 15839},
}
# rows where a second recording starts (a NaN row of the del_* columns)
# threshold blocks, counted with plain pandas on the raw CSV (a change of the elbow
# threshold pair, or a recording start); split recordings repeat or skip combinations
BLOCKS = {
    1: {"H": 81, "V": 109, "LR": 76, "RL": 71, "E": 81, "P": 77},
    2: {"H": 81, "V": 81, "LR": 81, "RL": 81, "E": 81, "P": 89},
    3: {"H": 83, "V": 81, "LR": 79, "RL": 81, "E": 81, "P": 81},
}
JOINS = {
    (1, "V"): 5223,
    (1, "LR"): 14028,
    (1, "RL"): 4176,
    (1, "P"): 13202,
    (2, "P"): 12016,
    (3, "H"): 14183,
    (3, "LR"): 10767,
}


def test_registry_lists_every_manifest_file(pearl_root):
    manifest = (pearl_root / "MANIFEST.tsv").read_text().splitlines()[1:]
    listed = {line.split("\t")[0]: line.split("\t")[2] for line in manifest}
    assert listed == pearl.CHECKSUMS


@pytest.mark.parametrize("participant", [1, 2, 3])
@pytest.mark.parametrize("task", TASK_CODES)
def test_all_study_files_load_with_their_shapes(pearl, participant, task):
    frame = pearl.load_task(participant, task)
    assert len(frame) == ROWS[participant][task]
    assert frame.loc[:, list(INPUTS)].notna().all().all()
    starts = np.flatnonzero(frame[list(BACKWARD_DELTAS)].isna().all(axis=1).to_numpy())
    join = JOINS.get((participant, task))
    assert starts.tolist() == ([0] if join is None else [0, join])
    assert frame["recording"].nunique() == len(starts)
    assert frame["block"].nunique() == BLOCKS[participant][task]
    assert (np.diff(frame["block"].to_numpy()) >= 0).all()


def test_participant1_lr_segments(pearl):
    frame = pearl.load_task(1, "LR")
    assert frame["recording"].iloc[14027] == 0 and frame["recording"].iloc[14028] == 1
    assert frame["block"].iloc[14028] == frame["block"].iloc[14027] + 1
    first = frame[frame["block"] == 0]
    assert (first[["biceps_threshold", "triceps_threshold"]] == 50).all().all()


def test_local_checksum_mismatch_names_the_file(tmp_path, monkeypatch, pearl_root):
    relative = pearl.processed_path(1, "H")
    copy = tmp_path / pearl.NAME / relative
    copy.parent.mkdir(parents=True)
    data = (pearl_root / relative).read_bytes()
    copy.write_bytes(data[:-10] + b"0000000000")
    monkeypatch.setenv(pearl.DATA_DIR_ENV, str(tmp_path))
    with pytest.raises(DataError, match="checksum mismatch") as info:
        pearl.fetch_file(relative)
    assert info.value.file == str(copy.resolve())


def test_data_dir_without_dataset_folder_is_an_error(tmp_path, monkeypatch):
    monkeypatch.setenv(pearl.DATA_DIR_ENV, str(tmp_path))
    with pytest.raises(DataError, match="does not hold a pearl-myopro-2023/ folder"):
        pearl.fetch_file(pearl.processed_path(1, "H"))


def test_unknown_participant_is_an_error(pearl):
    with pytest.raises(DataError, match="participant 4"):
        pearl.load_task(4, "H")
