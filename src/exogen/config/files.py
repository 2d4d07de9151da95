"""A config file read into plain values: its top-level mapping, and a folder dataset's
relative path made relative to the file's folder.

Every config file (a study's, ``exogen plan``'s, a sensitivity grid's, ``exogen
choose``'s) is read here; its text is parsed by ``exogen.config.text`` and its fields are
validated by the config that embeds them.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from exogen.config.text import parse_config_text
from exogen.errors import ConfigError, not_a_file


def dataset_path_from(raw: Mapping[str, Any], config_file: Path) -> dict[str, Any]:
    """``raw`` with a relative ``dataset.params.path`` (a folder dataset) made relative to
    the config file's folder, not to where the command runs (docs/datasets.md)."""
    dataset = raw.get("dataset")
    params = dataset.get("params") if isinstance(dataset, Mapping) else None
    path = params.get("path") if isinstance(params, Mapping) else None
    if not isinstance(path, str) or Path(path).expanduser().is_absolute():
        return dict(raw)
    assert isinstance(dataset, Mapping) and isinstance(params, Mapping)  # path came from them
    resolved = os.path.abspath(config_file.absolute().parent / path)
    return {**raw, "dataset": {**dataset, "params": {**params, "path": resolved}}}


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The top-level mapping of a YAML or TOML file (empty for an empty file); also read
    by configs that embed a study config (the sensitivity grid)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"config file {path}: {not_a_file(path)}")
    raw = parse_config_text(path)
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise ConfigError(f"config file {path}: the top level must be a mapping of fields")
    return dict(raw)
