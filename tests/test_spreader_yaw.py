"""Spreader yaw, its rotator and the yaw controller.

The plant (revolt_model/spreader_yaw.py) alone for the fast checks, the yaw being
decoupled from the pendulum; the Simulation with the ship yawing for the integration and the
message path (/spreader/odom's yaw, the rotator's torque in /crane/joint_rate_cmd).
"""
import math

import numpy as np
import pytest

from crane_control_node.spreader_yaw_control import (SpreaderYawController, load_inertia,
                                                     load_spreader_yaw_control_params, slot_world_yaw)
from msgs_py import topics as T
from msgs_py.codecs import decode_joint_state, decode_odometry, decode_rotator_torque, encode_joint_rate_cmd
from revolt_model import Simulation, load_params
from revolt_model.spreader_yaw import SpreaderYaw, SpreaderYawParams, box_yaw_inertia
from revolt_model.twistlocks import LOCKING, Twistlocks, TwistlockState, sense

DT = 0.02
P = load_params()
SIZE_20FT = (6.058, 2.438, 2.591)       # ISO 668 1CC, m (written out: the test's own figures)
STEP = math.radians(30.0)
BAND = math.radians(1.0)                # the twistlocks' ±1° (model.yaml twistlocks.yaw_tolerance)


def plant(payload_mass=0.0, **overrides):
    params = P.spreader_yaw if not overrides else SpreaderYawParams(**{**P.spreader_yaw.__dict__, **overrides})
    y = SpreaderYaw(params, P.spreader, P.wind_loads.air_density, DT)
    if payload_mass:
        y.attach_payload(payload_mass, *SIZE_20FT)
    return y


def closed_loop(payload_mass, yaw_ref, frame="world", ship_rate=0.0, seconds=20.0):
    """The controller on the plant, the ship (and so the hook block, the slew held) yawing at
    ``ship_rate``; returns times, errors (rad, modulo a half turn), torques (N m), yaws."""
    y = plant(payload_mass)
    ctl = SpreaderYawController.for_model(P)
    inertia = load_inertia(P, payload_mass)
    ts, errs, torques, yaws = [], [], [], []
    for k in range(int(round(seconds / DT))):
        ship_yaw = ship_rate * k * DT
        eta, nu = (0, 0, 0, 0, 0, ship_yaw), (0, 0, 0, 0, 0, ship_rate)
        ref, rate_ref = slot_world_yaw(yaw_ref, frame, eta, nu)
        cmd = ctl.update(ref, rate_ref, y.yaw, y.rate, inertia)
        assert abs(cmd.torque) <= ctl.torque_max
        y.advance(cmd.torque, ship_rate * (k + 1) * DT)
        ts.append((k + 1) * DT)
        ref_end, _ = slot_world_yaw(yaw_ref, frame, (0, 0, 0, 0, 0, ship_rate * (k + 1) * DT), nu)
        errs.append(math.remainder(ref_end - y.yaw, math.pi))
        torques.append(y.torque)
        yaws.append(y.yaw)
    return np.array(ts), np.array(errs), np.array(torques), np.array(yaws)


def settling_time(ts, errs, band=BAND):
    """The last time the error is outside ±band (the run must end inside it)."""
    out = np.nonzero(np.abs(errs) > band)[0]
    assert abs(errs[-1]) <= band, f"never settled: final error {math.degrees(errs[-1]):.2f} deg"
    return 0.0 if out.size == 0 else float(ts[out[-1]])


# -- the plant ---------------------------------------------------------------------------------

def test_yaw_inertia_of_the_spreader_and_a_container():
    """I = m (a² + b²) / 12 about the vertical axis, a, b the plan; the container's adds and goes."""
    y = plant()
    spreader = 1500.0 * (6.096 ** 2 + 2.4384 ** 2) / 12.0        # model.yaml spreader: F.2's 20 ft box
    assert y.inertia == pytest.approx(spreader, rel=1e-12)
    # the rounded box (2.44 x 6.10 m) differs by 0.13 %
    assert box_yaw_inertia(1500.0, 6.10, 2.44) == pytest.approx(spreader, rel=2e-3)
    container = 5000.0 * (6.058 ** 2 + 2.438 ** 2) / 12.0
    assert y.attach_payload(5000.0, *SIZE_20FT) == pytest.approx(container, rel=1e-12)
    assert y.inertia == pytest.approx(spreader + container, rel=1e-12)
    print(f"\nI_zz spreader {spreader:.0f} kg m^2, 5 t container {container:.0f}, together {y.inertia:.0f} "
          f"({y.inertia / spreader:.2f} x)")
    with pytest.raises(ValueError, match="already attached"):
        y.attach_payload(5000.0, *SIZE_20FT)
    y.detach_payload()
    assert y.inertia == pytest.approx(spreader, rel=1e-12)
    # a turning spreader picking up a still box shares its angular momentum: I r is conserved
    y.rate = 0.1
    y.attach_payload(5000.0, *SIZE_20FT)
    assert y.inertia * y.rate == pytest.approx(spreader * 0.1, rel=1e-12)
    y.detach_payload()
    assert y.rate == pytest.approx(0.1 * spreader / (spreader + container), rel=1e-12)


@pytest.mark.slow      # RK4 at 0.1 ms over 4 s as the reference (~3-9 s)
def test_the_exact_tick_agrees_with_a_fine_rk4():
    """advance() (the augmented system's matrix exponential) against RK4 at h = 0.1 ms on the
    same equations (derivative()): a torque schedule through the limit, the hook turning, a
    swivel stiffness and the container.  RK4's own error at that step is ~1e-13 rad here, so
    1e-9 rad over 4 s is all discretisation error of advance() (none expected but round-off)."""
    y = plant(5000.0, swivel_stiffness=300.0)
    y.rest_offset = 0.05
    x = np.array([y.yaw, y.rate, y.torque, y.hook])
    h, n = 1e-4, int(round(DT / 1e-4))
    for k in range(200):
        cmd = 3000.0 * math.sin(0.9 * k * DT) - 500.0     # beyond the 2 kN m limit at times
        hook_rate = 0.05 * math.cos(0.3 * k * DT)
        for _ in range(n):
            k1 = y.derivative(x, cmd, hook_rate)
            k2 = y.derivative(x + 0.5 * h * k1, cmd, hook_rate)
            k3 = y.derivative(x + 0.5 * h * k2, cmd, hook_rate)
            k4 = y.derivative(x + h * k3, cmd, hook_rate)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        y.advance(cmd, y.hook + hook_rate * DT)
    assert abs(y.yaw) > 0.1 and abs(y.torque) > 100.0       # it did move
    assert y.yaw == pytest.approx(x[0], abs=1e-9)
    assert y.rate == pytest.approx(x[1], abs=1e-9)
    assert y.torque == pytest.approx(x[2], abs=1e-6)


def test_the_rotator_lags_by_its_time_constant_and_keeps_its_limit():
    y = plant()
    p = P.spreader_yaw
    n_tau = int(round(p.rotator_time_constant / DT))
    seen = []
    for _ in range(10 * n_tau):
        y.advance(5.0 * p.rotator_torque_max, 0.0)           # 2.5x the limit: clamped
        seen.append(y.torque)
    # the first-order lag: 1 - e^-1 of the (clamped) command after one time constant
    assert seen[n_tau - 1] == pytest.approx(p.rotator_torque_max * (1.0 - math.exp(-1.0)), rel=1e-9)
    assert max(seen) <= p.rotator_torque_max
    assert seen[-1] == pytest.approx(p.rotator_torque_max, rel=1e-4)


def test_a_free_load_keeps_its_world_yaw_while_the_hook_turns():
    """On the swivel (no stiffness) the hook block turning with the ship at 1.15 deg/s for 20 s
    (23 deg) turns the empty spreader only through the bearing's drag c_b: r_s ≤ (c_b / I) ∫ (ψ̇_h − r_s)
    gives |Δψ_s| ≤ (c_b / I) ∫₀ᵀ |ψ_h − ψ_h(0)| dt = c_b r T² / (2 I) = 0.85 deg, the tolerance.  A
    stiff swivel (1e5 N m/rad: what a wire without a swivel would be) makes it follow: the check
    could fail."""
    rate, seconds = 0.02, 20.0
    bound = P.spreader_yaw.swivel_damping * rate * seconds ** 2 / (2 * plant().inertia)
    for stiffness, follows in ((0.0, False), (1e5, True)):
        y = plant(swivel_stiffness=stiffness)
        for k in range(int(seconds / DT)):
            y.advance(0.0, rate * (k + 1) * DT)
        hook = rate * seconds
        assert y.hook == pytest.approx(hook, rel=1e-12)
        if follows:
            assert y.yaw == pytest.approx(hook, abs=math.radians(0.5))
        else:
            print(f"\nhook turned {math.degrees(hook):.1f} deg, free spreader {math.degrees(y.yaw):.3f} deg "
                  f"(bound {math.degrees(bound):.3f} deg)")
            assert 0.0 < y.yaw <= bound


# -- the controller --------------------------------------------------------------------------------

def test_controller_parameters_and_the_half_turn():
    p = load_spreader_yaw_control_params()
    ctl = SpreaderYawController.for_model(P, p)
    assert ctl.torque_max == P.spreader_yaw.rotator_torque_max
    I = load_inertia(P)
    # 180 deg + 0.1 rad away is 0.1 rad away: the container is symmetric under a half turn
    assert ctl.update(math.pi + 0.1, 0.0, 0.0, 0.0, I).error == pytest.approx(0.1, abs=1e-12)
    assert ctl.update(math.pi - 0.1, 0.0, 0.0, 0.0, I).error == pytest.approx(-0.1, abs=1e-12)
    kp, kd = ctl.gains(I)
    assert kp == pytest.approx(I * p.rate_gain * p.position_gain) and kd == pytest.approx(I * p.rate_gain)
    # small errors: a PD on the world error (below the braking curve and the limit)
    e, r = 1e-3, 2e-4
    assert ctl.update(e, 0.0, 0.0, r, I).torque == pytest.approx(kp * e - kd * r, rel=1e-12)


def test_a_30_degree_step_settles_within_1_degree_while_the_ship_yaws():
    """A quay slot 30 deg from the spreader's yaw, the ship (and the hook block) yawing at
    1.15 deg/s throughout: the load settles within the twistlocks' ±1 deg and stays, the torque
    never beyond the limit; a deck slot (turning with the ship) is tracked within the band."""
    tmax = P.spreader_yaw.rotator_torque_max
    ts, errs, torques, _ = closed_loop(0.0, STEP, "world", ship_rate=0.02)
    t_s = settling_time(ts, errs)
    print(f"\n30 deg step, quay slot, empty spreader: settles within 1 deg in {t_s:.2f} s, "
          f"peak torque {np.abs(torques).max():.0f} N m (limit {tmax:.0f}), "
          f"final error {math.degrees(errs[-1]):.4f} deg")
    assert t_s < 6.0                                   # the yaml's design: ~2.6 s
    assert np.abs(torques).max() <= tmax
    assert np.abs(errs[ts > t_s]).max() <= BAND
    ts, errs, _, yaws = closed_loop(0.0, STEP, "ship", ship_rate=0.02)
    t_s = settling_time(ts, errs)
    print(f"deck slot: settles in {t_s:.2f} s, then tracks the yawing deck within "
          f"{math.degrees(np.abs(errs[ts > t_s + 2.0]).max()):.4f} deg")
    assert np.abs(errs[ts > t_s]).max() <= BAND
    assert yaws[-1] == pytest.approx(STEP + 0.02 * ts[-1], abs=BAND)   # it turned with the deck


def test_a_5_t_container_turns_slower_as_its_inertia_says():
    """Same law, gains scaled with I: the small-signal response is the same, the torque limit
    makes the loaded turn slower.  Physics: no load enters ±1 deg sooner than the torque limit
    allows from rest, √(2 (30° − 1°) I / τ_max); in the torque-limited regime the time grows as
    √I, so the loaded / empty ratio lies in (1, √(I_loaded / I_empty)] (+2 %: one tick in 2.6 s)."""
    tmax = P.spreader_yaw.rotator_torque_max
    out = {}
    for mass in (0.0, 5000.0):
        I = load_inertia(P, mass)
        assert I == pytest.approx(plant(mass).inertia, rel=1e-12)       # the controller knows the plant's
        ts, errs, torques, _ = closed_loop(mass, STEP)
        t_s = settling_time(ts, errs)
        t_min = math.sqrt(2.0 * (STEP - BAND) * I / tmax)
        overshoot = max(0.0, -float(errs.min()))
        print(f"\n{mass / 1000:.0f} t container: I = {I:.0f} kg m^2, settles within 1 deg in {t_s:.2f} s "
              f"(torque-limited bound {t_min:.2f} s), overshoot {math.degrees(overshoot):.3f} deg, "
              f"peak torque {np.abs(torques).max():.0f} N m")
        assert t_s >= t_min
        assert np.abs(torques).max() <= tmax
        out[mass] = (I, t_s)
    (I0, t0), (I5, t5) = out[0.0], out[5000.0]
    print(f"ratio {t5 / t0:.2f} (sqrt of the inertia ratio {math.sqrt(I5 / I0):.2f})")
    assert 1.0 < t5 / t0 <= 1.02 * math.sqrt(I5 / I0)


def test_the_twistlocks_yaw_alignment_is_reached():
    """A container lying at 210 deg (half-turn symmetric: 30 deg) on the quay; the landed, centred,
    slack spreader at 0 deg is refused for its yaw, the controller turns it (the short way, 30
    deg, not 210) and the interlock then starts locking."""
    locks = Twistlocks(P.twistlocks)
    box_yaw = math.radians(210.0)

    def request(yaw):
        s = sense(P.twistlocks, "C1", (0.0, 20.0, 7.69), yaw, (0.0, 20.0, 7.69), box_yaw, 0.0, True)
        return locks.update(TwistlockState(), 10.0, "lock", s)

    before = request(0.0)
    assert before.refused and "yaw" in before.reason
    ts, errs, _, yaws = closed_loop(5000.0, box_yaw, seconds=15.0)
    assert abs(yaws[-1]) < math.radians(31.0)            # turned the short way
    after = request(yaws[-1])
    print(f"\nyaw error after {ts[-1]:.0f} s: {math.degrees(errs[-1]):.3f} deg: {after.reason}")
    assert not after.refused and after.state.phase == LOCKING


# -- the Simulation and the messages --------------------------------------------------------------

def test_a_run_without_the_rotator_is_what_it_was():
    """No yaw, a torque refused before anything moves, the three-joint command byte for byte."""
    assert encode_joint_rate_cmd(1.0, (0.1, 0.2, 0.3)) == encode_joint_rate_cmd(1.0, (0.1, 0.2, 0.3), None)
    assert decode_rotator_torque(encode_joint_rate_cmd(1.0, (0.1, 0.2, 0.3))) is None
    data = encode_joint_rate_cmd(1.0, (0.1, 0.2, 0.3), 1234.5)
    assert decode_rotator_torque(data) == 1234.5
    assert decode_joint_state(data, T.CRANE_JOINTS).velocity.tolist() == [0.1, 0.2, 0.3]


def test_an_untrusted_torque_command_is_held_or_clamped():
    """step_checked: a non-finite or non-scalar torque is held at 0 (``invalid``), one beyond the
    limit clamped (``torque_clamped``); step() itself refuses a bad one before anything moves."""
    sim = Simulation(rotator=True)
    limit = sim.params.spreader_yaw.rotator_torque_max
    for value, kind, applied in ((float("nan"), "invalid", 0.0), ([1.0, 2.0], "invalid", 0.0),
                                 (3.0 * limit, "torque_clamped", limit), (-3.0 * limit, "torque_clamped", -limit)):
        before = sim.rotator_torque
        cmd = sim.step_checked(rotator_torque=value)
        assert [i.kind for i in cmd.issues] == [kind]
        lag = math.exp(-DT / sim.params.spreader_yaw.rotator_time_constant)
        assert sim.rotator_torque == pytest.approx(applied + (before - applied) * lag, rel=1e-9, abs=1e-9)
    with pytest.raises(ValueError, match="rotator_torque"):
        sim.step(rotator_torque=float("inf"))
    assert sim.tick == 4


def test_the_simulation_holds_the_world_yaw_through_the_messages():
    """Simulation(rotator=True), the ship yawing at 0.02 rad/s: free for 4 s the spreader keeps its
    world yaw (within the swivel-drag bound of the plant test, (c_b / I) ∫ |ψ_h − ψ_h(0)| dt from
    the run's hook, 0.034 deg) while the ship turns 4.6 deg; then the controller, fed from /spreader/odom's bytes and commanding through
    /crane/joint_rate_cmd's fourth name, turns it 30 deg onto a quay slot within 1 deg; without
    the rotator the same Simulation has no yaw and refuses a torque."""
    from revolt_sim_node.sim_tick import SimTick

    class Calm:
        target, excitation, containers = (0.0, 20.0, 7.69), False, ()

        def ship_wrench(self, t):
            return np.zeros(6)

        def spreader_force(self, t):
            return np.zeros(3)

    plain = Simulation(ship_twist=(0, 0, 0, 0, 0, 0.02))
    with pytest.raises(ValueError, match="without the rotator"):
        plain.step(rotator_torque=10.0)
    assert plain.tick == 0 and plain.spreader_yaw == 0.0
    odom = dict(SimTick(plain, Calm()).state_messages())[T.SPREADER_ODOM]
    assert decode_odometry(odom).rpy.tolist() == [0.0, 0.0, 0.0]

    sim = Simulation(ship_twist=(0, 0, 0, 0, 0, 0.02), rotator=True)
    tick = SimTick(sim, Calm())
    ctl = SpreaderYawController.for_model(sim.params)
    yaw0, ship0 = sim.spreader_yaw, sim.ship_pose[5]
    ref = yaw0 + STEP
    errs, control_from = [], 4.0
    hook0, hook_integral = sim.yaw_plant.hook, 0.0
    for k in range(int(12.0 / DT)):
        msgs = dict(tick.state_messages())
        spreader = decode_odometry(msgs[T.SPREADER_ODOM])
        torque = 0.0
        if sim.time >= control_from - 1e-9:
            torque = ctl.update(ref, 0.0, spreader.rpy[2], spreader.angular[2], load_inertia(sim.params)).torque
        cmd = encode_joint_rate_cmd(sim.time, (0.0, 0.0, 0.0), torque)
        before = sim.yaw_plant.hook - hook0
        tick.step(decode_joint_state(cmd, T.CRANE_JOINTS).velocity, 0.0, rotator_torque=decode_rotator_torque(cmd))
        hook_integral += 0.5 * DT * (abs(before) + abs(sim.yaw_plant.hook - hook0))   # exact: linear in a tick
        if abs(sim.time - control_from) < 1e-9:
            ship_turn = sim.ship_pose[5] - ship0
            bound = sim.params.spreader_yaw.swivel_damping * hook_integral / sim.yaw_plant.inertia
            print(f"\nfree: ship turned {math.degrees(ship_turn):.2f} deg, hook {math.degrees(sim.yaw_plant.hook - hook0):.2f}"
                  f" deg, spreader {math.degrees(sim.spreader_yaw - yaw0):.4f} deg (bound {math.degrees(bound):.4f})")
            assert ship_turn > math.radians(4.0)
            assert abs(sim.spreader_yaw - yaw0) <= bound
        errs.append(math.remainder(ref - sim.spreader_yaw, math.pi))
    ts = (np.arange(len(errs)) + 1) * DT
    t_s = settling_time(ts, np.array(errs)) - control_from
    print(f"step of 30 deg in the Simulation settles within 1 deg {t_s:.2f} s after the controller starts")
    assert 0.0 < t_s < 6.0
    assert abs(sim.rotator_torque) <= sim.params.spreader_yaw.rotator_torque_max
    # the markers draw the spreader's box at its yaw (identity without the rotator)
    from revolt_sim_node.visualization import scene
    box = next(b for b in scene(sim) if b.ns == "spreader")
    assert box.quaternion == pytest.approx((0.0, 0.0, math.sin(0.5 * sim.spreader_yaw), math.cos(0.5 * sim.spreader_yaw)))
    assert next(b for b in scene(plain) if b.ns == "spreader").quaternion == (0.0, 0.0, 0.0, 1.0)
