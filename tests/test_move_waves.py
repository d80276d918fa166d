"""One move in a real sea, headless: C1 off the rolling deck onto a quay slot (move_unload_waves) and
a quay box onto a deck slot (move_load_waves), in integrated_waves' JONSWAP Hs 1 m / Tp 7 s beam sea
with wind, current and the quay mooring, seed 1.  The deck end of each move is landed by the hover,
the predicted quiet window and the controlled drop (fsm_node.landing, docs/landing.md)."""
from __future__ import annotations

import functools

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
