"""Shared fixtures: every ROS test gets a private context on its own random domain.

The whole pytest process discovers only on localhost (set before any context exists);
each test's :func:`ros_context` picks a fresh random domain id, so tests neither hear each
other nor other ROS graphs on the machine.  Helper functions shared by several test modules
are in the ``helpers`` package (tests/helpers), not here: test modules never import conftest.

:func:`foxglove_decoder` installs Foxglove's TypeScript libraries (the versions pinned in
``tests/foxglove/package.json`` + ``package-lock.json``) with ``npm ci`` when
``tests/foxglove/node_modules`` is missing or holds other versions, so ``make test`` on a fresh
clone does it (node 20 and npm are needed; node_modules is git-ignored).
"""

from __future__ import annotations

import json
import os
import re
import signal
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from msgs_py import ros_env

ros_env.apply_ros_env(ros_env.isolated_ros_env())

# A suite started from a background job (`make test &`) inherits SIGINT ignored, and so would
# every child it starts: the tests that stop a sweep, a run or the recorder with Ctrl-C would
# see it ignored, as it rightly is there.  The tests are the interactive user: SIGINT handled.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: what a test that starts a ROS graph runs in a child process: the project's entry scripts and
#: ``python -m`` modules that join a graph (the launcher, the nodes, the recorder and the
#: replayer); not Node.js (``node``, the Foxglove decoder)
_GRAPH_ENTRY = re.compile(r"(^|/)(loading_run|bag_record|bag_replay|[a-z_]+_node)$"
                          r"|^(revolt_sim_node\.runs\.launcher|bags\.recorder|bags\.replay|[a-z_]+\.node)$")


def _starts_a_graph(argv) -> bool:
    args = [argv] if isinstance(argv, (str, bytes, os.PathLike)) else list(argv)
    return any(_GRAPH_ENTRY.search(os.fsdecode(a)) for a in args)


#: the test whose setup, call or teardown runs now (None between tests)
_running: list = [None]


def _refuse_unmarked(what: str, in_process_launcher: bool = False) -> None:
    """Fail the running test if it starts a ROS graph without the ``graph`` (or ``serial``)
    marker: ``make test`` runs unmarked tests on two workers, where the other worker's CPU would
    make a graph's wall-clock waits late, and the marked ones alone after them.  ``lockstep``
    marks a graph with no wall-clock wait that another worker can make late, which may run on
    the two workers: accepted only for a ``loading_run --in-process`` child (one executor in
    lockstep; its bounds are the 2 s command and start-gate and 10 s start timeouts)."""
    item = _running[0]
    if item is None or item.get_closest_marker("graph") or item.get_closest_marker("serial"):
        return
    if in_process_launcher and item.get_closest_marker("lockstep"):
        return
    pytest.fail(f"{item.nodeid} starts a ROS graph ({what}) but is not marked "
                "@pytest.mark.graph (make test runs unmarked tests two at a time)", pytrace=False)


def _guard_graph_starts() -> None:
    """Route every way a test starts a graph through :func:`_refuse_unmarked`: an rclpy context,
    a reserved domain, a child process of an entry point that joins a graph."""
    import rclpy.context
    context_init = rclpy.context.Context.init
    reserve = ros_env.reserve_domain_id
    popen_init = subprocess.Popen.__init__

    def init(self, *args, **kwargs):
        _refuse_unmarked("an rclpy context")
        return context_init(self, *args, **kwargs)

    def reserve_domain_id(*args, **kwargs):
        _refuse_unmarked("a reserved ROS domain")
        return reserve(*args, **kwargs)

    def popen(self, args, *rest, **kwargs):
        if _starts_a_graph(args):
            argv = [os.fsdecode(a) for a in ([args] if isinstance(args, (str, bytes, os.PathLike)) else args)]
            launcher = any(_GRAPH_ENTRY.search(a) and a.endswith(("loading_run", "launcher")) for a in argv)
            _refuse_unmarked(f"the process {' '.join(argv)!r}", in_process_launcher=launcher and "--in-process" in argv)
        return popen_init(self, args, *rest, **kwargs)

    rclpy.context.Context.init = init
    ros_env.reserve_domain_id = reserve_domain_id
    subprocess.Popen.__init__ = popen


_guard_graph_starts()


@pytest.hookimpl(trylast=True)      # after -m has deselected, after the doc blocks got their markers
def pytest_collection_modifyitems(config, items):
    """On pytest-xdist's workers (``-n 2 --dist loadgroup``: a group each), every test in its
    file's group unless it names its own ``xdist_group`` (tests of several files that share one
    run), and the heaviest groups first (helpers/schedule.py: the two workers then finish
    together).  The controller hands the groups out in the order its workers collected them
    (xdist resets a worker's ``dist`` option to "no": being a worker, ``workerinput``, is what
    tells; it reads the groups after this hook)."""
    if hasattr(config, "workerinput"):
        from helpers.schedule import file_of, heaviest_files_first
        for item in items:
            if item.get_closest_marker("xdist_group") is None:
                item.add_marker(pytest.mark.xdist_group(file_of(item.nodeid)))
        items[:] = heaviest_files_first(items)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    _running[0] = item       # fixtures of every scope are set up here: a module's graph too
    yield
    _running[0] = None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    _running[0] = item
    yield
    _running[0] = None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item):
    _running[0] = item
    yield
    _running[0] = None


@pytest.fixture
def domain_id() -> Iterator[int]:
    """A random ROS domain id for this test, reserved (no concurrent run draws it)."""
    d, lock = ros_env.reserve_domain_id()
    try:
        yield d
    finally:
        lock.close()


@pytest.fixture
def ros_context(domain_id: int) -> Iterator[object]:
    """A private, initialised ``rclpy.context.Context`` on this test's domain."""
    import rclpy.context
    ctx = rclpy.context.Context()
    ctx.init(domain_id=domain_id)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


@pytest.fixture(scope="session")
def params():
    """The default plant parameters (frozen), the numba kernels compiled for them."""
    from revolt_model import load_params, warm_up
    p = load_params()
    warm_up(p)
    return p


@pytest.fixture(scope="session")
def reproduction(tmp_path_factory):
    """Every run of ``reproduction.yaml`` headless, once per session: (the folder with
    ``bags/<run>.mcap``, the metrics of each run computed from its bag, the per-run results, the
    exit code).  tests/test_reproduction.py checks the case studies on it; tests/test_engines.py
    compares its bags of the reference runs with the graph's (both files in one xdist group)."""
    from loading_runs import reproduce as R
    out = tmp_path_factory.mktemp("reproduction")
    metrics, results, code = R.reproduce(out, engine="headless", figures=False, say=lambda *a, **k: None)
    return out, metrics, results, code


@pytest.fixture(scope="session")
def synthetic_bag(tmp_path_factory) -> Path:
    """A bag of 1 s of the synthetic run (every topic), recorded once per session; read-only."""
    from bags.synthetic import synthetic_run
    from helpers.bags import record
    return record(tmp_path_factory.mktemp("synthetic_bag") / "run.mcap",
                  samples=list(synthetic_run(1.0)))


FOXGLOVE_DIR = Path(__file__).resolve().parent / "foxglove"


def foxglove_pins() -> dict[str, str]:
    """The exact versions ``tests/foxglove/package.json`` pins, by package name."""
    return dict(json.loads((FOXGLOVE_DIR / "package.json").read_text())["dependencies"])


def _foxglove_installed() -> bool:
    for name, version in foxglove_pins().items():
        pkg = FOXGLOVE_DIR / "node_modules" / name / "package.json"
        if not pkg.is_file() or json.loads(pkg.read_text()).get("version") != version:
            return False
    return True


@pytest.fixture(scope="session")
def foxglove_decoder() -> list[str]:
    """``[node, tests/foxglove/decode.mjs]``, with the pinned packages installed (npm ci)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.fail("the Foxglove check needs node (20) and npm on PATH (tests/foxglove)")
    if not _foxglove_installed():
        r = subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"],
                           cwd=FOXGLOVE_DIR, capture_output=True, text=True, timeout=900)
        if r.returncode != 0 or not _foxglove_installed():
            pytest.fail(f"npm ci in {FOXGLOVE_DIR} failed (exit {r.returncode}): "
                        f"{(r.stderr or r.stdout).strip()[-2000:]}")
    return [node, str(FOXGLOVE_DIR / "decode.mjs")]
