"""What identifies a frame exactly: the sha256 of its content, so that what is computed
from a frame (a loaded frame's data-quality findings, a results table's analyses) can be
kept for an equal one.

Two frames have the same digest when they have the same columns, in the same order, of
the same dtypes and values, the same index and the same ``source`` (the file a loader
records in ``attrs``, which findings name). A value changed anywhere, a column renamed or
retyped, another source: another digest.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd

#: the numpy kinds whose bytes are their values (bool, integers, floats, complex, times)
_NUMERIC_KINDS = frozenset("biufcmM")


def frame_digest(frame: pd.DataFrame) -> str:
    """The sha256 of ``frame``'s source, index and columns (names, dtypes and values)."""
    digest = hashlib.sha256(repr(frame.attrs.get("source")).encode("utf-8"))
    _add_values(digest, "index", frame.index)
    for name, column in frame.items():
        _add_values(digest, name, column)
    return digest.hexdigest()


def _add_values(digest: hashlib._Hash, name: object, values: pd.Series | pd.Index) -> None:
    """The name, dtype and values of one column (or the index): numbers as their bytes,
    a categorical as its categories and codes, text as where it is missing, the length
    of each text and their concatenation (which together give back every text), anything
    else as the ``repr`` of its values (mixed objects: rare, so their cost does not
    count)."""
    digest.update(repr((name, str(values.dtype), len(values))).encode("utf-8"))
    if isinstance(values.dtype, pd.CategoricalDtype):
        digest.update(repr(values.dtype.categories.tolist()).encode("utf-8"))
        digest.update(np.asarray(values.array.codes).tobytes())
        return
    if isinstance(values.dtype, pd.StringDtype):
        missing = np.asarray(values.isna())
        texts = values.to_numpy(dtype=object)[~missing]
        digest.update(missing.tobytes())
        digest.update(np.fromiter(map(len, texts), dtype=np.int64, count=len(texts)).tobytes())
        digest.update("".join(texts).encode("utf-8", "surrogatepass"))
        return
    array = values.to_numpy()
    if array.dtype.kind in _NUMERIC_KINDS:
        digest.update(np.ascontiguousarray(array).tobytes())
    else:
        digest.update(repr(array.tolist()).encode("utf-8"))
