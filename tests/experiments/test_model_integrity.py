"""A model file proves its integrity: its metadata carries the sha256 of its payload and
metadata, checked at load. A payload edited into another valid model (which would
predict, exit 0, without the checksum), an edited metadata field and a removed checksum
are each one ``DataError`` line, exit 3 from ``exogen predict`` and ``exogen models
show``, with every file (model, recording, an earlier output) unchanged."""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.datasets import resolve_dataset
from exogen.experiments.model_file import METADATA_MEMBER
from tests.experiments.model_archives import (
    SMALL,
    hand_checksum,
    members_of,
    rezipped,
    small_ridge_file,
    with_metadata,
)

runner = CliRunner()


@pytest.fixture(scope="module")
def model_bytes(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    return small_ridge_file(tmp_path_factory.mktemp("model"))


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def doubled_coefficients(original: bytes) -> bytes:
    """The model with its largest array (ridge's coefficients) doubled: another valid
    model, which loads and predicts other numbers."""
    members = members_of(original)
    name = max((n for n in members if n.endswith(".npy")), key=lambda n: len(members[n]))
    array = np.load(io.BytesIO(members[name]))
    packed = io.BytesIO()
    np.save(packed, array * 2.0)
    return rezipped(original, name, packed.getvalue())


def test_the_checksum_is_the_sha256_of_the_members_and_the_metadata(model_bytes):
    members = members_of(model_bytes)
    metadata = json.loads(members[METADATA_MEMBER])
    assert metadata["checksum"] == hand_checksum(members, metadata)


def predict_refused(tmp_path: Path, model: bytes, words: str) -> None:
    path = tmp_path / "edited.skops"
    path.write_bytes(model)
    recording = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(recording)
    out = tmp_path / "predictions.csv"
    before = {p: digest(p) for p in (path, recording)}
    result = runner.invoke(app, ["predict", str(path), str(recording), "--out", str(out)])
    assert result.exit_code == 3, result.output
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: file {path}: ") and words in line, line
    assert {p: digest(p) for p in before} == before and not out.exists()
    shown = runner.invoke(app, ["models", "show", str(path)])
    assert shown.exit_code == 3 and words in shown.stderr


def test_a_payload_edited_into_another_valid_model_is_refused(tmp_path, model_bytes):
    edited = doubled_coefficients(model_bytes)
    predict_refused(tmp_path, edited, "checksum mismatch")
    # the same payload with its checksum recomputed loads and predicts otherwise: only
    # the checksum told the edit
    resigned = tmp_path / "resigned.skops"
    resigned.write_bytes(with_metadata(edited))
    frame = resolve_dataset("synthetic", SMALL).load_task(1, "E")
    original = tmp_path / "original.skops"
    original.write_bytes(model_bytes)
    changed, before = (
        exogen.load_model(path).predict(frame).select_dtypes("number").to_numpy()
        for path in (resigned, original)
    )
    assert changed.shape == before.shape and not np.allclose(changed, before)


def test_an_edited_metadata_field_is_refused(tmp_path, model_bytes):
    # a valid value of the field: only the checksum can tell
    edited = with_metadata(model_bytes, resign=False, participant=2)
    predict_refused(tmp_path, edited, "checksum mismatch")


def test_a_model_file_without_its_checksum_is_refused(tmp_path, model_bytes):
    members = members_of(model_bytes)
    metadata = json.loads(members[METADATA_MEMBER])
    del metadata["checksum"]
    stripped = rezipped(model_bytes, METADATA_MEMBER, json.dumps(metadata).encode())
    predict_refused(tmp_path, stripped, "has no 'checksum' of its content")
