"""The whole job in a real sea, both ways: ``job_unload_3_waves`` and ``job_load_3_waves``
(job_unload_3's and job_load_3's boxes, job, ballast and rotator in integrated_waves' JONSWAP
Hs 1 m / Tp 7 s beam sea, 8 m/s wind, 0.3 m/s current, moored at the quay), headless, against
tests/test_job.py's bounds.  Each landing on the rolling deck (a pick off it, a set-down in a deck
slot) is made by the hover, the predicted quiet window and the controlled drop (fsm_node.landing,
docs/landing.md); each quay end is a fixed slot."""
from __future__ import annotations

import math

import pytest

from loading_runs.closed_loop import ClosedLoop
from loading_runs.scenario import load_scenario

from helpers.jobs import IMPACT_MAX, LANDING_MAX, TENSION_FACTOR_MAX, YAW_MAX

pytestmark = pytest.mark.slow          # the whole job, ~900-1100 s of sim time: 2-4 min of wall time each


@pytest.mark.parametrize("name", ["job_unload_3_waves", "job_load_3_waves"])
def test_the_whole_job_in_integrated_waves_sea_moves_every_box_within_the_jobs_bounds(name):
    sc = load_scenario(name)
    assert sc.sea_state is not None and sc.mooring == "quay" and sc.rotator is not None
    loop = ClosedLoop(sc)
    held = None
    while loop.step():
        d = loop.last_decision
        if d.state == "HOLD":
            held = f"t = {loop.sim.time:.2f} s: {d.reason}"
            break
    s = loop.summary()
    print("\n".join(s.lines()))
    assert held is None, held
    assert s.job_done
    for cid, ex, ey, ez, eyaw in s.job_results:
        assert math.hypot(ex, ey) <= LANDING_MAX and abs(eyaw) <= YAW_MAX, cid
    for m in s.job_moves:
        assert max(m.pick_impact, m.set_down_impact) <= IMPACT_MAX, m
        assert m.peak_load_factor <= TENSION_FACTOR_MAX, m
    # (the ±5 deg is the quasi-static list the ballast holds: the wave roll alone reaches 5.7 deg
    # here before the crane moves, so the peak roll is no measure of it)
