"""A model file whose metadata or members were edited or damaged is a ``DataError`` of
one line naming the file (exit 3 from ``exogen predict``), never a numpy or zlib error
from inside the prediction: the cases the fuzzer (tests/test_fuzz.py) found. The edits
here recompute the file's checksum (tests/experiments/test_model_integrity.py tests the
checksum itself), so that the field checks behind it are tested too."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.errors import DataError
from exogen.experiments.model_file import METADATA_MEMBER
from tests.experiments.model_archives import small_ridge_file, with_metadata

runner = CliRunner()


@pytest.fixture(scope="module")
def model_bytes(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    return small_ridge_file(tmp_path_factory.mktemp("model"))


EDITS = {
    "inputs a mapping": ({"inputs": {"a": 1}}, "field 'inputs'"),
    "history a text": ({"history": "two"}, "field 'history'"),
    "history form unknown": ({"history_form": "x"}, "unknown history form 'x'"),
    "target unknown": ({"target": "ahead"}, "unknown target 'ahead'"),
    "an output dropped": (
        {"outputs": ["elbow_angle_delta"]},
        "1 output(s) for target 'forward_delta', which predicts 4",
    ),
    "a feature renamed": ({"features": ["x"]}, "does not follow from the inputs"),
    "rows before below the history": ({"history": 2, "rows_before": 1}, "rows_before 1"),
    "a calibration width dropped": (
        {"calibration": {"n": 10, "half_widths": {"0.9": [0.1]}, "ood_threshold": 1.0}},
        "field 'calibration.half_widths': one width per output (4)",
    ),
    "a negative calibration width": (
        {"calibration": {"n": 10, "half_widths": {"0.9": [-1.0] * 4}, "ood_threshold": 1.0}},
        "field 'calibration.half_widths.0.9.0'",
    ),
}


@pytest.mark.parametrize(("changed", "words"), EDITS.values(), ids=EDITS.keys())
def test_edited_and_resigned_metadata_is_refused_at_load(tmp_path, model_bytes, changed, words):
    path = tmp_path / "edited.skops"
    path.write_bytes(with_metadata(model_bytes, **changed))
    with pytest.raises(DataError) as caught:
        exogen.load_model(path)
    assert words in str(caught.value) and "\n" not in str(caught.value)
    assert caught.value.file == str(path)


def test_a_damaged_compressed_member_is_a_data_error(tmp_path, model_bytes):
    """The metadata member is deflated: bytes changed inside it break the stream."""
    start = model_bytes.index(METADATA_MEMBER.encode()) + len(METADATA_MEMBER) + 40
    damaged = bytearray(model_bytes)
    damaged[start : start + 8] = b"\xff" * 8
    path = tmp_path / "damaged.skops"
    path.write_bytes(bytes(damaged))
    result = runner.invoke(app, ["models", "show", str(path)])
    assert result.exit_code == 3, result.output
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: file {path}: damaged model file")


def test_a_directory_is_no_model_file(tmp_path):
    folder = tmp_path / "x.skops"
    folder.mkdir()
    with pytest.raises(DataError, match="is a folder, not a model file"):
        exogen.load_model(folder)
