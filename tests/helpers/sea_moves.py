"""One run of a job in a real sea, headless, and the bounds every landing on a moving deck is held
to: the box within 3 cm and 1 deg of its slot (a deck slot in the ship's frame), every touchdown
at most 0.3 m/s relative to the surface, the peak tension within 1.5 x the static load, the wire
never slack under a hanging load, the list (its 30 s mean) within 5 deg, no HOLD, no collision
(tests/test_move_waves.py, tests/test_job_waves.py)."""
from __future__ import annotations

import math

import numpy as np

from loading_runs.closed_loop import ClosedLoop
from loading_runs.scenario import load_scenario

from helpers.jobs import LANDING_MAX, LIST_MAX, TENSION_FACTOR_MAX, YAW_MAX

#: m/s, the largest vertical touchdown speed relative to the surface landed on: the landing's own
#: bound in a sea (DNV-ST-N001 / Noble Denton 0027 cap a landing at 0.5 m/s)
RELATIVE_IMPACT_MAX = 0.3
#: s, the window of the running mean that is the list (the wave roll itself reaches 5.7 deg in this
#: sea before the crane moves; the +-5 deg is the quasi-static list the ballast holds)
LIST_WINDOW = 30.0


def run_in_sea(name: str, seed: int = 1):
    """Step the move to its end; per tick (t, state, roll deg, tension N, hook kg, spreader vz, target
    vz, lock phase, hanging: the locked load clear of every surface)."""
    sc = load_scenario(name, sea_state={"seed": seed})
    loop = ClosedLoop(sc)
    rows, last = [], None
    while loop.step():
        s, d, h = loop.sim, loop.last_decision, loop.sim_tick.handling
        tz = d.target[2] if d.target is not None else math.nan
        vz_t = 0.0 if last is None or not math.isfinite(last) or not math.isfinite(tz) else (tz - last) / loop.dt
        last = tz
        gap = math.inf if h.surface is None else float(h.load_bottom()[2] - h.surface.top_world[2])
        rows.append((s.time, d.state, math.degrees(s.ship_pose[3]), s.wire_tension, s.hook_mass,
                     float(s.spreader_velocity[2]), vz_t, h.state.phase, h.state.phase == "LOCKED" and gap > 0.1))
        if d.state == "HOLD":         # the move has failed (check_move asserts no HOLD): no need to step on
            break
    return loop, rows


def relative_impacts(rows):
    """The load's downward speed relative to the target's (m/s) in the last tick it moved down before
    each touchdown of a leg (WIRE_CONTROL -> LOCK, SET_DOWN -> UNLOCK)."""
    out = []
    for k in range(1, len(rows)):
        if (rows[k - 1][1], rows[k][1]) in (("WIRE_CONTROL", "LOCK"), ("SET_DOWN", "UNLOCK")):
            j = k - 1
            while j > 0 and rows[j][5] - rows[j][6] > -0.01:
                j -= 1
            out.append((rows[k][1], -(rows[j][5] - rows[j][6])))
    return out


def check_move(loop, rows, s) -> list[str]:
    """The run's bounds, every move of its job: the lines printed (the bounds asserted)."""
    sc = loop.scenario
    states = {r[1] for r in rows}
    lines = list(s.lines())
    impacts = relative_impacts(rows)
    a = np.array([(r[0], r[2], r[3], r[4]) for r in rows])
    g = loop.model_params.environment.gravity
    ratio = max(a[a[:, 3] == m, 2].max() / (m * g) for m in np.unique(a[:, 3]))
    n = int(round(LIST_WINDOW / loop.dt))
    list_mean = np.convolve(a[:, 1], np.ones(n) / n, mode="valid")
    hanging = [r[3] for r in rows if r[8]]
    yard = loop.sim_tick.handling.yard
    offsets = []
    for mv in sc.job:
        pose = yard.get(mv.container).support.pose          # in the frame it rests in (ship for a deck slot)
        ex, ey = pose[0] - mv.position[0], pose[1] - mv.position[1]
        eyaw = math.degrees(math.remainder(pose[3] - math.radians(mv.yaw), math.pi))
        offsets.append((mv.container, yard.get(mv.container).support.kind, math.hypot(ex, ey), eyaw))
    lines.append(f"relative impacts {[(k, round(v, 3)) for k, v in impacts]} m/s; peak tension / static load "
                 f"{ratio:.3f}; list (30 s mean) within {np.abs(list_mean).max():.2f} deg; lowest tension under "
                 f"a hanging load {min(hanging) if hanging else math.nan:.0f} N; final offsets "
                 + "; ".join(f"{c} on the {k}: {100 * d:.2f} cm, {y:+.3f} deg" for c, k, d, y in offsets))
    print("\n".join(lines))
    print("\n".join(f"{t:8.2f} {e}" for t, e in loop.fsm.events))
    assert "HOLD" not in states, [e for e in loop.fsm.events if "hold" in e[1]]
    assert s.job_done
    for c, kind, d, yaw in offsets:
        assert d <= LANDING_MAX and abs(yaw) <= YAW_MAX, (c, d, yaw)
    # every leg touches down at least once (a drop lifted back after its contact touches again)
    assert len(impacts) >= 2 * len(sc.job) and max(v for _, v in impacts) <= RELATIVE_IMPACT_MAX, impacts
    assert ratio <= TENSION_FACTOR_MAX
    assert hanging and min(hanging) > 0.0                  # the wire never slack under a hanging load
    assert np.abs(list_mean).max() <= LIST_MAX
    assert s.clearance.transport_ok and s.clearance.no_contact, s.clearance
    return lines
