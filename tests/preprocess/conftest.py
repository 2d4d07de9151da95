"""Cached readers of the real Model and Processed files (each parsed once per session)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pandas as pd
import pytest

from exogen.data.model_files import ModelRecording, load_model_file
from exogen.data.processed import read_processed_csv
from tests.preprocess.published_slices import SLICES


@cache
def _recording(path: Path) -> ModelRecording:
    return load_model_file(path)


@cache
def _published(path: Path) -> pd.DataFrame:
    return read_processed_csv(path)


@pytest.fixture(scope="session")
def recording_of(pearl_root: Path):
    """``recording_of(relative)``: the loaded Model file (cached)."""
    return lambda relative: _recording(pearl_root / relative)


@pytest.fixture(scope="session")
def published_slice(pearl_root: Path):
    """``published_slice(model_relative)``: its rows of the published Processed file."""

    def slice_of(relative: str) -> pd.DataFrame:
        processed, start, rows = SLICES[relative]
        frame = _published(pearl_root / processed)
        return frame.iloc[start : start + rows].reset_index(drop=True)

    return slice_of


@pytest.fixture(scope="session")
def published_file(pearl_root: Path):
    """``published_file(relative)``: a whole published Processed file (cached)."""
    return lambda relative: _published(pearl_root / relative)
