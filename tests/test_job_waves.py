"""The whole job in a real sea, both ways: ``job_unload_3_waves`` and ``job_load_3_waves``
(job_unload_3's and job_load_3's boxes, job, ballast and rotator in integrated_waves' JONSWAP
Hs 1 m / Tp 7 s beam sea, 8 m/s wind, 0.3 m/s current, moored at the quay), headless, seed 1.
Each landing on the rolling deck (a pick off it, a set-down in a deck slot) is made by the hover,
the predicted quiet window and the controlled drop (fsm_node.landing, docs/landing.md); each
quay end is a fixed slot.  The bounds are a moving deck's (helpers.sea_moves.check_move)."""
from __future__ import annotations

import numpy as np
import pytest

from helpers.sea_moves import check_move, run_in_sea

pytestmark = pytest.mark.slow          # the whole job, ~900-1100 s of sim time: 2-4 min of wall time each

#: -, the job's mean cycle in a sea over the shortest cycle the ballast pump allows (each leg's
#: crane motion at the pump's bound, the summary's ``pump_cycle``).  Waiting for quiet windows
#: may cost 30 % over the same job's cycle in calm water; that cycle is no shorter than the pump's
#: bound, so 1.3 x the bound is the stricter check of the two (and needs no calm run beside)
CYCLE_OVER_PUMP_IN_A_SEA_MAX = 1.3


@pytest.mark.parametrize("name", ["job_unload_3_waves", "job_load_3_waves"])
def test_the_whole_job_in_integrated_waves_sea_moves_every_box_within_a_moving_decks_bounds(name):
    loop, rows = run_in_sea(name)
    sc = loop.scenario
    assert sc.sea_state is not None and sc.mooring == "quay" and sc.rotator is not None
    s = loop.summary()
    check_move(loop, rows, s)
    done = [t for t, e in loop.fsm.events if e.endswith(" moved")]
    cycles = np.diff([sc.start_time] + done)
    print(f"mean cycle {cycles.mean():.1f} s, {cycles.mean() / s.pump_cycle:.3f} x the pump's shortest {s.pump_cycle:.1f} s")
    assert len(done) == len(sc.job)
    assert cycles.mean() <= CYCLE_OVER_PUMP_IN_A_SEA_MAX * s.pump_cycle
