"""A config file's text parsed into plain values, with every way it can be malformed
worded as one line.

PyYAML's own errors span several lines and name ``<unicode string>`` rather than the
file; it also lets a key given twice silently take the last value (``seed: 1`` ... ``seed:
2`` runs seed 2). Here a file that is not UTF-8 (a byte-order mark is allowed), a syntax
error and a repeated key are each a ``ConfigError`` naming the file and the line.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError

from exogen.errors import ConfigError


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping holding one key twice."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise ConstructorError(
                    None, None, f"key {key!r} is given twice", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def parse_config_text(path: Path) -> Any:
    """The value a YAML (``.yaml``/``.yml``) or TOML (``.toml``) file holds."""
    if path.suffix not in (".yaml", ".yml", ".toml"):
        raise ConfigError(f"config file {path}: unknown format; valid: .yaml, .yml, .toml")
    data = path.read_bytes()
    try:
        text = data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigError(
            f"config file {path} is not UTF-8 text (byte 0x{data[exc.start]:02x} on line "
            f"{line}); save it as UTF-8"
        ) from None
    try:
        if path.suffix == ".toml":
            value = tomllib.loads(text)
        else:
            value = yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {path} is not well-formed: {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not well-formed: {_yaml_problem(exc)}") from None
    except RecursionError:  # the parsers recurse once per level (a few hundred of them)
        raise ConfigError(
            f"config file {path}: structures nested too deeply to read (lists or mappings "
            f"within one another beyond Python's recursion limit); a config nests at most "
            f"{MAX_DEPTH} levels"
        ) from None
    check_depth(value, f"config file {path}")
    return value


#: the deepest a config's values nest: ``dataset.params.columns.<name>.unit`` is 5, a
#: tuning grid's candidate list 4
MAX_DEPTH = 12
#: the most values (lists, mappings and what they hold) a config may have
MAX_VALUES = 100_000


def check_depth(value: Any, source: str) -> None:
    """A ``ConfigError`` naming the first field nested beyond ``MAX_DEPTH`` levels: no
    config field is, and every layer that reads one (pydantic, the unit keys' canonical
    JSON) would recurse into it, some until Python's recursion limit. So is a config of
    more than ``MAX_VALUES`` values: YAML's aliases (``*a``) repeat a structure without
    copying it, and eight levels of ten aliases each are 10^8 values that every reader
    walks one by one (two minutes and still going, before this check)."""
    stack: list[tuple[Any, tuple[str, ...]]] = [(value, ())]
    seen = 0
    while stack:
        item, where = stack.pop()
        seen += 1
        if seen > MAX_VALUES:
            raise ConfigError(
                f"{source}: more than {MAX_VALUES:,} values (near field "
                f"{'.'.join(where[:4])!r}); no config holds that many (YAML aliases "
                "repeating one another?)"
            )
        if len(where) > MAX_DEPTH:
            shown = ".".join(where[: MAX_DEPTH + 1])
            raise ConfigError(
                f"{source}: field {shown!r}...: nested more than {MAX_DEPTH} levels deep; no "
                "config field nests that deep (a structure pasted into a value?)"
            )
        if isinstance(item, dict):
            stack += [(v, (*where, str(k))) for k, v in item.items()]
        elif isinstance(item, list | tuple):
            stack += [(v, (*where, str(i))) for i, v in enumerate(item)]


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """What PyYAML found wrong and where, in one line."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or " ".join(str(exc).split())
    if mark is None:
        return problem
    return f"{problem} (line {mark.line + 1}, column {mark.column + 1})"
