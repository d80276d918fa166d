"""``job_load_3``'s bounds through the node graph (tests/test_job_graph.py has ``job_unload_3``
and says how: the same check, a file a job so that ``make test``'s two workers run the two whole
jobs side by side)."""
from __future__ import annotations

import pytest

from helpers.jobs import run_graph_job, the_graph_job_meets_the_jobs_bounds

#: a whole job: ~60 s of wall time in the graph; in-process lockstep, so beside other tests
pytestmark = [pytest.mark.lockstep, pytest.mark.slow]


@pytest.mark.parametrize("name", ["job_load_3"])
def test_the_whole_job_through_the_node_graph_meets_the_jobs_bounds(tmp_path, name):
    """The job's bounds, as for job_unload_3 (tests/test_job_graph.py, tests/helpers/jobs.py)."""
    _, bag = run_graph_job(tmp_path, name)
    the_graph_job_meets_the_jobs_bounds(bag, name)
