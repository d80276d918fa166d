"""The order in which ``make test`` hands test files to its two workers: the heaviest first.

``pytest -n 2 --dist loadfile`` gives a whole file to one worker; by default pytest-xdist hands
the files out by their number of tests, most first, which puts the files of one or two long runs
(a whole job through the graph, the soak hour) last: one worker then steps them alone while the
other has nothing left.  Handed out heaviest first (``--no-loadscope-reorder`` keeps the order
given here), the many quick files fill the gaps at the end and both workers finish together
(longest-processing-time-first scheduling).

A file's weight is its measured wall time below (seconds, ``make test``'s first half, one file at
a time on the project's 2-core machine beside other work) where it was measured, else an estimate
from its markers.  The weights only order the files: a stale or missing figure costs time, never a
test.
"""
from __future__ import annotations

#: measured wall time of a file's tests [s] (pytest --durations=0, the file alone)
MEASURED_S = {
}
#: the estimate for a file not in MEASURED_S [s per test]: a test marked slow runs ~3 s or more
SLOW_TEST_S = 10.0
QUICK_TEST_S = 0.1


def file_of(nodeid: str) -> str:
    """The file part of a test's node id (``tests/test_x.py``, ``README.md``): xdist's
    ``loadfile`` scope."""
    return nodeid.split("::", 1)[0]


def heaviest_files_first(items: list) -> list:
    """``items`` with their files in descending weight, each file's tests kept together and in
    their own order (a document's blocks, a module's shared fixture)."""
    by_file: dict[str, list] = {}
    for item in items:
        by_file.setdefault(file_of(item.nodeid), []).append(item)

    def weight(path: str) -> float:
        tests = by_file[path]
        if path in MEASURED_S:
            return MEASURED_S[path]
        return sum(SLOW_TEST_S if t.get_closest_marker("slow") else QUICK_TEST_S for t in tests)

    order = sorted(by_file, key=weight, reverse=True)       # stable: ties keep the collection order
    return [item for path in order for item in by_file[path]]
