"""``job_load_3``'s bounds through the node graph (tests/test_job_graph.py has ``job_unload_3``
and says how: the same check, a file a job so that ``make test``'s two workers run the two whole
jobs side by side)."""
from __future__ import annotations

import pytest

from helpers.jobs import the_graph_job_meets_the_jobs_bounds

#: a whole job: ~60 s of wall time in the graph; in-process lockstep, so beside other tests
pytestmark = [pytest.mark.lockstep, pytest.mark.slow]


@pytest.mark.parametrize("name", ["job_load_3"])
def test_the_whole_job_through_the_node_graph_meets_the_jobs_bounds(tmp_path, name):
    """Every container within 3 cm and 1 deg of its target, impacts (pick and set-down) ≤ 0.2 m/s,
    peak tension ≤ 1.5 × the hook's static load, the list within ±5 deg, the clearance kept (1 m in
    the transports, no contact anywhere, link pairs apart), and, the pumps setting the pace, the
    mean cycle within 20 % of the shortest the pump allows (computed from the same bag).  The
    bounds are the job's (tests/helpers/jobs.py); no tolerance is added to them."""
    the_graph_job_meets_the_jobs_bounds(tmp_path, name)
