"""Bad recordings, as a user might hand them over: every one is a ``DataError`` whose
one-line message names the file, the row and the column where there is one, the CLI
reports it (``data process`` exits 3 with that line, ``data quality`` exits 4 with it as
a finding), and the file itself is never changed (compared by sha256). The good
files behind each case are made up here (``crafted``, ``synthetic_lines``), never real
data."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.model_files import load_model_file
from exogen.data.processed import load_processed
from exogen.errors import DataError
from tests.data.folder_helpers import crafted
from tests.data.model_file_lines import NAME as MODEL_NAME
from tests.data.model_file_lines import synthetic_lines, write

runner = CliRunner()
#: where the crafted Processed file's first number of data row 2 ('psi_gyro_E') starts
ROW, COLUMN = 2, "psi_gyro_E"


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def processed_text() -> str:
    """A well-formed Processed file (8 rows, a recording join at row 4), as published:
    an unnamed row-index column first, comma-separated, a line end after the last row."""
    return crafted(8, join_at=4).to_csv()


def lines_of(text: str) -> list[str]:
    return text.splitlines(keepends=True)


def with_value(text: str, value: str, row: int = ROW, field: int = 1) -> str:
    """``text`` with field ``field`` of data row ``row`` replaced by ``value``."""
    lines = lines_of(text)
    fields = lines[row + 1].rstrip("\n").split(",")
    fields[field] = value
    lines[row + 1] = ",".join(fields) + "\n"
    return "".join(lines)


def repeated_line(text: str, row: int) -> str:
    lines = lines_of(text)
    return "".join([*lines[: row + 2], lines[row + 1], *lines[row + 2 :]])


def with_line_end(text: str, row: int, end: str) -> str:
    """``text`` with data row ``row`` ended by ``end`` instead of LF."""
    lines = lines_of(text)
    lines[row + 1] = lines[row + 1].rstrip("\n") + end
    return "".join(lines)


def with_line_before(text: str, row: int, line: str) -> str:
    lines = lines_of(text)
    return "".join([*lines[: row + 1], line, *lines[row + 1 :]])


#: the message of a file whose every line ends with CR alone (it read as "header only")
CR_ONLY = "the lines end with a carriage return alone (CR, as classic Mac OS wrote text)"
#: the message of a comment first line (it read as "one field separated by spaces")
COMMENT = "the first line is a comment ('# exported by LabVIEW 2019')"


def without_index(text: str) -> str:
    return "".join(line.split(",", 1)[1] for line in lines_of(text))


PROCESSED_CASES: list[tuple[str, Callable[[str], str | bytes], int | None, str | None, str]] = [
    ("empty file", lambda t: "", None, None, "empty file"),
    ("only blank lines", lambda t: "\n\n", None, None, "empty file"),
    ("header only", lambda t: lines_of(t)[0], None, None, "header only"),
    ("semicolons", lambda t: t.replace(",", ";"), None, None, "separated by semicolons"),
    ("tabs", lambda t: t.replace(",", "\t"), None, None, "separated by tabs"),
    ("spaces", lambda t: t.replace(",", " "), None, None, "separated by spaces"),
    ("CR line ends", lambda t: t.replace("\n", "\r"), None, None, CR_ONLY),
    (
        "a CR line end among LF ones",
        lambda t: with_line_end(t, ROW, "\r"),
        ROW,
        None,
        "a carriage return alone (CR without LF) on line 4: the file mixes line ends",
    ),
    ("a comment first line", lambda t: "# exported by LabVIEW 2019\n" + t, None, None, COMMENT),
    (
        "a comment line among the rows",
        lambda t: with_line_before(t, ROW, "# the wearer sneezed\n"),
        ROW,
        None,
        "line 4 is a comment ('# the wearer sneezed'): a recording holds its header",
    ),
    (
        "renamed column",
        lambda t: t.replace("Tr_op_effort", "Tr_effort", 1),
        None,
        "Tr_op_effort",
        "missing column(s) ['Tr_op_effort']",
    ),
    (
        "extra column",
        lambda t: "".join(line.rstrip("\n") + ",1\n" for line in lines_of(t)).replace(
            ",1\n", ",extra\n", 1
        ),
        None,
        "extra",
        "unexpected column(s) ['extra']",
    ),
    (
        "missing column",
        lambda t: "".join(line.rsplit(",", 1)[0] + "\n" for line in lines_of(t)),
        None,
        "del_gyro_z_deg_H",
        "missing column(s) ['del_gyro_z_deg_H']",
    ),
    ("text in a number", lambda t: with_value(t, "abc"), ROW, COLUMN, "non-numeric value 'abc'"),
    ("NaN", lambda t: with_value(t, "NaN"), ROW, COLUMN, "non-finite value nan"),
    ("empty cell", lambda t: with_value(t, ""), ROW, COLUMN, "non-finite value nan"),
    ("inf", lambda t: with_value(t, "inf"), ROW, COLUMN, "non-finite value inf"),
    ("1e309 (overflows to inf)", lambda t: with_value(t, "1e309"), ROW, COLUMN, "value inf"),
    ("1e308", lambda t: with_value(t, "1e308"), ROW, COLUMN, "too large to compute with"),
    (
        "-1e200",
        lambda t: with_value(t, "-1e200"),
        ROW,
        COLUMN,
        "value -1e+200 is too large to compute with (magnitude above 1e+150",
    ),
    (
        "non-UTF-8 byte",
        lambda t: with_value(t, "1.5\xb0").encode("latin-1"),
        ROW,
        None,
        "not UTF-8 text: byte 0xb0 on line 4",
    ),
    ("non-UTF-8 header", lambda t: b"\xff" + t.encode(), None, None, "byte 0xff in the header"),
    ("truncated last line", lambda t: t[:-40], 7, None, "the last line has no line end"),
    ("truncated last number", lambda t: t[:-3], 7, None, "the last line has no line end"),
    (
        "a line cut short inside",
        lambda t: t.replace(lines_of(t)[3], ",".join(lines_of(t)[3].split(",")[:14]) + "\n"),
        ROW,
        "Op_op_E_T",  # header: the index, then 16 columns; the 15th field is missing
        "truncated line: 14 fields, the header has 17",
    ),
    (
        "a line with an extra field",
        lambda t: t.replace(lines_of(t)[3], lines_of(t)[3].rstrip("\n") + ",7\n"),
        ROW,
        None,
        "line with extra fields: 18 fields, the header has 17",
    ),
    (
        "duplicated line, no index column",
        lambda t: repeated_line(without_index(t), 5),
        6,
        None,
        "the line repeats row 5 in every column",
    ),
]


@pytest.mark.parametrize(
    ("make", "row", "column", "words"),
    [case[1:] for case in PROCESSED_CASES],
    ids=[case[0] for case in PROCESSED_CASES],
)
def test_a_bad_processed_file_is_one_line_naming_file_row_and_column(
    tmp_path, make, row, column, words
):
    content = make(processed_text())
    path = tmp_path / "participant1" / "Processed_data_H.csv"
    path.parent.mkdir()
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    before = sha256(path)
    with pytest.raises(DataError) as info:
        load_processed(path, participant=1, task="H")
    error = info.value
    assert type(error) is DataError
    assert (error.file, error.row, error.column) == (str(path), row, column)
    assert words in str(error)
    assert "\n" not in str(error)
    result = runner.invoke(app, ["data", "quality", "--json", str(path)])
    assert result.exit_code == 4  # a failed check: the file is unusable
    (finding,) = [f for f in json.loads(result.stdout) if f["check"] == "load_failed"]
    assert (finding["file"], finding["row"], finding["column"]) == (str(path), row, column)
    assert finding["message"] == f"unusable: {error.reason}"
    assert sha256(path) == before


@pytest.mark.parametrize(
    "make",
    [
        lambda t: "\ufeff" + t,  # a UTF-8 byte-order mark (Excel writes one)
        lambda t: t.replace("\n", "\r\n"),  # Windows line ends
        lambda t: t + "\n\n",  # blank lines at the end
        without_index,  # no row-index column
    ],
    ids=["BOM", "CRLF", "trailing blank lines", "no index column"],
)
def test_harmless_variants_load_to_the_same_frame(tmp_path, make):
    good, variant = tmp_path / "good.csv", tmp_path / "variant.csv"
    good.write_text(processed_text(), encoding="utf-8")
    variant.write_text(make(processed_text()), encoding="utf-8", newline="")
    expected = load_processed(good, participant=1, task="H").drop(columns="row")
    loaded = load_processed(variant, participant=1, task="H").drop(columns="row")
    assert loaded.equals(expected)


# ---- Model files (the raw recordings) ----------------------------------------------------


MODEL_CASES: list[tuple[str, Callable[[bytes], bytes], int | None, str | None, str]] = [
    ("non-UTF-8", lambda b: b.replace(b"E,", b"\xe9,", 1), None, None, "not UTF-8 text"),
    ("truncated last number", lambda b: b[:-4], 5, None, "the last line has no line end"),
    ("semicolons", lambda b: b.replace(b",", b";"), None, None, "separated by semicolons"),
    # "missing column(s) [...]" before, naming columns that are in the header
    ("spaces", lambda b: b.replace(b",", b" "), None, None, "separated by spaces"),
    ("CR line ends", lambda b: b.replace(b"\n", b"\r"), None, None, CR_ONLY),
    ("a comment first line", lambda b: b"# exported by LabVIEW 2019\n" + b, None, None, COMMENT),
    (
        "duplicated timestamps (a line twice)",
        lambda b: b + b.splitlines(keepends=True)[-1],
        6,
        "time",
        "time not strictly increasing",
    ),
]


@pytest.mark.parametrize(
    ("make", "row", "column", "words"),
    [case[1:] for case in MODEL_CASES],
    ids=[case[0] for case in MODEL_CASES],
)
def test_a_bad_model_file_is_one_line_and_exit_3_with_nothing_written(
    tmp_path, make, row, column, words
):
    good = write(tmp_path / "good.csv", synthetic_lines(6))
    path = tmp_path / MODEL_NAME
    path.write_bytes(make(good.read_bytes()))
    before = sha256(path)
    with pytest.raises(DataError) as info:
        load_model_file(path)
    error = info.value
    assert (error.file, error.row, error.column) == (str(path), row, column)
    assert words in str(error) and "\n" not in str(error)
    out = tmp_path / "processed.csv"
    result = runner.invoke(app, ["data", "process", str(path), "--out", str(out)])
    assert result.exit_code == 3
    assert result.stderr.count("\n") == 1 and str(error) in " ".join(result.stderr.split())
    assert not out.exists() and sha256(path) == before


def test_a_model_file_with_a_bom_loads_like_one_without(tmp_path):
    good = write(tmp_path / MODEL_NAME, synthetic_lines(6))
    folder = tmp_path / "bom"
    folder.mkdir()
    bom = folder / MODEL_NAME
    bom.write_bytes(b"\xef\xbb\xbf" + good.read_bytes())
    assert load_model_file(bom).frame.equals(load_model_file(good).frame)


def test_a_value_of_1e308_in_a_model_file_names_its_row_and_column(tmp_path):
    lines = synthetic_lines(6)
    lines[3][1] = "1e308"  # the elbow's 'time' column is the first numeric field
    path = write(tmp_path / MODEL_NAME, lines)
    with pytest.raises(DataError) as info:
        load_model_file(path)
    assert (info.value.row, info.value.column) == (3, "time")
    assert "value 1e+308 is too large to compute with" in str(info.value)
