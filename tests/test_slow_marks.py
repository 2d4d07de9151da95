"""The slow mark is where ``tests.slow`` says: every name there is a test of its file (a
renamed or removed test would otherwise drop out of the list and join the fast run
unseen), and the collected tests of those names carry the mark."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.slow import SLOW_MODULES, SLOW_TESTS, is_slow

TESTS = Path(__file__).resolve().parent


def defined_tests(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {
        node.name
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.name.startswith("test_")
    }


@pytest.mark.parametrize("relative", sorted(SLOW_TESTS))
def test_every_slow_name_is_a_test_of_its_file(relative):
    path = TESTS / relative
    assert path.is_file(), relative
    missing = set(SLOW_TESTS[relative]) - defined_tests(path)
    assert not missing, f"{relative}: no test named {sorted(missing)}"


def test_every_slow_module_exists_and_is_not_also_listed_test_by_test():
    for relative in SLOW_MODULES:
        assert (TESTS / relative).is_file(), relative
    assert not set(SLOW_MODULES) & set(SLOW_TESTS)


def test_the_collected_tests_carry_the_mark_exactly_when_slow(request):
    items = [item for item in request.session.items if item.path.is_relative_to(TESTS)]
    for item in items:
        slow = is_slow(item.path.relative_to(TESTS).as_posix(), item.originalname)
        assert (item.get_closest_marker("slow") is not None) == slow, item.nodeid
    assert is_slow("report/test_report_build.py", "any_test")
    assert not is_slow("test_slow_marks.py", request.node.originalname)
