"""The job's bounds through the node graph: ``job_unload_3`` (here) and ``job_load_3``
(tests/test_job_graph_load.py: a file each, so that ``make test``'s two workers run the two
whole jobs side by side) run by ``loading_run --in-process`` (the simulator, the FSM, the crane,
winch and ballast controllers on one executor, in the lockstep of DESIGN §6), every figure taken
from the graph's bag (:func:`loading_runs.summary.summary_from_bag`: the recorded topics, none of
the plant's internal state).  ``tests/test_job.py`` checks the same bounds on the headless loop,
with the plant's own series beside the summary's; this file shows the graph meets them too."""
from __future__ import annotations

import pytest

from helpers.jobs import the_graph_job_meets_the_jobs_bounds

#: a whole job: ~60 s of wall time in the graph; in-process lockstep, so beside other tests
pytestmark = [pytest.mark.lockstep, pytest.mark.slow]


@pytest.mark.parametrize("name", ["job_unload_3"])
def test_the_whole_job_through_the_node_graph_meets_the_jobs_bounds(tmp_path, name):
    """Every container within 3 cm and 1 deg of its target, impacts (pick and set-down) ≤ 0.2 m/s,
    peak tension ≤ 1.5 × the hook's static load, the list within ±5 deg, the clearance kept (1 m in
    the transports, no contact anywhere, link pairs apart), and, the pumps setting the pace, the
    mean cycle within 20 % of the shortest the pump allows (computed from the same bag).  The
    bounds are the job's (tests/helpers/jobs.py); no tolerance is added to them."""
    the_graph_job_meets_the_jobs_bounds(tmp_path, name)
