"""The suite's shape: shared pieces come from the ``helpers`` package or conftest fixtures,
never from another test module; the import check can fail; ``helpers`` is tests/helpers."""
from __future__ import annotations

from pathlib import Path

import pytest

import helpers
from helpers.suite_shape import imports_of_test_modules, is_test_module_name, suite_files

TESTS = Path(__file__).resolve().parent


def test_no_test_module_imports_another_test_module():
    files = {p.name for p in suite_files(TESTS)}
    assert "test_soak.py" in files and "conftest.py" in files and "bags.py" in files
    assert imports_of_test_modules(TESTS) == []


@pytest.mark.parametrize("source, name", [
    ("from test_faults import Loop\n", "test_faults"),
    ("import test_bag_files as tb\n", "test_bag_files"),
    ("from tests.test_convergence import container_under_spreader\n", "tests.test_convergence"),
    ("from tests import test_convergence\n", "tests"),
    ("from conftest import spin_until\n", "conftest"),
    ("def f():\n    from test_convergence import manoeuvre\n", "test_convergence"),
    ("import importlib\nm = importlib.import_module('test_plot')\n", "test_plot"),
    ("m = __import__('test_plot')\n", "test_plot"),
])
def test_the_check_catches_a_test_module_import_in_a_scratch_suite(tmp_path, source, name):
    (tmp_path / "test_a.py").write_text("def test_a():\n    pass\n")
    (tmp_path / "test_b.py").write_text(source)
    assert any("test_b.py:" in f and f"imports {name}" in f for f in imports_of_test_modules(tmp_path))


def test_the_check_catches_a_helper_that_imports_a_test_module(tmp_path):
    (tmp_path / "helpers").mkdir()
    (tmp_path / "helpers" / "loops.py").write_text("from test_faults import Loop\n")
    assert imports_of_test_modules(tmp_path) == ["helpers/loops.py:1: imports test_faults"]


def test_helper_and_library_imports_pass_the_check(tmp_path):
    (tmp_path / "test_b.py").write_text(
        "import unittest\nimport pytest\nfrom helpers.bags import record\nfrom helpers import physics\n"
        "from msgs_py import topics\nfrom hypothesis import strategies as st\n")
    assert imports_of_test_modules(tmp_path) == []
    assert not is_test_module_name("helpers.fault_loop") and is_test_module_name("tests.helpers")


def test_helpers_is_the_package_in_tests():
    """pyproject's pythonpath = ["tests"]: the same package from make test, make test-fast,
    pytest tests/test_x.py and a fresh clone, whatever the import mode."""
    assert Path(helpers.__file__).resolve().parent == TESTS / "helpers"


class _Item:
    """The two things helpers.schedule reads of a collected test: its node id and its markers
    (``slow``, ``xdist_group``)."""

    def __init__(self, nodeid: str, slow: bool = False, group: str | None = None):
        self.nodeid, self._slow, self._group = nodeid, slow, group

    def get_closest_marker(self, name: str):
        if name == "xdist_group":
            return None if self._group is None else pytest.mark.xdist_group(self._group).mark
        return object() if name == "slow" and self._slow else None


def test_the_workers_get_the_heaviest_files_first_each_file_whole_and_in_order(monkeypatch):
    """make test's order: a measured file by its figure, another by its slow tests, ties in the
    collection order; each file's tests stay together and in their order (a module's shared
    fixture, a document's blocks that read what the blocks before them wrote)."""
    from helpers import schedule
    monkeypatch.setattr(schedule, "MEASURED_S", {"tests/test_long.py": 300.0})
    items = [_Item("tests/test_a.py::test_1"), _Item("tests/test_long.py::test_1"),
             _Item("tests/test_a.py::test_2"), _Item("README.md::line:3,column:1", slow=True),
             _Item("tests/test_b.py::test_1"), _Item("README.md::line:9,column:1"),
             _Item("tests/test_long.py::test_2[x]")]
    got = [i.nodeid for i in schedule.heaviest_files_first(items)]
    assert got == ["tests/test_long.py::test_1", "tests/test_long.py::test_2[x]",
                   "README.md::line:3,column:1", "README.md::line:9,column:1",
                   "tests/test_a.py::test_1", "tests/test_a.py::test_2", "tests/test_b.py::test_1"]
    assert sorted(got) == sorted(i.nodeid for i in items)          # every test, once


def test_tests_of_several_files_that_share_a_run_go_to_the_workers_as_one_group(monkeypatch):
    """A named ``xdist_group`` (tests of two files sharing one expensive run) is one unit, weighed
    by its figure; the rest of each file stays in the file's own group."""
    from helpers import schedule
    monkeypatch.setattr(schedule, "MEASURED_S", {"run": 300.0, "tests/test_b.py": 100.0})
    items = [_Item("tests/test_a.py::test_1"), _Item("tests/test_a.py::test_2[run]", group="run"),
             _Item("tests/test_b.py::test_1"), _Item("tests/test_c.py::test_1", group="run"),
             _Item("tests/test_c.py::test_2")]
    got = [i.nodeid for i in schedule.heaviest_files_first(items)]
    assert got == ["tests/test_a.py::test_2[run]", "tests/test_c.py::test_1", "tests/test_b.py::test_1",
                   "tests/test_a.py::test_1", "tests/test_c.py::test_2"]
    assert [schedule.group_of(i) for i in items] == ["tests/test_a.py", "run", "tests/test_b.py", "run",
                                                     "tests/test_c.py"]
