"""The job's bounds through the node graph: ``job_unload_3`` (here) and ``job_load_3``
(tests/test_job_graph_load.py: a file each, so that ``make test``'s two workers run the two
whole jobs side by side) run by ``loading_run --in-process`` (the simulator, the FSM, the crane,
winch and ballast controllers on one executor, in the lockstep of DESIGN §6), every figure taken
from the graph's bag (:func:`loading_runs.summary.summary_from_bag`: the recorded topics, none of
the plant's internal state).  ``tests/test_job.py`` checks the same bounds on the headless loop,
with the plant's own series beside the summary's; this file shows the graph meets them too, and
that the graph's job is the headless job (the same summary lines, from its output and its bag)."""
from __future__ import annotations

import pytest

from helpers.jobs import headless_job, run_graph_job, the_graph_job_meets_the_jobs_bounds

#: a whole job: ~60 s of wall time in the graph; in-process lockstep, so beside other tests.  The
#: headless run the graph's is compared with is tests/test_job.py's (one xdist group: one worker)
pytestmark = [pytest.mark.lockstep, pytest.mark.slow, pytest.mark.xdist_group("job_unload_3")]

NAME = "job_unload_3"


@pytest.fixture(scope="module")
def graph_job(tmp_path_factory):
    """The graph's run of job_unload_3, once for this file's tests: its output and its bag."""
    return run_graph_job(tmp_path_factory.mktemp("job_graph"), NAME)


def test_the_whole_job_through_the_node_graph_meets_the_jobs_bounds(graph_job):
    """Every container within 3 cm and 1 deg of its target, impacts (pick and set-down) ≤ 0.2 m/s,
    peak tension ≤ 1.5 × the hook's static load, the list within ±5 deg, the clearance kept (1 m in
    the transports, no contact anywhere, link pairs apart), and, the pumps setting the pace, the
    mean cycle within 20 % of the shortest the pump allows (computed from the same bag).  The
    bounds are the job's (tests/helpers/jobs.py); no tolerance is added to them."""
    _, bag = graph_job
    the_graph_job_meets_the_jobs_bounds(bag, NAME)


def test_the_whole_job_through_the_node_graph_is_the_headless_job(graph_job, capsys):
    """The job's plumbing in the graph (the twistlocks' request a lockstep input of the simulator,
    the FSM and the ballast node on the job's inputs): the graph's run prints the job's summary
    lines the headless loop gives (the same tick of every phase, every box's end pose and move,
    the job's time, the clearance), and ``metrics BAG --scenario`` prints them from the graph's
    bag."""
    from loading_runs import metrics
    from loading_runs.scenario import SCENARIO_DIR

    stdout, bag = graph_job
    loop, _, headless, _ = headless_job(NAME)
    boxes = tuple(m.container for m in loop.scenario.job)
    want = [line for line in headless.lines() if line.startswith(("phase start", "job", "clearance", *boxes))]
    assert len(want) >= 2 * len(boxes) + 2        # the phases, each box's end and move, the job
    print("\n".join(want))
    for line in want:
        assert line in stdout, (line, stdout)
    # the bag tool prints the same run summary from the graph's bag (every figure from the topics);
    # the scenario named by its file, as a user's own job would be
    capsys.readouterr()
    assert metrics.main([str(bag), "--scenario", str(SCENARIO_DIR / f"{NAME}.yaml")]) == 0
    from_bag = [line.strip() for line in capsys.readouterr().out.splitlines()]
    for line in want:
        assert line in from_bag, (line, from_bag)
    assert metrics.main([str(bag), "--scenario", "no_such_scenario"]) == 2
    assert "no_such_scenario" in capsys.readouterr().err
