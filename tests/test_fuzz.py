"""Property-based fuzzing (Hypothesis) of every way a user hands exogen a file or a flag.

The property, for config documents (YAML and TOML of arbitrary nesting and types, and
mutations of ``examples/paper.yaml``), Processed CSV files (random cells, columns,
truncations, encodings), raw Model recordings (byte mutations), model files (random byte
edits) and CLI argument lists: exogen either succeeds or raises an ``ExogenError`` (the
CLI: exit 0, or one ``error:`` line and exit 2 or 3), never another exception, and the
input file is unchanged.

Seeded (``derandomize``) with a fixed budget: the module takes under a minute of wall
time on a busy 2-core machine. A longer run (docs/reliability.md) raises every
budget: ``EXOGEN_FUZZ_EXAMPLES=2000 pytest tests/test_fuzz.py``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import shutil
import zipfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.data.model_files import load_model_file
from exogen.data.processed import load_processed
from exogen.datasets import resolve_dataset
from exogen.errors import ExogenError
from exogen.experiments.model_file import METADATA_MEMBER
from tests.data.model_file_lines import NAME as MODEL_NAME
from tests.data.model_file_lines import synthetic_lines
from tests.experiments.model_archives import rezipped, with_metadata

REPO = Path(__file__).resolve().parents[1]
#: examples per property; the documented longer run raises it
EXAMPLES = int(os.environ.get("EXOGEN_FUZZ_EXAMPLES", "300"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}
runner = CliRunner()


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def survives(call: Any, path: Path) -> Any:
    """Call ``call()``: a value, or None for an ``ExogenError``; ``path`` must not change
    (any other exception fails the property, with its traceback)."""
    before = digest(path)
    try:
        value = call()
    except ExogenError as error:
        assert "\n" not in str(error), str(error)
        value = None
    assert digest(path) == before
    return value


# ---- config documents -------------------------------------------------------------------

FIELDS = list(yaml.safe_load((REPO / "examples" / "paper.yaml").read_text()))
KEYS = st.one_of(st.sampled_from(FIELDS), st.text(max_size=8))
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(allow_nan=False),
    st.text(max_size=12),
    st.sampled_from(["knn", "ridge", "all", "H", "synthetic", "paper", "subsample"]),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(KEYS, inner, max_size=4)),
    max_leaves=12,
)
DOCUMENTS = st.dictionaries(KEYS, VALUES, max_size=6)


def toml_value(value: Any) -> str | None:
    """``value`` as a TOML value (None where TOML has none: null)."""
    if value is None:
        return None
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, int | float | str):
        return json.dumps(value)
    if isinstance(value, list):
        items = [v for v in map(toml_value, value) if v is not None]
        return "[" + ", ".join(items) + "]"
    pairs = [(k, toml_value(v)) for k, v in value.items()]
    return "{" + ", ".join(f"{json.dumps(k)} = {v}" for k, v in pairs if v is not None) + "}"


def toml_document(document: dict[str, Any]) -> str:
    pairs = [(k, toml_value(v)) for k, v in document.items()]
    return "".join(f"{json.dumps(k)} = {v}\n" for k, v in pairs if v is not None)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@FUZZ
@given(document=DOCUMENTS, form=st.sampled_from(["yaml", "toml"]))
def test_any_config_document_loads_or_is_a_config_error(folder, document, form):
    path = folder / f"config.{form}"
    text = yaml.safe_dump(document) if form == "yaml" else toml_document(document)
    path.write_text(text, encoding="utf-8")
    survives(lambda: exogen.load_config(path), path)


PAPER = (REPO / "examples" / "paper.yaml").read_bytes()


@st.composite
def mutated(draw: st.DrawFn, original: bytes) -> bytes:
    """``original`` with a few bytes deleted, inserted or replaced, or cut short."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(data)))
        kind = draw(st.sampled_from(["delete", "insert", "replace", "cut"]))
        if kind == "cut":
            del data[at:]
        elif kind == "delete":
            del data[at : at + draw(st.integers(1, 8))]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=6))
        elif at < len(data):
            data[at] = draw(st.integers(0, 255))
    return bytes(data)


@FUZZ
@given(data=mutated(PAPER))
def test_a_mutated_example_config_loads_or_is_a_config_error(folder, data):
    path = folder / "paper.yaml"
    path.write_bytes(data)
    survives(lambda: exogen.load_config(path), path)


# ---- Processed CSV files ----------------------------------------------------------------

RECORDING = resolve_dataset("synthetic", SMALL).processed_frame(1, "E").head(30).to_csv()
CELLS = st.one_of(
    st.text(max_size=6),
    st.floats().map(repr),
    st.integers().map(str),
    st.sampled_from(["", "nan", "inf", "-inf", "1e309", "1e308", "NA", '"', ",", "\n"]),
)


@st.composite
def edited_recording(draw: st.DrawFn) -> bytes:
    """The recording with cells, columns or lines edited, cut short or re-encoded."""
    lines = RECORDING.splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 3))):
        row = draw(st.integers(0, len(lines) - 1))
        fields = lines[row].rstrip("\n").split(",")
        kind = draw(st.sampled_from(["cell", "drop_field", "add_field", "drop_line", "copy"]))
        column = draw(st.integers(0, len(fields) - 1))
        if kind == "cell":
            fields[column] = draw(CELLS)
        elif kind == "drop_field":
            del fields[column]
        elif kind == "add_field":
            fields.insert(column, draw(CELLS))
        if kind == "drop_line":
            del lines[row]
        elif kind == "copy":
            lines.insert(row, lines[row])
        else:
            lines[row] = ",".join(fields) + "\n"
    text = "".join(lines)
    encoding = draw(st.sampled_from(["utf-8", "utf-8-sig", "latin-1", "utf-16", "cp1252"]))
    data = text.encode(encoding, errors="replace")
    if draw(st.booleans()):
        data = data[: draw(st.integers(0, len(data)))]
    return data


@FUZZ
@given(data=st.one_of(edited_recording(), mutated(RECORDING.encode())))
def test_any_processed_file_loads_or_is_a_data_error(folder, data):
    path = folder / "Processed_data_E.csv"
    path.write_bytes(data)
    survives(lambda: load_processed(path, participant=1, task="E"), path)


MODEL_RECORDING = "".join(",".join(row) + "\n" for row in synthetic_lines(20)).encode()


@FUZZ
@given(data=mutated(MODEL_RECORDING))
def test_any_raw_model_recording_loads_or_is_a_data_error(folder, data):
    path = folder / MODEL_NAME
    path.write_bytes(data)
    survives(lambda: load_model_file(path), path)


# ---- model files ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def model_bytes(folder: Path) -> bytes:
    """One small model (ridge on the small synthetic MyoPro), fitted once."""
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    )
    model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
    path = model.save(folder / "model.skops")
    return Path(path).read_bytes()


@st.composite
def edited_model(draw: st.DrawFn, original: bytes) -> bytes:
    """Random bytes of the file edited; or one member's bytes edited, or one field of the
    metadata given another value, inside a valid zip; or a field edited and the checksum
    recomputed (so that the checks behind the checksum are fuzzed too)."""
    with zipfile.ZipFile(io.BytesIO(original)) as archive:
        members = sorted(archive.namelist())
        metadata = json.loads(archive.read(METADATA_MEMBER))
    kind = draw(st.sampled_from(["bytes", "member", "field", "resigned field"]))
    if kind == "bytes":
        return draw(mutated(original))
    if kind == "member":
        member = draw(st.sampled_from(members))
        with zipfile.ZipFile(io.BytesIO(original)) as archive:
            content = archive.read(member)
        return rezipped(original, member, draw(mutated(content)))
    field = draw(st.sampled_from(sorted(metadata)))
    if kind == "resigned field":
        return with_metadata(original, **{field: draw(VALUES)})
    metadata[field] = draw(VALUES)
    return rezipped(original, METADATA_MEMBER, json.dumps(metadata).encode())


@FUZZ
@given(data=st.data())
def test_an_edited_model_file_loads_and_predicts_or_is_a_data_error(folder, model_bytes, data):
    path = folder / "edited.skops"
    path.write_bytes(data.draw(edited_model(model_bytes)))
    recording = folder / "Processed_data_E.csv"
    recording.write_text(RECORDING, encoding="utf-8")
    model = survives(lambda: exogen.load_model(path), path)
    if model is not None:
        survives(lambda: model.predict_file(recording), recording)


# ---- command lines ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def files(folder: Path, model_bytes: bytes) -> dict[str, Path]:
    """Paths the command lines may name: a model, a recording, a folder, nothing."""
    (folder / "cli").mkdir(exist_ok=True)
    model = folder / "cli" / "model.skops"
    model.write_bytes(model_bytes)
    recording = folder / "cli" / "Processed_data_E.csv"
    recording.write_text(RECORDING, encoding="utf-8")
    notes = folder / "cli" / "notes.txt"
    notes.write_text("a user's notes\n")
    return {
        "MODEL": model,
        "RECORDING": recording,
        "NOTES": notes,
        "FOLDER": folder / "cli",
        "NOWHERE": folder / "cli" / "nowhere" / "x.csv",
        "OUT": folder / "cli" / "predictions.csv",
    }


COMMANDS = [
    ["models"],
    ["models", "show"],
    ["predict"],
    ["report"],
    ["data", "quality"],
    ["data", "info"],
    ["--version"],
]
PATHS = ["MODEL", "RECORDING", "NOTES", "FOLDER", "NOWHERE", "OUT"]
FLAGS = ["--out", "-o", "--threshold", "--json", "-q", "-v", "--help", "--dataset"]
WORDS = ["synthetic", "pearl", "-1", "0", "80", "1e9", "nan", "--", "-", ""]
TOKENS = st.one_of(st.sampled_from([*PATHS, *FLAGS, *WORDS]), st.text(max_size=6))


@FUZZ
@given(command=st.sampled_from(COMMANDS), tokens=st.lists(TOKENS, max_size=5))
def test_any_command_line_succeeds_or_says_one_line(files, command, tokens):
    arguments = [*command, *(str(files.get(t, t)) for t in tokens)]
    inputs = [files[name] for name in ("MODEL", "RECORDING", "NOTES")]
    before = [digest(path) for path in inputs]
    result = runner.invoke(app, arguments, env={"EXOGEN_DATA_DIR": str(files["FOLDER"])})
    assert result.exit_code in (0, 2, 3, 4), (arguments, result.output, result.exception)
    assert not isinstance(result.exception, Exception) or isinstance(
        result.exception, SystemExit
    ), (arguments, result.exception)
    if result.exit_code in (2, 3):
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:"), (arguments, result.stderr)
    assert [digest(path) for path in inputs] == before
    shutil.rmtree(files["FOLDER"] / "report", ignore_errors=True)
