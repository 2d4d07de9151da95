"""Parquet files: every table exogen writes or reads as Parquet goes through here.

The engine is fastparquet (with cramjam for the codecs, about 16 MB installed), not
pyarrow (170 MB), which exogen needed for nothing else. One module names it, so that a
table reads the same whatever else is installed: pandas' own ``read_parquet`` picks
pyarrow when it is there, and pyarrow reads a fastparquet file's categoricals as plain
strings. fastparquet reads the files pyarrow wrote (a ``runs/`` folder from before),
categoricals, their order and the key-value metadata included.

Two things are made to match what pandas gives elsewhere. Columns are compressed with
snappy, as ``DataFrame.to_parquet`` does by default (fastparquet's own default is none).
Text columns read as pandas' default string dtype (``str``), as a table built in memory
holds them, where fastparquet without pyarrow gives plain objects.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import fastparquet
import pandas as pd
from fastparquet.parquet_thrift import ConvertedType

from exogen.errors import DataError

#: the codec of every column, as pandas' ``to_parquet`` writes by default
COMPRESSION = "SNAPPY"


def write_parquet(
    frame: pd.DataFrame, path: str | Path, metadata: Mapping[str, str] | None = None
) -> None:
    """Write ``frame`` without its index; ``metadata`` goes into the file's key-value
    metadata (beside the ``pandas`` key that records the dtypes, categoricals' order too)."""
    fastparquet.write(
        str(path),
        frame,
        compression=COMPRESSION,
        write_index=False,
        custom_metadata=dict(metadata or {}),
    )


def read_parquet(path: str | Path, columns: Sequence[str] | None = None) -> pd.DataFrame:
    """The table in ``path`` (only ``columns`` if given), categoricals as written and text
    as ``str``. A file that is not Parquet (truncated, damaged, another format) is a
    ``DataError`` naming it."""
    with _readable(path):
        file = fastparquet.ParquetFile(str(path))
        table = file.to_pandas(columns=None if columns is None else list(columns))
    text = {c: "str" for c in table.columns if table[c].dtype == object and _is_text(file, c)}
    return table.astype(text) if text else table


def _is_text(file: fastparquet.ParquetFile, column: str) -> bool:
    """Whether the file stores ``column`` as UTF-8 text (what pyarrow reads as ``str``)."""
    return bool(file.schema.schema_element(column).converted_type == ConvertedType.UTF8)


def parquet_metadata(path: str | Path) -> dict[str, str]:
    """The file's key-value metadata (empty when it has none)."""
    with _readable(path):
        return dict(fastparquet.ParquetFile(str(path)).key_value_metadata)


@contextmanager
def _readable(path: str | Path) -> Iterator[None]:
    """Whatever fastparquet raises on a file it cannot read (an ``OSError`` of a file cut
    short, a thrift error of damaged metadata, a ``KeyError`` of a column not there) as
    one ``DataError`` naming the file."""
    try:
        yield
    except MemoryError:
        raise
    except Exception as exc:  # fastparquet's errors have no common base
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise DataError(
            f"not a readable Parquet file ({type(exc).__name__}: {reason}); the file is "
            "damaged, cut short or not a table exogen wrote",
            file=path,
        ) from None
