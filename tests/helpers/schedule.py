"""The order in which ``make test`` hands test files to its two workers: the heaviest first.

``pytest -n 2 --dist loadgroup`` gives a whole group to one worker: a file (tests/conftest.py
puts each test in its file's group), or the tests of several files that name one
``xdist_group`` because they share one expensive run (the headless ``job_unload_3`` of
tests/test_job.py and tests/test_job_graph.py).  By default pytest-xdist hands the groups out
by their number of tests, most first, which puts the files of one or two long runs (a whole job
through the graph, the soak hour) last: one worker then steps them alone while the other has
nothing left.  Handed out heaviest first (``--no-loadscope-reorder`` keeps the order given
here), the many quick files fill the gaps at the end and both workers finish together
(longest-processing-time-first scheduling).

A group's weight is its wall time below (seconds, ``make test``'s first half on the project's
2-core machine) where it was measured, else an estimate from its markers.  The weights only order
the groups: a stale or missing figure costs time, never a test.
"""
from __future__ import annotations

#: a group's wall time in make test's first half [s], rounded: its longest tests' --durations on a
#: fresh clone (both workers busy) plus the rest of its tests; the other groups (files) are
#: estimated from their markers (below)
MEASURED_S = {
    "job_unload_3": 260.0,                   # job_unload_3 headless (~80 s) and through the graph (~175 s)
    "tests/test_job.py": 170.0,              # job_load_3 and the yawed job headless (~65 s, ~37 s), a held move
    "reproduction": 370.0,                   # every case study headless (160 s), three of them in the graph;
                                             # tests/test_engines.py's four graph runs beside its bags
    "tests/test_operability.py": 245.0,      # a 2 x 2 diagram, six runs in waves
    "tests/test_move_waves.py": 170.0,       # two moves in waves (~60 s, ~70 s) and a HOLD over the deck (~30 s)
    "tests/test_job_graph_load.py": 185.0,   # job_load_3 through the graph
    "tests/test_soak.py": 132.0,             # one simulated hour
    "tests/test_job_waves.py": 260.0,        # job_unload_3 and job_load_3 in waves, ~880 s of sim time each
    "tests/test_cummins.py": 90.0,           # regular and irregular waves against the RAOs
    "tests/test_stiction.py": 85.0,          # 900 s in a 200-component sea
    "tests/test_sweep.py": 80.0,             # a sea-state sweep on one and two workers
    "tests/test_warm_up.py": 11.0,           # a child process's closed loops: make test-fast's longest file (no slow test)
}
#: the estimate for a file not in MEASURED_S [s per test]: a test marked slow runs ~3 s or more
SLOW_TEST_S = 10.0
QUICK_TEST_S = 0.1


def file_of(nodeid: str) -> str:
    """The file part of a test's node id (``tests/test_x.py``, ``README.md``): a test's group
    unless it names another."""
    return nodeid.split("::", 1)[0]


def group_of(item) -> str:
    """The test's ``xdist_group`` (the name its marker gives), else its file."""
    mark = item.get_closest_marker("xdist_group")
    if mark is None:
        return file_of(item.nodeid)
    return str(mark.args[0] if mark.args else mark.kwargs.get("name", "default"))


def heaviest_files_first(items: list) -> list:
    """``items`` with their groups (files, or the named groups) in descending weight, each
    group's tests kept together and in their own order (a document's blocks, a module's shared
    fixture)."""
    by_group: dict[str, list] = {}
    for item in items:
        by_group.setdefault(group_of(item), []).append(item)

    def weight(group: str) -> float:
        tests = by_group[group]
        if group in MEASURED_S:
            return MEASURED_S[group]
        return sum(SLOW_TEST_S if t.get_closest_marker("slow") else QUICK_TEST_S for t in tests)

    order = sorted(by_group, key=weight, reverse=True)      # stable: ties keep the collection order
    return [item for group in order for item in by_group[group]]
