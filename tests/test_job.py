"""The whole loading job: job_unload_3, job_load_3 and a job with yawed slots
(tests/data/job_yawed_slots.yaml) headless end to end with the spreader rotator, a HOLD with a
locked container, RESUME, and the job's refusals before anything moves."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from loading_runs.closed_loop import ClosedLoop
from loading_runs.scenario import ScenarioError, load_scenario

from helpers.jobs import (CYCLE_OVER_PUMP_MAX, IMPACT_MAX, LANDING_MAX, LIST_MAX, TENSION_FACTOR_MAX, YAW_MAX,
                          headless_job, one_move, run_rows)

pytestmark = pytest.mark.slow          # whole jobs: 190-730 s of sim time each

#: Boxes and slots 5-10 deg off the ship's axis (the rotator turns the spreader onto each).
YAWED = str(Path(__file__).resolve().parent / "data" / "job_yawed_slots.yaml")
#: job_unload_3's tests share its headless run with tests/test_job_graph.py's comparison of the
#: graph's run with it: one xdist group, so one worker runs it once
UNLOAD = pytest.param("job_unload_3", marks=pytest.mark.xdist_group("job_unload_3"), id="job_unload_3")


def _set_down_impacts(rows):
    """The load's downward speed (m/s) over the tick before each landing of a leg (the FSM's
    touchdown: WIRE_CONTROL → LOCK, SET_DOWN → UNLOCK), as the single run's impact is measured."""
    out = []
    for k in range(1, len(rows)):
        if (rows[k - 1][1], rows[k][1]) in (("WIRE_CONTROL", "LOCK"), ("SET_DOWN", "UNLOCK")):
            # the tick in which the load met the surface: the last downward speed before it stopped
            j = k - 1
            while j > 0 and rows[j][5] > -0.01:
                j -= 1
            out.append((rows[k][1], -rows[j][5]))
    return out


def _summary_is_the_plants(s, impacts, ratio, done) -> None:
    """The summary's per-move metrics (from the topics, as a bag gives them) against the plant's
    own series: the same impacts to 1 mm/s (one tick's sample either side of the touchdown), the
    same peak tension factor to 1 % (the status names the box's mass from HOIST on, the plant from
    LOCKED: the slack wire of the LOCK phase between carries less than either), the job's time to
    the tick's 20 ms."""
    assert [m.container for m in s.job_moves] == [r[0] for r in s.job_results]
    from_summary = sorted(v for m in s.job_moves for v in (m.pick_impact, m.set_down_impact))
    assert from_summary == pytest.approx(sorted(v for _, v in impacts), abs=1e-3)
    assert max(m.peak_load_factor for m in s.job_moves) == pytest.approx(ratio, rel=0.01)
    assert s.job_time == pytest.approx(done[-1] - s.job_moves[0].start, abs=0.05)
    assert s.winch_energy_hoist > 0.0 and s.winch_energy_lower > 0.0


@pytest.mark.parametrize("name", [UNLOAD, "job_load_3", pytest.param(YAWED, id="yawed")])
def test_the_job_moves_every_container_onto_its_target_within_the_jobs_bounds(name):
    """The job's bounds per container (within 3 cm and 1 deg of its target, impact <= 0.2
    m/s, peak tension <= 1.5 x the static load) and per job (the list within +-5 deg), headless
    (the graph runs the same ticks: tests/test_job_graph.py), with the spreader rotator turning
    each load onto its slot's yaw (``yawed``: boxes and slots 5-10 deg off the ship's axis, in the
    world and in the ship's frame); each box locked within the twistlocks' 1 deg of the spreader."""
    loop, rows, s, offsets = headless_job(name)
    assert loop.sim.yaw_plant is not None                          # the rotator is in the run
    impacts = _set_down_impacts(rows)
    rows_a = np.array([(r[0], r[2], r[3], r[4]) for r in rows])
    ratio = max(rows_a[rows_a[:, 3] == m, 2].max() / (m * 9.81) for m in np.unique(rows_a[:, 3]))
    done = [t for t, e in loop.fsm.events if e.endswith(" moved")]
    cycles = np.diff([0.0] + done)
    from loading_runs.profile import job_legs
    legs = job_legs(loop.scenario, loop.profile, loop.model_params)
    shortest = s.pump_cycle       # runs.summary.pump_shortest_cycle: each leg's crane motion at the pump's bound
    assert len(legs) == 2 * len(done)
    print("\n".join(s.lines()))
    _summary_is_the_plants(s, impacts, ratio, done)
    print(f"impacts {[(k, round(v, 3)) for k, v in impacts]} m/s; peak tension / static load {ratio:.3f}; peak list "
          f"{np.abs(rows_a[:, 1]).max():.2f} deg; cycle times {np.round(cycles, 1).tolist()} s (mean {cycles.mean():.1f} s); "
          f"the shortest cycle the pump allows for +-5 deg (the same cycle with every leg's crane motion at the pump's "
          f"lower bound) {shortest:.1f} s: ours {100 * (cycles.mean() / shortest - 1):+.1f} %")
    print("per box: " + "; ".join(f"{cid} {100 * math.hypot(ex, ey):.2f} cm, yaw {eyaw:+.4f} deg off its slot, "
                                   f"locked {offsets.get(cid, math.nan):+.4f} deg off the spreader"
                                   for cid, ex, ey, ez, eyaw in s.job_results))
    assert s.job_done
    for cid, ex, ey, ez, eyaw in s.job_results:
        assert math.hypot(ex, ey) <= LANDING_MAX and abs(eyaw) <= YAW_MAX, cid
        assert abs(offsets[cid]) <= YAW_MAX, cid
    assert len(impacts) == 2 * len(loop.scenario.job) and max(v for _, v in impacts) <= IMPACT_MAX
    assert ratio <= TENSION_FACTOR_MAX
    assert np.abs(rows_a[:, 1]).max() <= LIST_MAX
    # the job's pace: where the pumps set it, within 20 % of the shortest cycle they allow
    assert cycles.mean() <= (1.0 + CYCLE_OVER_PUMP_MAX) * shortest


@pytest.mark.parametrize("name", [UNLOAD, "job_load_3"])
def test_the_job_keeps_its_clearance_from_every_obstacle_and_from_itself(name):
    """Paths that clear obstacles and no collision (the minimum clearance printed),
    measured at every tick from the run's signals (runs.clearance_report): in the transports
    (every phase but the landing ones) the load, the wire and the links keep clearance.yaml's 1 m
    from every resting container, the quay and the hull with its deck; in the landing phases
    (WIRE_CONTROL, LOCK, HOIST, SET_DOWN, UNLOCK, HOIST_EMPTY: vertical over the slot) the target
    and its support are exempt and nothing else is touched (the slot's neighbour stands at the
    layout's 0.94 m gap, so 1 m cannot hold there); link-link, load-link and link-deck pairs never
    touch.  Tolerance: none on the bound; the sampled minimum less the allowance for the motion
    between ticks (half the largest step of any point, printed) must keep it."""
    from control_common.clearance import load_clearance_params
    _, _, s, _ = headless_job(name)
    c = s.clearance
    print("\n".join(c.lines()))
    required = load_clearance_params()["clearance"].clearance
    assert required == 1.0                       # clearance.yaml's figure
    assert c.samples >= len(headless_job(name)[1])       # every tick checked (the last one too)
    assert c.transport.distance - c.allowance >= required, c.transport
    assert c.landing.distance - c.allowance > 0.0, c.landing
    assert c.self_pair.distance - c.step > c.self_required, c.self_pair
    assert c.transport_ok and c.no_contact


def test_without_the_rotator_the_yawed_job_is_held_at_its_first_lock(tmp_path):
    """The same yawed job without ``rotator:``: the spreader (no yaw: the world's x axis) lands on
    C1, turned 6 deg on deck, and the twistlocks refuse it for the yaw (the ±1° rule on the
    spreader's yaw against the corner castings); the job holds after its lock timeout with the
    box still on deck, unlocked."""
    path = tmp_path / "no_rotator.yaml"
    path.write_text(Path(YAWED).read_text().replace("\nrotator: true\n", "\n"))
    sc = load_scenario(str(path))
    assert sc.rotator is None
    loop = ClosedLoop(sc)
    h = loop.sim_tick.handling
    refusals = []
    while loop.step() and loop.last_decision.state != "HOLD" and loop.sim.time < 120.0:
        if h.last.refused:
            refusals.append(h.last.reason)
    print(f"\nt = {loop.sim.time:.2f} s: {loop.last_decision.state}: {loop.last_decision.reason}; "
          f"the interlock: {refusals[-1] if refusals else None}")
    assert loop.last_decision.state == "HOLD" and "twistlocks are UNLOCKED, not LOCKED" in loop.last_decision.reason
    assert refusals and all("lock refused" in r and "yaw is 6." in r for r in refusals)
    assert h.hooked is None


def test_a_hold_in_the_loaded_transport_keeps_the_box_locked_and_the_crane_still_and_resume_completes(tmp_path):
    """HOLD 20 s into TRANSPORT_LOADED: the twistlocks stay LOCKED, the joints stop (every rate
    below 1e-3 rad/s from 1 s after the hold: the command is zero, the plant's joints are velocity
    sources), the container hangs; RESUME after 10 s and the job completes."""
    state = {"held_at": None, "resumed": False, "rates": []}

    def hook(loop):
        t, d = loop.fsm.fsm._last[0], loop.last_decision     # the tick's time as the FSM read it
        if d.state == "TRANSPORT_LOADED" and state["held_at"] is None and t - d.since > 20.0:
            loop.fsm.fsm.fsm.request_hold(t, "operator hold (test)")
            state["held_at"] = t
        if state["held_at"] is not None and not state["resumed"]:
            if t - state["held_at"] > 1.0:
                state["rates"].append((np.abs(loop.sim.joint_rates).max(), loop.sim_tick.handling.state.phase,
                                       loop.sim.hook_mass))
            if t - state["held_at"] > 10.0:
                ok, why = loop.fsm.resume()
                assert ok, why
                state["resumed"] = True
    loop, rows = run_rows(load_scenario(str(one_move(tmp_path))), hook)
    assert state["held_at"] is not None and state["resumed"]
    assert all(r < 1e-3 and phase == "LOCKED" and m > 6000.0 for r, phase, m in state["rates"])
    s = loop.summary()
    print("\n".join(s.lines()))
    # the plant's series the summary's metrics are checked against (as in the per-container bounds test)
    impacts = _set_down_impacts(rows)
    rows_a = np.array([(r[0], r[2], r[3], r[4]) for r in rows])
    ratio = max(rows_a[rows_a[:, 3] == m, 2].max() / (m * 9.81) for m in np.unique(rows_a[:, 3]))
    done = [t for t, e in loop.fsm.events if e.endswith(" moved")]
    _summary_is_the_plants(s, impacts, ratio, done)
    assert s.job_done


@pytest.mark.parametrize("edit, words", [
    (("container: C1, to:", "container: C9, to:"), "C9"),
    (("to: [-7.0, 10.5, 5.099, 0.0], frame: world", "to: [-17.0, 0.0, 0.0, 0.0], frame: ship"), "C2"),
    (("{id: C1, mass: 5000.0", "{id: C1, mass: 9000.0"), "9000"),
    (("to: [-7.0, 10.5, 5.099, 0.0]", "to: [-7.0, 40.0, 5.099, 0.0]"), "reach"),
])
def test_a_bad_job_is_refused_before_anything_moves_with_the_reason(tmp_path, edit, words):
    path = one_move(tmp_path)
    path.write_text(path.read_text().replace(*edit))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(str(path))
    print(exc.value)
    assert words in str(exc.value) and str(path) in str(exc.value)


def test_a_controller_lost_mid_hoist_holds_with_the_box_locked_and_resume_continues_the_hoist(tmp_path):
    """The supervisor's side of a dead controller in HOIST (the simulator's watchdog reports the
    lost input as a fault, as it does for a killed winch_node): HOLD naming it, every controller
    off, no twistlock request (the plant keeps a hanging box locked whatever is asked: the
    interlock's property tests); RESUME is refused while the fault stands and, once it is gone,
    continues the HOIST."""
    from fsm_node.job import HOIST
    from loading_runs.closed_loop import scenario_model_params
    from loading_runs.profile import resolve_profile, supervisor_tick

    sc = load_scenario(str(one_move(tmp_path)))
    p = scenario_model_params(sc)
    job = supervisor_tick(sc, resolve_profile(sc), p)
    job.phase, job.since, job.target = HOIST, 40.0, np.array([-10.0, 0.0, 9.95])
    kw = dict(tip=np.array([-10.0, 0.0, 25.0]), spreader=np.array([-10.0, 0.0, 12.0]), wire_tension=63765.0,
              eta=np.array([0.0, 0.0, 7.36, 0.0, 0.0, 0.0]), q=np.array(sc.joints), wire_length=8.0,
              poses=np.zeros((3, 3)), twistlocks="LOCKED")
    lost = ["winch commands (/winch/speed_cmd) stopped at t = 40.50 s, the simulator holds the actuators"]
    d = job.tick(40.52, faults=lost, **kw)
    assert d.state == "HOLD" and "winch commands" in d.reason
    assert not any(d.enabled.values()) and d.twistlock is None and d.hook_mass == pytest.approx(6500.0)
    assert job.tick(40.54, faults=lost, **kw).state == "HOLD"
    ok, why = job.resume()
    assert not ok and "fault persists" in why
    job.tick(40.56, **kw)                      # the node is back: its fault is gone
    ok, why = job.resume()
    assert ok, why
    d = job.tick(40.58, **kw)
    assert d.state == HOIST and d.wire_target == pytest.approx(sc.wire_length) and d.enabled["wire_control"]
