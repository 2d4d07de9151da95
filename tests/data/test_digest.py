"""A frame's content digest: equal for an equal frame, another for any change that could
change what is computed from it (a value, a column's name or dtype, the source)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.data.digest import frame_digest


def frame() -> pd.DataFrame:
    table = pd.DataFrame(
        {
            "participant": np.full(4, 2, dtype=np.int64),
            "task": pd.Categorical(["H"] * 4),
            "angle": [0.0, 0.5, 1.5, 3.0],
            "note": ["a", "b", "c", "d"],
        }
    )
    table.attrs["source"] = "participant2/Processed_data_H.csv"
    return table


def renamed(table: pd.DataFrame) -> None:
    table.columns = ["participant", "task", "angle_E", "note"]


def retyped(table: pd.DataFrame) -> None:
    table["participant"] = table["participant"].astype(np.float64)  # the same numbers


def nudged(table: pd.DataFrame) -> None:
    table.loc[2, "angle"] = np.nextafter(1.5, 2.0)  # one bit of one value


def recategorized(table: pd.DataFrame) -> None:
    table["task"] = pd.Categorical(["V"] * 4)  # the same codes, another category


def relabelled(table: pd.DataFrame) -> None:
    table.loc[0, "note"] = "z"


def moved(table: pd.DataFrame) -> None:
    table.attrs["source"] = "participant3/Processed_data_H.csv"


def reordered(table: pd.DataFrame) -> None:
    table.index = [3, 2, 1, 0]


def test_an_equal_frame_has_the_same_digest():
    assert frame_digest(frame()) == frame_digest(frame().copy())
    assert len(frame_digest(frame())) == 64  # a sha256


@pytest.mark.parametrize(
    "change", [renamed, retyped, nudged, recategorized, relabelled, moved, reordered]
)
def test_any_change_gives_another_digest(change):
    table = frame()
    change(table)
    assert frame_digest(table) != frame_digest(frame())


def texts(values: list) -> pd.DataFrame:
    return pd.DataFrame({"metric": pd.array(values, dtype="str")})


@pytest.mark.parametrize(
    ("one", "other"),
    [
        (["ab", "c"], ["a", "bc"]),  # the same letters, cut elsewhere
        (["a", None], ["a", "nan"]),  # missing is not the text "nan"
        (["a", ""], ["a", None]),  # nor the empty text
        (["r2", "mae"], ["r2", "mae "]),
    ],
)
def test_texts_that_differ_have_other_digests(one, other):
    assert frame_digest(texts(one)) != frame_digest(texts(other))
    assert frame_digest(texts(one)) == frame_digest(texts(list(one)))
