"""Safety under faults and bad input, without ROS: the plant's actuator limits,
the command watchdog, the FSM's fallback states and RESUME/ABORT, the fault checks on the
closed loop (unreachable target, a 10° roll limit), property-based bad input."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsm_node.config import load_fsm_files, load_fsm_params
from fsm_node.fsm import FsmInputs, LoadingFSM, State
from revolt_sim_node.lockstep import Lockstep
from revolt_model import ParameterError, Simulation, load_params
from loading_runs.scenario import ScenarioError, load_scenario

from helpers.fault_loop import Loop

PARAMS = load_params()
LIM = PARAMS.actuators
W = PARAMS.spreader.mass * PARAMS.environment.gravity
FAR = FsmInputs(tip_error=(3.0, -2.0, 1.0), spreader_clearance=12.0, wire_tension=W, spreader_weight=W)


def tip_z(sim) -> float:
    return float(sim.model.crane_tip(sim.joint_angles)[2])


# -- the plant's actuator model ------------------------------------------------------------------

def test_rates_beyond_the_actuator_limits_are_clamped_and_reported():
    sim = Simulation(PARAMS)
    cmd = sim.step_checked([1.0, -0.5, 0.1], -9.0)
    np.testing.assert_array_equal(cmd.joint_rates, [0.35, -0.35, 0.1])
    np.testing.assert_array_equal(sim.joint_rates, cmd.joint_rates)      # what was applied
    assert cmd.winch_speed == -LIM.winch_speed_max
    text = " | ".join(i.message for i in cmd.issues)
    assert "slew rate 1 rad/s clamped to 0.35" in text and "luff rate -0.5" in text and "winch speed -9" in text
    assert "knuckle" not in text


@pytest.mark.parametrize("joint, rate", [(1, 0.3), (1, -0.3), (2, 0.3), (2, -0.3)])
def test_luff_and_knuckle_stop_at_their_ranges(joint, rate):
    q0 = [math.pi, 0.66, -1.0]
    rng = (LIM.luff_range, LIM.knuckle_range)[joint - 1]
    edge = rng[1] if rate > 0 else rng[0]
    q0[joint] = edge - math.copysign(0.05, rate)          # 0.05 rad inside the range
    if joint == 1 and rate < 0:
        q0[2] = -0.1                                      # jib nearly straight: keeps the tip off the deck
    sim = Simulation(PARAMS, joints=q0, fixed_ship=True)
    qd = np.zeros(3)
    qd[joint] = rate
    kinds = set()
    for _ in range(50):                                   # 1 s: would move 0.3 rad
        kinds |= {i.kind for i in sim.step_checked(qd, 0.0).issues}
    assert "joint_limit" in kinds
    # exact stop at the edge, to round-off (the last tick is cut to land on it)
    assert sim.joint_angles[joint] == pytest.approx(edge, abs=1e-12)


def test_the_jib_does_not_go_through_the_deck():
    # luff 0, knuckle bent so the tip is 2 m above the deck, then fold the jib down
    k = math.asin((2.0 - PARAMS.crane.h) / PARAMS.crane.L2)
    sim = Simulation(PARAMS, joints=(math.pi, 0.0, k), fixed_ship=True)
    messages = []
    for _ in range(100):
        messages += [i.message for i in sim.step_checked([0.0, -0.05, -0.3], 0.0).issues if i.kind == "deck"]
    # one-tick linear look-ahead: the curvature of z(q) over one 20 ms tick leaves < 1 mm
    assert tip_z(sim) >= LIM.tip_deck_clearance - 1e-3
    assert messages and "below the clearance 1.000 m" in messages[0]


def test_the_winch_stops_at_the_shortest_wire():
    sim = Simulation(PARAMS, fixed_ship=True)
    for _ in range(200):                                  # 4 s at -2 m/s would haul in 8 m of 5 m
        sim.step_checked((0.0, 0.0, 0.0), -2.0)
    assert sim.wire_length == pytest.approx(LIM.wire_length_min, abs=1e-9)


def test_limits_need_an_ordered_range(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("actuators:\n  luff_range: {value: [1.0, 0.5], unit: rad, source: test}\n")
    with pytest.raises(ParameterError, match="actuators.luff_range must be \\[min, max\\]"):
        load_params(path)


_bad_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1e300, -1e300, 0.0]))
_command = st.one_of(st.lists(_bad_float, min_size=0, max_size=5), _bad_float, st.none(), st.text(max_size=3),
                     st.lists(st.lists(_bad_float, min_size=3, max_size=3), min_size=1, max_size=2))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rates=_command, winch=_command)
def test_any_command_gives_a_finite_state_within_the_limits(rates, winch):
    """NaN, inf, huge, negative, wrongly sized or non-numeric commands: never an exception,
    never a NaN in the state; what is applied is within every limit."""
    sim = Simulation(PARAMS, joints=(math.pi, 1.35, -0.05))       # near the luff and knuckle limits
    for _ in range(3):
        cmd = sim.step_checked(rates, winch)
        assert np.all(np.isfinite(sim.state))
        assert np.all(np.abs(cmd.joint_rates) <= np.asarray(LIM.joint_rate_max))
        assert abs(cmd.winch_speed) <= LIM.winch_speed_max
        q = sim.joint_angles
        assert LIM.luff_range[0] <= q[1] <= LIM.luff_range[1] + 1e-12
        assert LIM.knuckle_range[0] <= q[2] <= LIM.knuckle_range[1] + 1e-12
        assert sim.wire_length >= LIM.wire_length_min - 1e-12
        for issue in cmd.issues:
            assert issue.message and issue.kind


@settings(max_examples=60, deadline=None)
@given(key=st.sampled_from(["winch_speed_max", "tip_deck_clearance", "wire_length_min"]),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4), st.none()))
def test_bad_limit_parameters_are_clear_errors(tmp_path_factory, key, value):
    path = tmp_path_factory.mktemp("p") / "o.yaml"
    import yaml
    path.write_text(yaml.safe_dump({"actuators": {key: {"value": value, "unit": "x", "source": "test"}}}))
    try:
        p = load_params(path)
    except ParameterError as exc:
        assert f"actuators.{key}" in str(exc) and str(path) in str(exc)
    else:
        v = getattr(p.actuators, key)
        assert math.isfinite(v) and v >= 0.0


@settings(max_examples=60, deadline=None)
@given(target=st.lists(_bad_float, min_size=0, max_size=4))
def test_scenario_targets_are_checked(target):
    try:
        s = load_scenario("integrated", target=target)
    except ScenarioError as exc:
        assert "--target must be 3 finite numbers" in str(exc)
    else:
        assert len(s.target) == 3 and all(math.isfinite(v) for v in s.target)


# -- command watchdog (pure lockstep bookkeeping) ----------------------------------------------------

def test_watchdog_holds_the_last_command_then_declares_the_input_lost_and_revives_it():
    ls = Lockstep(20_000_000, ("crane", "winch"), watchdog_ticks=3)
    ls.receive("crane", 0, "c0")
    ls.receive("winch", 0, "w0")
    assert ls.advance() == {"crane": "c0", "winch": "w0"}
    ls.receive("winch", ls.stamp_ns, "w1")
    assert not ls.ready()                                   # still waiting for the crane
    assert ls.advance(count_late=True) == {"crane": "c0", "winch": "w1"}   # timeout: last value held
    assert ls.live() == ["winch"]
    ls.receive("winch", ls.stamp_ns, "w2")
    assert ls.ready()                                       # a missing input is no longer waited for
    assert ls.advance()["crane"] == "c0"
    ls.receive("winch", ls.stamp_ns, "w3")
    held = ls.advance()
    assert held["crane"] is None and ls.lost() == ["crane"]   # 3 misses: the simulator holds it
    assert ls.events == [("crane", "lost", 3)]
    ls.receive("crane", ls.stamp_ns - 20_000_000, "late")     # a restarted node, one tick behind
    assert ls.lost() == [] and ls.events[-1] == ("crane", "resumed", 4)
    assert not ls.ready()                                   # waited for again from now on
    with pytest.raises(ValueError, match="watchdog_ticks must be >= 1"):
        Lockstep(20_000_000, ("crane",), watchdog_ticks=0)


def test_with_every_input_missing_ticks_wait_for_the_timeout():
    ls = Lockstep(20_000_000, ("crane",), watchdog_ticks=1)
    ls.advance(count_late=True)
    assert ls.lost() == ["crane"] and not ls.ready()


# -- FSM fallback states --------------------------------------------------------------------------

def _transporting():
    fsm = LoadingFSM(load_fsm_params())
    fsm.update(0.0, dataclasses.replace(FAR, start=True))
    return fsm


def test_resume_continues_the_held_state_and_is_refused_while_a_fault_persists():
    fsm = _transporting()
    assert fsm.request_hold(3.0, "crane commands stopped") is State.HOLD
    assert fsm.resume(4.0, ["crane commands stopped"]) == (False, "cannot resume, fault persists: crane commands stopped")
    assert fsm.state is State.HOLD
    ok, msg = fsm.resume(5.0)
    assert ok and fsm.state is State.CRANE_TRANSPORT and fsm.state_since == 5.0   # re-planned from here
    assert "resumed in CRANE_TRANSPORT after hold: crane commands stopped" in msg
    assert fsm.resume(6.0) == (False, "nothing to resume: the FSM is in CRANE_TRANSPORT, not HOLD")


def test_abort_stays_until_a_new_target():
    fsm = _transporting()
    fsm.request_hold(1.0, "x")
    assert fsm.abort(2.0)[0] and fsm.state is State.ABORTED
    assert fsm.resume(3.0)[0] is False
    assert fsm.update(4.0, FAR) is State.ABORTED
    assert fsm.update(5.0, dataclasses.replace(FAR, start=True)) is State.CRANE_TRANSPORT


@pytest.mark.parametrize("action, expect", [("proceed", State.WIRE_CONTROL), ("hold", State.HOLD)])
def test_unsettled_sway_at_t_max_proceeds_or_holds(action, expect):
    p = dataclasses.replace(load_fsm_params(), sway_timeout_action=action)
    fsm = LoadingFSM(p)
    fsm.start_in(0.0, State.SWAY_COMPENSATION, "test")
    assert fsm.update(p.sway_time_max, dataclasses.replace(FAR, sway=0.3)) is expect
    assert "sway 0.300 m not settled (tolerance 0.100 m)" in fsm.reason
    settled = LoadingFSM(p)
    settled.start_in(0.0, State.SWAY_COMPENSATION, "test")
    assert settled.update(p.sway_time_max, dataclasses.replace(FAR, sway=0.05)) is State.WIRE_CONTROL


def test_safety_defaults_are_documented_and_checked():
    s = load_fsm_files()["safety"]
    assert math.degrees(s.roll_limit) == pytest.approx(20.0)   # fsm.yaml explains why not 10°
    with pytest.raises(ValueError, match="safety.roll_limit"):
        dataclasses.replace(s, roll_limit=-1.0)


# -- the closed loop (same tick code as the node graph) ------------------------------------------------

def test_unreachable_target_holds_with_the_distance_and_nothing_moves():
    loop = Loop(target=(0.0, 60.0, 7.69))          # 60 m abeam: the crane reaches ~25 m
    q0, L0 = loop.sim.joint_angles, loop.sim.wire_length
    states = {loop.step().state for _ in range(250)}   # 5 s
    assert states == {"HOLD"}
    reason = loop.fsm.fsm.reason
    assert "target unreachable" in reason and "m beyond the crane's reach" in reason
    shortfall = float(reason.split(" m beyond")[0].split()[-1])
    assert 10.0 < shortfall < 40.0                  # the distance out of reach is reported, in m
    np.testing.assert_array_equal(loop.sim.joint_angles, q0)
    assert loop.sim.wire_length == L0
    assert loop.fsm.resume()[0] is False            # still unreachable: RESUME refused


@pytest.mark.slow      # up to 40 s of the integrated job (~2-5 s)
def test_a_10_degree_roll_limit_holds_the_nominal_job_on_this_plant():
    """fsm.yaml's choice of 20°: with 10° the nominal integrated job holds as the
    crane swings out and the ship heels (this plant heels 12.6° steady)."""
    loop = Loop(roll_limit=math.radians(10.0))
    for _ in range(int(40.0 / 0.02)):
        d = loop.step()
        if d.state == "HOLD":
            break
    assert d.state == "HOLD" and "roll -10.0" in d.reason and "beyond the limit 10.00 deg" in d.reason
    t_hold = loop.sim.time
    q = loop.sim.joint_angles
    for _ in range(50):
        loop.step()
    np.testing.assert_array_equal(loop.sim.joint_angles, q)          # HOLD: joints stopped
    assert 5.0 < t_hold < 30.0


@pytest.mark.slow
@settings(max_examples=50, deadline=None)
@given(tip=st.lists(_bad_float, min_size=3, max_size=3), spreader=st.lists(_bad_float, min_size=3, max_size=3),
       tension=_bad_float, roll=_bad_float, target=st.lists(_bad_float, min_size=3, max_size=3))
def test_the_fsm_holds_with_a_reason_on_any_bad_measurement(tip, spreader, tension, roll, target):
    loop = Loop()
    loop.step()                                   # CRANE_TRANSPORT
    eta = loop.sim.ship_pose
    eta[3] = roll
    d = loop.fsm.tick(loop.sim.time, tip=tip, spreader=spreader, wire_tension=tension, target=target, eta=eta,
                      q=loop.sim.joint_angles, wire_length=loop.sim.wire_length)
    bad = not all(math.isfinite(v) for v in [*tip, *spreader, tension, roll, *target])
    if bad:
        assert d.state == "HOLD" and "non-finite" in d.reason
    assert d.state in {s.value for s in State}
    if d.state == "HOLD":
        assert d.reason.startswith("hold: ")
        assert not any(d.enabled.values())
