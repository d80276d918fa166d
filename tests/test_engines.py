"""The two engines record the same run: a headless closed-loop bag and a node-graph
bag (``loading_run --in-process``, the real nodes, recorder and monitor) of ``integrated``
(both controller modes), ``sway_y`` and ``wire_lowering`` have the same topics, the same
message count per topic and byte-identical message data on every topic (no exceptions:
stamp-less messages such as ``/fsm/state`` are compared too; only their log times follow
``/clock``).  Both are built from the one description of each tick's messages, and the run
ends at the same tick in both (``loading_runs.completion``).

And the behaviour did not change: the headless bags' per-topic digests equal the stored
reference (``tests/data/bag_digests.json``, see ``tests/helpers/digests.py``).  The
comparison is exact: any change of any message's bytes is a change of behaviour.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bags.compare import compare_bags
from helpers.digests import REFERENCE, RUNS, digests, headless_bag, machine

#: four in-process graph runs and four headless runs: ~1 min.  The headless bags are the session's
#: reproduction's when the session runs tests/test_reproduction.py (the same runs: one xdist group)
pytestmark = [pytest.mark.slow, pytest.mark.lockstep, pytest.mark.xdist_group("reproduction")]


def _reproduction_bags(request) -> dict:
    """run id -> the session's reproduction bag of that reference run (tests/conftest.py's
    ``reproduction``), if the pytest run runs the reproduction anyway, else empty (this file alone
    makes its own four).  Only a run the reproduction makes with the same scenario, controller
    mode and switches (none) is taken."""
    if not any("reproduction" in getattr(item, "fixturenames", ()) for item in request.session.items):
        return {}
    from loading_runs import reproduce as R
    specs = R.load_reproduction()[0]
    out = request.getfixturevalue("reproduction")[0]
    same = {run_id for run_id, (scenario, mode) in RUNS.items()
            if run_id in specs and (specs[run_id].scenario, specs[run_id].controller) == (scenario, mode)
            and specs[run_id].switches() == []}
    return {run_id: out / "bags" / f"{run_id}.mcap" for run_id in same}


@pytest.fixture(scope="module")
def bags(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("engines")
    shared = _reproduction_bags(request)
    made = {}
    for run_id, (scenario, mode) in RUNS.items():
        graph = out / f"graph-{run_id}.mcap"
        r = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(out), "--scenario", scenario,
                            "--controller", mode, "--in-process", "--quiet", "--bag", str(graph)],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        made[run_id] = (graph, shared[run_id] if run_id in shared else headless_bag(run_id, out / f"headless-{run_id}.mcap"))
    return made


@pytest.mark.parametrize("run_id", list(RUNS))
def test_headless_and_graph_bags_have_the_same_messages(bags, run_id):
    graph, headless = bags[run_id]
    diffs = compare_bags(graph, headless)
    assert len(diffs) >= 20, [d.topic for d in diffs]
    different = [d.line() for d in diffs if not d.same_data]
    assert not different, "\n".join(different)


@pytest.mark.parametrize("run_id", list(RUNS))
def test_behaviour_is_the_reference(bags, run_id):
    ref = json.loads(REFERENCE.read_text())
    if ref["machine"] != machine():
        pytest.skip(f"reference digests are from {ref['machine']!r}, this is {machine()!r}: floating-point "
                    f"results may differ in the last bit across CPUs; the cross-engine test still runs")
    got = digests(bags[run_id][1])
    want = ref["runs"][run_id]
    changed = sorted(t for t in set(got) | set(want) if got.get(t) != want.get(t))
    assert not changed, f"{run_id}: message data changed on {changed} (if intended, rewrite the reference)"
