"""The closest valid names for a misspelled value or option, added to its error line:
``unknown algorithm 'knnn'; valid: lwpr, knn, ...; did you mean 'knn'?``.

The errors name what was given and what is valid in a few fixed forms (exogen's own
``...'given'...; valid: a, b, c``, pydantic's ``Input should be 'a' or 'b' (got 'given')``,
click's ``'given' is not one of 'a', 'b'``), which may reach the command line wrapped in
a config error; the suggestion is read from the line as it will be printed, so that
every error of every command gets it alike.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from difflib import SequenceMatcher

#: how alike a name must be to be suggested (difflib's ratio, as ``get_close_matches``)
CUTOFF = 0.6
#: the names suggested besides the closest: those at most this much less alike
MARGIN = 0.1

_OURS = re.compile(r"'(?P<given>[^']*)'[^']*; valid: (?P<valid>[^;()]+)")
_PYDANTIC = re.compile(r"Input should be (?P<valid>'[^()]+?) \(got '(?P<given>[^']*)'\)")
_CLICK = re.compile(r"'(?P<given>[^']*)' is not one of (?P<valid>'[^.]+')")


def closest(given: str, valid: Iterable[str]) -> list[str]:
    """The valid names most like ``given``, most alike first: the closest, and those
    within ``MARGIN`` of it, all at least ``CUTOFF`` alike (none if ``given`` is valid)."""
    names = list(dict.fromkeys(valid))
    if given in names:
        return []
    scored = sorted(
        ((SequenceMatcher(None, given, name).ratio(), k, name) for k, name in enumerate(names)),
        key=lambda item: (-item[0], item[1]),
    )
    if not scored or scored[0][0] < CUTOFF:
        return []
    best = scored[0][0]
    return [name for ratio, _, name in scored if ratio >= max(CUTOFF, best - MARGIN)]


def _given_and_valid(message: str) -> tuple[str, list[str]] | None:
    """What was given and the valid names, as an error line states them."""
    for form in (_PYDANTIC, _CLICK):
        match = form.search(message)
        if match:
            return match["given"], re.findall(r"'([^']*)'", match["valid"])
    match = _OURS.search(message)
    if match:
        names = [name.strip(" []") for name in match["valid"].split(",")]
        return match["given"], [name for name in names if name]
    return None


def with_suggestion(message: str) -> str:
    """``message`` with ``; did you mean 'knn'?`` when it names a value that is not one of
    the valid names it lists and some are close; otherwise unchanged."""
    found = _given_and_valid(message)
    if found is None:
        return message
    names = closest(*found)
    if not names:
        return message
    return f"{message.rstrip('.')}; did you mean {' or '.join(repr(n) for n in names)}?"


def option_suggestion(option: str, possible: Iterable[str]) -> str:
    """``No such option: --outt; did you mean --out?`` (the closest options first)."""
    names = closest(option, possible)
    shown = f"; did you mean {' or '.join(names)}?" if names else ""
    return f"No such option: {option}{shown}"
