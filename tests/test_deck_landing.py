"""Landing on and lifting off a moving deck, the pure parts (fsm_node.landing, the winch's ramp and
relative heave compensation): property tests that the supervisor never starts the final drop
outside a predicted window, never asks the pins to lock a misaligned load and never releases a
hanging one; the window search, EN 13852-1's lift-off speed, the winch's constant-speed drop."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsm_node.config import load_fsm_files
from fsm_node.landing import DROP, HOVER, DeckLanding, drop_window, liftoff_speed, twistlock_request

P = load_fsm_files()["landing"]
SLACK = load_fsm_files()["fsm"].slack_tension_fraction


class FakeDeck:
    """A DeckMotion stand-in: each window() call answers the next of ``answers`` and records it."""

    def __init__(self, answers):
        self.answers = list(answers)
        self.calls = []

    def window(self, r_body, duration):
        ok = self.answers.pop(0) if self.answers else False
        self.calls.append(ok)
        return ok, "fake window" if ok else "fake: no window", None


errors = st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(-0.05, 1.2))


@pytest.mark.slow       # 300 examples of up to 80 landing ticks (~5 s); make test runs it
@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(errors, st.booleans()), min_size=1, max_size=80))
def test_the_final_drop_starts_only_in_a_window_the_forecast_predicted(steps):
    """Whatever the measured errors and whichever forecasts find a window: every tick on which the
    landing enters DROP asked the forecast on that tick and got a window."""
    landing = DeckLanding(P, 0.0)
    deck = FakeDeck([ok for _, ok in steps])
    t = 0.0
    for err, _ in steps:
        t += P.forecast_interval           # a forecast may be asked every tick of this walk
        before, asked = landing.phase, len(deck.calls)
        cmd = landing.step(t, err, deck, np.zeros(3))
        if cmd.phase == DROP and before != DROP:
            assert len(deck.calls) == asked + 1 and deck.calls[-1] is True
            assert cmd.winch_speed == P.drop_speed and cmd.standoff is None
        if cmd.phase != DROP:
            assert cmd.winch_speed is None


def test_no_window_within_the_wait_holds_with_the_reason_instead_of_landing():
    landing = DeckLanding(P, 0.0)
    deck = FakeDeck([])
    t, cmd = 0.0, None
    while t < P.max_wait + 1.0:
        t += 0.02
        cmd = landing.step(t, (0.0, 0.0, P.standoff), deck, np.zeros(3))
        assert cmd.phase != DROP
        if cmd.hold:
            break
    assert cmd.hold and "no quiet window" in cmd.hold and "fake: no window" in cmd.hold
    assert t >= P.max_wait


def test_a_load_off_the_target_in_the_drop_lifts_back_to_the_hover():
    landing = DeckLanding(P, 0.0)
    deck = FakeDeck([True, True])
    landing.step(0.0, (0.0, 0.0, P.standoff), deck, np.zeros(3))          # APPROACH -> HOVER (no rate yet)
    landing.step(P.forecast_interval, (0.0, 0.0, P.standoff), deck, np.zeros(3))   # aligned and still: DROP
    assert landing.phase == DROP
    cmd = landing.step(P.forecast_interval + 0.02, (P.abort_offset + 0.01, 0.0, 0.3), deck, np.zeros(3))
    assert landing.phase == HOVER and cmd.standoff == P.standoff and cmd.winch_speed is None


@pytest.mark.parametrize("offset", [0.5 * (P.abort_offset + P.guided_abort_offset), P.guided_abort_offset + 0.005])
def test_over_a_guided_target_the_drop_goes_on_within_the_guides_reach_and_only_there(offset):
    """Over a box's top (the spreader's flippers) a drift beyond the bare target's abort offset but
    within the guides' is left to the lead-in; beyond it the load still lifts back to the hover."""
    landing = DeckLanding(P, 0.0, guided=True)
    deck = FakeDeck([True, True])
    landing.step(0.0, (0.0, 0.0, P.standoff), deck, np.zeros(3))
    landing.step(P.forecast_interval, (0.0, 0.0, P.standoff), deck, np.zeros(3))
    assert landing.phase == DROP
    cmd = landing.step(P.forecast_interval + 0.02, (offset, 0.0, 0.3), deck, np.zeros(3))
    within = offset <= P.guided_abort_offset
    assert landing.phase == (DROP if within else HOVER)
    assert cmd.winch_speed == (P.drop_speed if within else None)


def test_guides_never_narrow_what_a_drop_may_take():
    from dataclasses import replace
    with pytest.raises(ValueError, match="guided_abort_offset"):
        replace(P, guided_abort_offset=0.5 * P.abort_offset)


@pytest.mark.slow       # 500 examples through the twistlocks' rule (~4 s); make test runs it
@settings(max_examples=500, deadline=None)
@given(st.sampled_from(["UNLOCKED", "LOCKING", "LOCKED", "UNLOCKING"]), errors, st.floats(0.0, 1e5))
def test_the_pins_are_never_asked_to_lock_a_misaligned_load_or_release_a_hanging_one(lock_phase, err, tension):
    weight = 6500.0 * 9.81
    lock = twistlock_request("LOCK", lock_phase, err, tension, weight, P, SLACK)
    if lock == "lock" and lock_phase != "LOCKED":
        assert max(abs(err[0]), abs(err[1])) <= P.lock_offset and abs(err[2]) <= P.bounce_clearance
    unlock = twistlock_request("UNLOCK", lock_phase, err, tension, weight, P, SLACK)
    if unlock == "unlock":
        assert abs(err[2]) <= P.bounce_clearance and tension < SLACK * weight     # standing on it, slack wire
    assert twistlock_request("LOCK", "UNLOCKED", None, 0.0, weight, P, SLACK) is None
    assert twistlock_request("UNLOCK", "LOCKED", None, 0.0, weight, P, SLACK) is None


def test_the_window_search_wants_the_whole_drop_quiet_from_now():
    t = np.arange(0.0, 6.01, 0.25)
    still = np.zeros((t.size, 3))
    assert drop_window(P, t, still, still, P.drop_duration) is not None
    heave = still.copy()
    heave[:, 2] = 0.5 * np.sin(1.2 * t)          # 0.6 m/s peak vertical speed: above the limit at some point
    vel = still.copy()
    vel[:, 2] = 0.6 * np.cos(1.2 * t)
    pos = heave
    assert drop_window(P, t, pos, vel, P.drop_duration) is None
    late = still.copy()
    late[t > P.drop_duration + P.window_margin + 0.3, 2] = 1.0      # fast only after the window: fine
    assert drop_window(P, t, still, late, P.drop_duration) is not None


def test_the_lift_off_speed_is_en_13852_1s_minimum_or_the_floor():
    # v_h = K_h * 6 H / (H + 8): H = 2 m gives 0.5 * 1.2 = 0.6 m/s (above the 0.5 m/s floor)
    assert liftoff_speed(P, 2.0) == pytest.approx(P.liftoff_factor * 6.0 * 2.0 / 10.0)
    assert liftoff_speed(P, 0.0) == P.liftoff_speed_min
    assert liftoff_speed(P, 0.6) == P.liftoff_speed_min       # the shipped sea's deck: the floor holds


def test_the_winch_drops_at_its_speed_and_keeps_its_distance_from_a_rising_deck():
    from winch_node.winch_controller import RAMP_TIME, WinchController, load_winch_params
    c = WinchController(load_winch_params(), 0.02, heave_compensation=True)
    c.start(10.0, 30.0, 11.0, target_z=5.0, speed=0.15)
    refs = []
    for k in range(600):
        t = 0.02 * k
        rise = 0.3 * math.sin(0.9 * t)           # tip and deck point rise together: no relative motion
        cmd = c.update(10.0 + (refs[-1] - 10.0 if refs else 0.0), 30.0 + rise, 5.0 + rise)
        refs.append(cmd.length_reference)
    r = np.array(refs)
    rate = np.diff(r) / 0.02
    # ramp: reaches 0.15 m/s after RAMP_TIME (a tick's rounding), stops on 11.0 m without overshoot
    assert rate[int(RAMP_TIME / 0.02) + 2: int(4.0 / 0.02)] == pytest.approx(0.15, abs=1e-9)
    assert r.max() <= 11.0 + 1e-12 and r[-1] == pytest.approx(11.0, abs=1e-12)
    assert np.all(rate >= -1e-12)                 # no heave offset: the deck rose with the tip


def _bounce_after_stop(stop_time, period: float) -> float:
    """The residual bounce amplitude (m) of a mass on an undamped spring of natural ``period`` whose
    other end follows the winch ramp's reference: a 0.5 m/s hoist of 3 m stopping on its target
    (the mass moving with the wire at the hoist's speed once the ramp is at it)."""
    from winch_node.winch_controller import WinchController, load_winch_params
    dt = 0.02
    c = WinchController(load_winch_params(), dt, heave_compensation=False)
    c.start(8.0, 30.0, 5.0, speed=0.5, stop_time=stop_time)
    w2 = (2.0 * math.pi / period) ** 2
    x, v, xs = None, 0.0, []
    for k in range(int(12.0 / dt)):
        ref = c.update(8.0, 30.0).filtered_length
        if k * dt < 1.0:                          # the load hangs still on the wire hoisting at 0.5 m/s
            x, v = ref, -0.5
            continue
        for _ in range(20):                       # the spring and mass, semi-implicit Euler at 1 ms
            v += -w2 * (x - ref) * dt / 20
            x += v * dt / 20
        xs.append(x - ref)
    tail = np.array(xs[-int(3 * period / dt):])   # three periods after the ramp stopped
    return float(np.abs(tail).max())


def test_a_hoist_stopping_over_the_loaded_wires_bounce_period_leaves_the_load_no_bounce():
    """A velocity change spread evenly over one natural period excites no residual oscillation of
    an undamped spring and mass; the 0.5 s start-up ramp used as the stop leaves the load bouncing
    (its snatch at the end of a lift-off was 1.53 x the hook load in move_unload_waves)."""
    from winch_node.winch_controller import wire_bounce_period
    period = wire_bounce_period(5.05, 6500.0, 628318.5)      # the shipped wire: 1.44 s
    assert period == pytest.approx(1.436, abs=1e-3)
    shaped, abrupt = _bounce_after_stop(period, period), _bounce_after_stop(None, period)
    # 0.5 m/s stopped in 0.5 s on a 1.44 s spring: ~v T/(2 pi) = 0.11 m of bounce; shaped, only the
    # tick's rounding of the ramp's length (a few mm)
    assert abrupt > 0.05
    assert shaped < 0.1 * abrupt, (shaped, abrupt)


def test_over_a_deck_target_the_crane_follows_the_points_velocity_from_the_measured_twist():
    """Before the crane's predictor is warm (no pendulum lean yet): the tip's setpoint velocity is the
    deck point's, v = R (v_b + w x r), from /revolt/odom's pose and body twist alone."""
    from loading_runs.closed_loop import scenario_model_params
    from loading_runs.profile import crane_tick, resolve_profile
    from loading_runs.scenario import load_scenario
    from revolt_model.rotations import rot_zyx
    sc = load_scenario("move_unload_waves")
    p = scenario_model_params(sc)
    crane = crane_tick(sc, resolve_profile(sc), p, 0.02)
    eta = np.array([0.3, -0.2, 7.3, 0.05, -0.02, 0.1])
    nu = np.array([0.1, 0.2, -0.3, 0.04, 0.01, -0.02])
    target = eta[0:3] + rot_zyx(*eta[3:6]) @ np.array([-10.0, 0.0, 2.591])
    v, d = crane._deck_motion(target, eta, nu, target + [0, 0, 15.0], target + [0, 0, 5.0], hanging=True)
    R = rot_zyx(*eta[3:6])
    r = R.T @ (target - eta[0:3])
    assert v == pytest.approx(R @ (nu[0:3] + np.cross(nu[3:6], r)), abs=1e-12)
    assert not d.any()                       # no forecast yet: no lean


def test_the_relative_error_is_published_in_the_targets_frame():
    from fsm_node.job import JobDecision, JobOutputs
    from msgs_py import topics as T
    from msgs_py.codecs import decode_point_stamped     # Vector3Stamped's CDR layout is PointStamped's
    out = JobOutputs()
    for frame, want in (("ship", T.SHIP_FRAME), ("world", T.WORLD_FRAME)):
        d = JobDecision("WIRE_CONTROL", "r", 0.0, {}, target=(1.0, 2.0, 3.0), target_frame=frame,
                        relative_error=(0.01, -0.02, 0.5))
        msgs = dict((spec.name, data) for spec, data in out.messages(1.0, d))
        v = decode_point_stamped(msgs[T.LANDING_RELATIVE_ERROR.name])
        assert v.frame_id == want and v.xyz == pytest.approx([0.01, -0.02, 0.5])


@pytest.mark.parametrize("amplitude, opens", [(0.01, True), (0.8, False)])
def test_the_warm_predictor_opens_a_window_over_a_gentle_deck_and_not_over_a_heaving_one(amplitude, opens):
    """The supervisor's DeckMotion on a measured pose heaving at ``amplitude`` m, 0.9 rad/s, after its
    warm-up: a 1 cm heave (9 mm/s) leaves the drop's window open, a 0.8 m one (0.72 m/s, twice the
    limit) never within the forecast."""
    from fsm_node.landing import DeckMotion
    deck = DeckMotion(0.02, P)
    for k in range(int(70.0 / 0.02)):
        t = 0.02 * k
        deck.update(t, [0.0, 0.0, 7.4 + amplitude * math.sin(0.9 * t), 0.0, 0.0, 0.0])
    assert deck.predictor.ready
    ok, why, f = deck.window(np.array([-10.0, 0.0, 2.6]), P.drop_duration)
    assert ok is opens, why
    assert f is not None and f.horizons[-1] >= P.drop_duration + P.window_margin - 1e-9
