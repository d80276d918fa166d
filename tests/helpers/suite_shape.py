"""The shape rule of the suite: no module under tests/ imports a test module or conftest.

Shared pieces live in the ``helpers`` package or in ``conftest.py`` fixtures.  A test module
(``test_*.py`` / ``*_test.py``) or ``conftest`` imported by name, also as ``tests.test_x``,
through ``importlib.import_module``/``__import__``/``pytest.importorskip`` with a literal
name, or from inside a function, is reported.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

_TEST_MODULE = re.compile(r"^(test_\w*|\w*_test|conftest)$")
_DYNAMIC = {"import_module", "__import__", "importorskip"}


def is_test_module_name(dotted: str) -> bool:
    """``test_faults``, ``tests.test_faults``, ``conftest``, ``tests.conftest``, ``tests``: yes;
    ``helpers.bags``, ``unittest``, ``pytest``: no."""
    parts = dotted.split(".")
    return parts[0] == "tests" or any(_TEST_MODULE.match(p) for p in parts)


def _imports(tree: ast.AST):
    """(line, candidate module names) of every import statement or literal dynamic import."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, [alias.name]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level == 0:
                # `from tests import test_x`: the imported names may be modules too
                yield node.lineno, [base, *(f"{base}.{a.name}" for a in node.names)]
            else:
                yield node.lineno, [f"{base}.{a.name}".lstrip(".") for a in node.names]
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            arg = node.args[0]
            if name in _DYNAMIC and isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                yield node.lineno, [arg.value]


def suite_files(directory: Path) -> list[Path]:
    """The Python files of a test directory: its own ``*.py`` and its ``helpers`` package."""
    directory = Path(directory)
    return sorted([*directory.glob("*.py"), *(directory / "helpers").rglob("*.py")])


def imports_of_test_modules(directory: Path) -> list[str]:
    """``path:line: imports NAME`` for every import of a test module or conftest by a file of
    :func:`suite_files`; empty when the suite has the right shape."""
    found = []
    for path in suite_files(directory):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for line, names in sorted(_imports(tree)):
            name = next((n for n in names if is_test_module_name(n)), None)
            if name is not None:
                found.append(f"{path.relative_to(directory)}:{line}: imports {name}")
    return found
