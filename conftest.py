"""The README's and the docs' code blocks run as tests (sybil).

Every ```sh / ```bash block of README.md and docs/*.md is a test: each command in it (a line,
with ``\\`` continuations joined; ``#`` starts a comment) runs from the repository root with the
running interpreter's bin directory first on PATH (the venv's ``loading_run``, ``python``, ...)
and this checkout on PYTHONPATH, and the test fails on the first command that exits non-zero,
showing its output.  A command is split like a shell would split it (shlex) but runs without a
shell: no pipes, no ``&&``, no variables, so every line is one program the user can type.
Every ```python block runs in one namespace per document.

A block that cannot run in the suite (``make demo``, ``make test`` — the suite itself — or a
run of minutes) is preceded by sybil's skip directive with its reason,
``<!-- skip: next "why" -->``; it is reported as skipped with that reason.  Other info strings
(```text, ```yaml, ```console) are not run.

Outputs go under ``out/<document>/`` (``out/readme/`` for README.md and what the site includes of
it, ``out/running/`` for docs/running.md, ...): that directory is emptied before the document's
first block, so a sweep's "resume" or an old bag never makes a block pass without running.

Markers follow the commands (make test runs the ``graph`` half alone, make test-fast skips
``slow``): a block that starts ``loading_run --in-process`` is ``lockstep`` (a lockstep graph in
one process), any other graph start (``loading_run``, ``bag_record``, ``bag_replay``, a node) is
``graph``; a block that runs anything but the quick inspection tools is ``slow``.  A block
inherits ``slow`` and ``graph`` from the blocks before it in its document, as it may read what
they wrote.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

# One BLAS thread per process, set before anything loads numpy (every worker, every child a test
# starts inherits it): make test runs two workers on two cores, each test's runs start more
# processes, and OpenBLAS' own threads (one per core by default) then wait for a core in a spin:
# the fluid-memory fit (an SVD and constrained least squares) took 31.8 s of wall and 11.5 s of
# CPU on this 2-core machine under load with them, 2.6 s and 0.9 s with one.  A value the user
# set is kept.
for _blas in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas, "1")

import pytest
from sybil import Sybil
from sybil.evaluators.skip import Skipper
from sybil.integration.pytest import SybilItem
from sybil.parsers.markdown import CodeBlockParser, PythonCodeBlockParser, SkipParser

ROOT = Path(__file__).resolve().parent
#: how long one command of a block may take [s]: every block is meant to run in seconds
COMMAND_TIMEOUT = 300.0
#: programs that join a ROS graph (tests/conftest.py's list of graph entry points)
GRAPH_PROGRAMS = {"loading_run", "bag_record", "bag_replay", "revolt_sim_node", "crane_control_node",
                  "winch_node", "fsm_node", "ballast_node"}
GRAPH_MODULES = {"loading_runs.launcher", "bags.recorder", "bags.replay"}
#: commands quick enough for make test-fast (inspection of a bag or of the code, < ~3 s)
QUICK = {("bag_info",), ("python", "-m", "msgs_py.topics"), ("python", "-m", "loading_runs.interfaces"),
         ("mkdir",), ("ls",)}


def commands(source: str) -> list[list[str]]:
    """The argument vectors of a shell block: one per line, ``\\`` continuations joined,
    comments and blank lines dropped."""
    joined = source.replace("\\\n", " ")
    out = []
    for line in joined.splitlines():
        argv = shlex.split(line, comments=True)
        if argv:
            out.append(argv)
    return out


def _program(argv: list[str]) -> tuple[str, str | None]:
    """(program name, the module of ``python -m``) of a command."""
    name = os.path.basename(argv[0])
    module = argv[2] if name.startswith("python") and len(argv) > 2 and argv[1] == "-m" else None
    return name, module


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    # this checkout's code, whatever the venv's editable install points at
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def evaluate_shell(example) -> str | None:
    """Run every command of the block from the repository root; a non-zero exit fails it."""
    env = _environment()
    if str(example.path) not in _cleaned:
        shutil.rmtree(_output_dir(str(example.path)), ignore_errors=True)
        _cleaned.add(str(example.path))
    for argv in commands(example.parsed):
        exe = shutil.which(argv[0], path=env["PATH"])
        if exe is None:
            return f"{example.path}:{example.line}: no program {argv[0]!r} on PATH ({env['PATH']})"
        try:
            done = subprocess.run([exe, *argv[1:]], cwd=ROOT, env=env, capture_output=True, text=True,
                                  timeout=COMMAND_TIMEOUT, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return f"{shlex.join(argv)!r} ran longer than {COMMAND_TIMEOUT:.0f} s"
        if done.returncode != 0:
            return (f"{shlex.join(argv)!r} exited {done.returncode}\n--- stdout\n{done.stdout[-4000:]}"
                    f"\n--- stderr\n{done.stderr[-4000:]}")
    return None


def _output_dir(document_path: str) -> Path:
    stem = Path(document_path).stem.lower()
    return ROOT / "out" / stem


#: the documents whose output directory this process has emptied
_cleaned: set[str] = set()


pytest_collect_file = Sybil(
    parsers=[
        CodeBlockParser(language="sh", evaluator=evaluate_shell),
        CodeBlockParser(language="bash", evaluator=evaluate_shell),
        PythonCodeBlockParser(),
        SkipParser(),
    ],
    patterns=["README.md", "docs/*.md"],
    path=str(ROOT),
).pytest()


def _shell_marks(source: str) -> set[str]:
    marks: set[str] = set()
    for argv in commands(source):
        name, module = _program(argv)
        if name in GRAPH_PROGRAMS or module in GRAPH_MODULES:
            in_process = (name == "loading_run" or module == "loading_runs.launcher") and "--in-process" in argv
            marks.add("lockstep" if in_process else "graph")
        key = ("python", "-m", module) if module else (name,)
        if key not in QUICK:
            marks.add("slow")
    return marks


@pytest.hookimpl(tryfirst=True)     # before -m deselects by the markers set here
def pytest_collection_modifyitems(config, items):
    """Doc blocks: the markers their commands call for (module docstring), and a block after a
    skip directive marked skipped with its reason (the directive's own item dropped, so that
    deselecting the block cannot hand the skip on to the next one)."""
    inherited: dict[str, set[str]] = {}
    skip_next: dict[str, str] = {}
    keep, directives = [], []
    for item in items:
        if not isinstance(item, SybilItem):
            keep.append(item)
            continue
        example, doc = item.example, str(item.example.path)
        if isinstance(example.region.evaluator, Skipper):
            action, reason = example.parsed
            if action != "next":
                raise pytest.UsageError(f"{doc}:{example.line}: only 'skip: next' is used in the docs")
            skip_next[doc] = (reason or "").strip().strip("\"'") or "not run in the suite"
            directives.append(item)
            continue
        is_shell = example.region.evaluator is evaluate_shell
        marks = set(inherited.get(doc, set()))
        if is_shell:
            marks |= _shell_marks(example.parsed)
        if doc in skip_next:
            item.add_marker(pytest.mark.skip(reason=skip_next.pop(doc)))
        else:
            inherited[doc] = marks & {"slow", "graph"}
        for m in sorted(marks):
            item.add_marker(getattr(pytest.mark, m))
        keep.append(item)
    items[:] = keep
    if directives:
        config.hook.pytest_deselected(items=directives)
