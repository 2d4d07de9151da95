"""The bytes of a user's CSV file -> a table of its own columns, or a ``DataError``
naming the file, the row and the column.

A UTF-8 byte-order mark is accepted; any other byte that is not UTF-8 is an error naming
where it is. The delimiter is the description's (default ``,``); a header that reads as
one column but splits on another delimiter is an error that says which one to set.
"""

from __future__ import annotations

import codecs
import csv
import io
import re
from pathlib import Path

import pandas as pd

from exogen.data.csv_text import check_plain_lines
from exogen.data.folder.description import DESCRIPTION_FILE, Delimiter
from exogen.errors import DataError

#: the unnamed row-index column the published files (and ``DataFrame.to_csv``) start with
_INDEX_COLUMN = re.compile(r"(Unnamed: 0.*|)")
_PARSER_LINE = re.compile(r"line (\d+)")
_CANDIDATES = ",;\t| "
_NAMES = {",": "','", ";": "';'", "\t": "a tab", "|": "'|'", " ": "spaces"}
_SETTINGS = {",": '","', ";": '";"', "\t": '"\\t"', "|": '"|"', " ": "whitespace"}


def read_table(path: Path, data: bytes, delimiter: Delimiter) -> pd.DataFrame:
    """The file's rows under its own header, the row-index column (if any) dropped."""
    text = _decoded(path, data, delimiter)
    check_plain_lines(text, path)
    header = text.split("\n", 1)[0].rstrip("\r")
    if not header.strip():
        raise DataError("empty file (no header, no rows)", file=path)
    _check_delimiter(path, header, delimiter)
    # whitespace: the C parser's own mode; one character: the C parser, types per column
    options = {"sep": r"\s+"} if delimiter == "whitespace" else {"sep": delimiter}
    try:
        raw = pd.read_csv(io.StringIO(text), low_memory=False, **options)
    except pd.errors.EmptyDataError:
        raise DataError("empty file (no header, no rows)", file=path) from None
    except pd.errors.ParserError as exc:
        line = _PARSER_LINE.search(str(exc))
        row = int(line[1]) - 2 if line else None
        raise DataError(f"not a well-formed table: {exc}", file=path, row=row) from None
    index = [c for c in raw.columns[:1] if _INDEX_COLUMN.fullmatch(str(c))]
    raw = raw.drop(columns=index)
    if raw.empty:
        raise DataError("header only: the file has no data rows", file=path)
    return raw


def _decoded(path: Path, data: bytes, delimiter: Delimiter) -> str:
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        line = data.count(b"\n", 0, exc.start)
        raise DataError(
            f"byte {data[exc.start]:#04x} is not UTF-8 (save the file as UTF-8)",
            file=path,
            row=None if line == 0 else line - 1,
            column=_column_at(data, line_start, exc.start, delimiter) if line else None,
        ) from None


def _column_at(data: bytes, line_start: int, position: int, delimiter: Delimiter) -> str | None:
    """The header's name for the field of ``position`` (None with whitespace, where a
    field's number cannot be told from bytes that are not text)."""
    if delimiter == "whitespace":
        return None
    field = data.count(delimiter.encode(), line_start, position)
    header = data.split(b"\n", 1)[0].decode("utf-8", errors="replace").rstrip("\r")
    names = header.split(delimiter)
    return names[field] if field < len(names) else None


def _check_delimiter(path: Path, header: str, delimiter: Delimiter) -> None:
    """A header of one column that another delimiter would split: say which to set."""
    fields = header.split() if delimiter == "whitespace" else header.split(delimiter)
    if len(fields) > 1:
        return
    try:
        found = csv.Sniffer().sniff(header, delimiters=_CANDIDATES).delimiter
    except csv.Error:
        return
    if len(header.split(found)) > 1:
        raise DataError(
            f"every column is missing: the header reads as one column {header[:60]!r}; the "
            f"file looks separated by {_NAMES[found]}, not {_NAMES.get(delimiter, delimiter)}: "
            f"set `delimiter: {_SETTINGS[found]}` in {DESCRIPTION_FILE}",
            file=path,
        )
