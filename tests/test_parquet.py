"""Parquet files as exogen writes and reads them (``exogen.parquet``), and a results file
written by exogen before it left pyarrow, which must read as it did.

``fixtures/pyarrow_study`` holds ``results.parquet`` and the same run's ``results.csv``
(gzipped with ``gzip -9 -n``), written by exogen 0.1.0 (commit c4daa56) with pyarrow
26.0.1: ``exogen study -c study.yaml -o out -j 1 -q -t LR,H -a ridge -a knn`` with a
``study.yaml`` of ``dataset: {name: synthetic, params: {participants: 1, tasks: [H, LR],
blocks: 12, block_rows: 120}}`` and ``csv: true``.
"""

from __future__ import annotations

from pathlib import Path

import fastparquet
import numpy as np
import pandas as pd
from fastparquet.parquet_thrift import CompressionCodec

from exogen.parquet import parquet_metadata, read_parquet, write_parquet
from exogen.results import read_results, results_metadata

PYARROW_STUDY = Path(__file__).parent / "fixtures" / "pyarrow_study"


def test_an_ordered_categorical_round_trips_with_its_order(tmp_path):
    order = ["LR", "H", "V"]  # not sorted, and V unused
    frame = pd.DataFrame(
        {
            "task": pd.Categorical(["H", "LR", "H"], categories=order, ordered=True),
            "kind": pd.Categorical(["b", "a", "b"], categories=["b", "a"]),
        }
    )
    write_parquet(frame, tmp_path / "t.parquet")
    back = read_parquet(tmp_path / "t.parquet")
    assert back["task"].dtype == pd.CategoricalDtype(order, ordered=True)
    assert back["kind"].dtype == pd.CategoricalDtype(["b", "a"], ordered=False)
    assert back["task"].tolist() == ["H", "LR", "H"] and back["kind"].tolist() == ["b", "a", "b"]
    assert back["task"].min() == "LR"  # compared in the written order, not alphabetically


def test_a_table_reads_back_as_it_was_built_in_memory(tmp_path):
    frame = pd.DataFrame(
        {
            "name": ["a", None, "c"],
            "count": np.array([1, 2, 3], dtype="int64"),
            "value": [0.5, np.nan, -1.25],
            "chosen": [True, False, True],
        }
    )
    frame.index = [7, 8, 9]  # not written
    write_parquet(frame, tmp_path / "t.parquet")
    back = read_parquet(tmp_path / "t.parquet")
    pd.testing.assert_frame_equal(back, frame.reset_index(drop=True), check_exact=True)
    assert back["name"].dtype == pd.Series(["a"]).dtype  # pandas' default string dtype
    assert list(read_parquet(tmp_path / "t.parquet", columns=["value"]).columns) == ["value"]


def test_the_metadata_is_kept_and_columns_are_compressed(tmp_path):
    frame = pd.DataFrame({"name": ["a"] * 100})
    write_parquet(frame, tmp_path / "t.parquet", {"exogen.version": "9.9", "note": "é"})
    stored = parquet_metadata(tmp_path / "t.parquet")
    assert stored["exogen.version"] == "9.9" and stored["note"] == "é"
    column = fastparquet.ParquetFile(str(tmp_path / "t.parquet")).row_groups[0].columns[0]
    assert column.meta_data.codec == CompressionCodec.SNAPPY  # as pandas' to_parquet writes


def test_a_results_file_pyarrow_wrote_reads_as_it_did():
    parquet = PYARROW_STUDY / "results.parquet"
    pd.testing.assert_frame_equal(
        read_results(parquet), read_results(PYARROW_STUDY / "results.csv.gz")
    )
    assert results_metadata(parquet) == {
        "config_sha256": "c4a1294cedb0394d9b9851412e24eccd8a8d0f94b3fe7b2b80a14e5218171a6b",
        "exogen_version": "0.1.0",
        "tasks": ["LR", "H"],
        "algorithms": ["ridge", "knn"],
    }
    raw = read_parquet(parquet)
    for column in ("home_task", "test_task"):
        assert raw[column].dtype == pd.CategoricalDtype(["LR", "H"], ordered=True)
    assert raw["algorithm"].dtype == pd.CategoricalDtype(["ridge", "knn"], ordered=True)
    assert raw["metric"].dtype == pd.Series(["r2"]).dtype
