"""A recording's CSV text, checked before any value in it is parsed.

Every recording loader reads its file through ``read_csv_text``, so that a file that
is not what it seems is a ``DataError`` naming the file (and the 0-based data row, the
header not counted, where there is one) instead of a traceback or a quietly wrong
frame:

- no file; an empty file; a header without data rows;
- bytes that are not UTF-8 (a UTF-8 byte-order mark is allowed, and dropped);
- a last line without its line end: the file was cut while it was written, and a number
  cut short still parses (``-0.53417`` read as ``-0.53``). Every published recording
  ends with a line end;
- line ends of a carriage return alone (CR, as classic Mac OS wrote text: the whole
  file read as one header line), and comment lines (``# exported by ...``: the first
  line read as a header of one field separated by spaces), each named as what it is;
- a header of one field that holds ``;`` or a tab: another delimiter than the comma;
- a line with fewer or more fields than the header (a truncated or garbled line).

Blank lines are skipped (pandas skips them too, so row numbers agree).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from exogen.errors import DataError, not_a_file

BOM = "\ufeff"
_OTHER_DELIMITERS = {";": "semicolons", "\t": "tabs", " ": "spaces"}


@dataclass(frozen=True)
class CsvText:
    """A checked CSV file: its text (without a BOM) and its header."""

    text: str
    header: list[str]

    def lines(self) -> list[list[str]]:
        """The fields of every data line (blank lines skipped)."""
        rows = [row for row in csv.reader(io.StringIO(self.text, newline="")) if row]
        return rows[1:]


def read_csv_text(path: Path) -> CsvText:
    """The checked text of ``path`` (see the module docstring for every check)."""
    if not path.is_file():
        raise DataError(not_a_file(path), file=path)
    data = path.read_bytes()
    if not data.strip():
        raise DataError("empty file (no header, no rows)", file=path)
    text = _decoded(data, path)
    check_plain_lines(text, path)
    header = [field.strip() for field in next(csv.reader(io.StringIO(text, newline="")))]
    _check_delimiter(header, path)
    counts = _field_counts(text)
    if len(counts) == 1:
        raise DataError("header only: the file has no data rows", file=path)
    if not data.endswith(b"\n"):
        raise DataError(
            "the last line has no line end: the file was cut while it was written (its last "
            "value may be cut short)",
            file=path,
            row=len(counts) - 2,
        )
    _check_field_counts(header, counts[1:], path)
    return CsvText(text=text, header=header)


def check_plain_lines(text: str, path: Path) -> None:
    """A ``DataError`` at the first line that ends with a carriage return alone, or that
    is a comment: a table of a header and data lines has neither (every loader of a
    user's text calls this, so each reads as what it is, not as a header without rows or
    of one field)."""
    normalized = text.replace("\r\n", "\n")
    if "\r" not in normalized and "#" not in normalized:
        return  # a recording's numbers: nothing to look for line by line
    lines = normalized.split("\n")
    for number, line in enumerate(lines):
        if "\r" in line:
            everywhere = "\n" not in text
            raise DataError(
                "the lines end with a carriage return alone (CR, as classic Mac OS wrote "
                "text), not LF or CRLF: save the file with LF line ends"
                if everywhere
                else f"a carriage return alone (CR without LF) on line {number + 1}: the "
                "file mixes line ends; save it with LF line ends",
                file=path,
                row=None if everywhere else _data_row(lines, number),
            )
        if line.lstrip().startswith("#"):
            what = "the first line" if number == 0 else f"line {number + 1}"
            raise DataError(
                f"{what} is a comment ({line.strip()[:40]!r}): a recording holds its header "
                "(the column names) and data lines only; remove the comment line(s)",
                file=path,
                row=_data_row(lines, number),
            )


def _data_row(lines: list[str], number: int) -> int | None:
    """The 0-based data row of line ``number`` (blank lines skipped, as pandas skips
    them; None for the header)."""
    row = sum(1 for line in lines[:number] if line.strip()) - 1
    return row if row >= 0 else None


def _field_counts(text: str) -> list[int]:
    """The fields of every non-blank line, the header's first. Without a quote character
    the commas tell (four times faster than parsing: a recording is numbers); with one,
    the csv module parses."""
    if '"' not in text:
        return [line.count(",") + 1 for line in text.split("\n") if line.strip("\r")]
    return [len(row) for row in csv.reader(io.StringIO(text, newline="")) if row]


def _decoded(data: bytes, path: Path) -> str:
    try:
        return data.decode("utf-8").removeprefix(BOM)
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n")
        where = "in the header" if line == 0 else f"on line {line + 1}"
        raise DataError(
            f"not UTF-8 text: byte 0x{data[exc.start]:02x} {where} (offset {exc.start}); "
            "save the file as UTF-8",
            file=path,
            row=line - 1 if line else None,
        ) from None


def _check_delimiter(header: list[str], path: Path) -> None:
    if len(header) == 1:
        for delimiter, name in _OTHER_DELIMITERS.items():
            if delimiter in header[0]:
                raise DataError(
                    f"the header is one field separated by {name}: a recording is comma-separated",
                    file=path,
                )


def _check_field_counts(header: list[str], counts: list[int], path: Path) -> None:
    """Every data line has as many fields as the header, or a ``DataError`` names the
    first that does not (and, for a short line, the first missing column)."""
    expected = len(header)
    for row, count in enumerate(counts):
        if count != expected:
            kind = "truncated line" if count < expected else "line with extra fields"
            column = header[count] if count < expected else None
            raise DataError(
                f"{kind}: {count} fields, the header has {expected}",
                file=path,
                column=column,
                row=row,
            )
