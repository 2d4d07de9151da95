"""How every command's help reads: a flag shows no value, a positional argument reads in
capitals in the usage line (``exogen predict [OPTIONS] MODEL INPUT``), and each paragraph
of a help text is one line of prose that the help wraps to the terminal, so that the list
of commands never breaks a sentence where the docstring's source line ended.

The words a valued option shows (``PATH``, ``NAME,...``, ``N``, ``paper|full|forecast``)
are each option's ``metavar``, given where the option is declared; what is set here is
what typer would otherwise show as a Python type (``<bool>`` on every flag, ``<path>`` on
every argument) or in braces (``{model}``).
"""

from __future__ import annotations

import re
from typing import Any

from typer.core import TyperCommand, TyperGroup


def unwrapped(text: str | None) -> str | None:
    """``text`` with the line breaks inside each paragraph turned into spaces (paragraphs,
    separated by a blank line, stay apart)."""
    if text is None:
        return None
    paragraphs = re.split(r"\n\s*\n", text.strip())
    return "\n\n".join(" ".join(part.split()) for part in paragraphs)


def _readable(parameter: Any) -> None:
    """A flag (``--json``, ``--help``, a counted ``-v``) takes no value, so it shows none;
    an argument is named in capitals (``MODEL``, ``FILES...``), which say what it is, so
    it shows no type beside them."""
    if parameter.param_type_name == "argument":
        if parameter.metavar is None:
            many = "..." if parameter.nargs != 1 else ""
            parameter.metavar = f"{(parameter.name or '').upper()}{many}"
        # typer 0.2x draws an argument's type from its annotation alone (``<path>``)
        parameter.display_type_rich = lambda ctx: None
    elif (getattr(parameter, "is_flag", False) or getattr(parameter, "count", False)) and (
        parameter.metavar is None
    ):
        parameter.metavar = ""


def argument_usage(parameter: Any) -> str:
    """An argument as a usage line shows it: ``MODEL``, ``[FILES]...``."""
    name = (parameter.metavar or parameter.name or "").upper().removesuffix("...")
    if not parameter.required:
        name = f"[{name}]"
    return f"{name}..." if parameter.nargs != 1 else name


class _Readable:
    """What a command and a group share: the help unwrapped, and every parameter shown as
    ``_readable`` says (those typer adds after building the command, such as
    ``--install-completion``, and the ``--help`` flag, which click builds on first use)."""

    help: str | None
    short_help: str | None

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.help = unwrapped(self.help)
        self.short_help = unwrapped(self.short_help)

    def get_params(self, ctx: Any) -> list[Any]:
        parameters: list[Any] = super().get_params(ctx)  # type: ignore[misc]
        for parameter in parameters:
            _readable(parameter)
        return parameters


class ReadableCommand(_Readable, TyperCommand):
    """Every ``exogen`` command (``cls=ReadableCommand``)."""

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for parameter in self.get_params(ctx):
            if parameter.param_type_name == "argument":
                pieces.append(argument_usage(parameter))
            else:
                pieces.extend(parameter.get_usage_pieces(ctx))
        return pieces


class ReadableGroup(_Readable, TyperGroup):
    """Every ``exogen`` group of commands (``data``, ``models``; the root's class builds
    on it)."""
