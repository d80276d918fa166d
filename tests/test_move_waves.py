"""One move in a real sea, headless: C1 off the rolling deck onto a quay slot (move_unload_waves) and
a quay box onto a deck slot (move_load_waves), in integrated_waves' JONSWAP Hs 1 m / Tp 7 s beam sea
with wind, current and the quay mooring, seed 1.  The deck end of each move is landed by the hover,
the predicted quiet window and the controlled drop (fsm_node.landing, docs/landing.md)."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from helpers.sea_moves import check_move, run_in_sea

pytestmark = pytest.mark.slow          # one move each, ~250-400 s of sim time


@functools.lru_cache(maxsize=2)
def _move(name: str):
    loop, rows = run_in_sea(name)
    return loop, rows, loop.summary()


@pytest.mark.parametrize("name", ["move_unload_waves", "move_load_waves"])
def test_one_move_between_the_rolling_deck_and_the_quay_lands_within_the_bounds(name):
    """Seed 1: the box within 3 cm and 1 deg of its slot (a deck slot in the ship's frame), the
    touchdowns at most 0.3 m/s relative to the surface, the peak tension within 1.5 x the static
    load, the wire never slack under the hanging load, the list (its 30 s mean) within 5 deg, no
    HOLD, no collision."""
    loop, rows, s = _move(name)
    check_move(loop, rows, s)


def test_a_hold_over_the_rolling_deck_hoists_the_hanging_load_clear_and_keeps_it_there():
    """move_load_waves, seed 1, given only 20 s to find a quiet window over its deck slot (the
    window comes after 91 s): the HOLD hauls the hanging 6.5 t load from the 0.5 m hover to
    ``hold_clearance`` (2 m) above the slot, relative to the rolling deck, and keeps it there for
    the next minute; the crane holds still (its joints at rest)."""
    import dataclasses

    from loading_runs.closed_loop import ClosedLoop
    from loading_runs.scenario import load_scenario

    loop = ClosedLoop(load_scenario("move_load_waves"))
    lp = loop.fsm.landing_params = dataclasses.replace(loop.fsm.landing_params, max_wait=20.0)
    held_at, heights, rates = None, [], []
    while loop.step() and (held_at is None or loop.sim.time < held_at + 60.0):
        d = loop.last_decision
        if held_at is None and d.state == "HOLD":
            held_at = loop.sim.time
            assert "no quiet window" in d.reason and loop.fsm.leg == "place", d.reason
        if held_at is not None:
            err = loop.fsm.relative_error()          # the spreader's bottom - the slot's landing point, deck axes
            heights.append((loop.sim.time - held_at, float(err[2])))
            rates.append(float(np.abs(loop.sim.joint_rates).max()))
    assert held_at is not None
    h = np.array(heights)
    assert h[0, 1] < 1.0                                         # held from the hover
    after = h[h[:, 0] >= 15.0, 1]                                # hoisted at >= 0.5 m/s: there within ~4 s, settled by 15 s
    # the winch keeps its length relative to the deck point's height, but the stopped crane's tip
    # rolls with the ship 15 m above the deck, so the load's height over the point swings by up to
    # ~1 m about the 2 m (measured 1.88-3.40 m): at least 1.5 m, three times the hover's height
    # and beyond the deck point's significant heave (~1 m); and no runaway haul to the tip
    assert len(after) and after.min() >= lp.hold_clearance - 0.5 and after.max() <= lp.hold_clearance + 2.0, \
        (after.min(), after.max())
    assert max(rates[int(1.0 / loop.dt):]) < 1e-3                # rad/s: at rest after the first second
