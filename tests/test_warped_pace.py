"""The non-uniform pace of a job leg: the time law, the trajectory played on it and
the anti-heeling planner's warped plan."""
from __future__ import annotations

import math

import numpy as np
import pytest

from control_common.anti_heel import (CraneMoments, ScheduleLaw, _Path, _simulate_schedule, _WarpedPath,
                                      pump_limited_end, pump_paced_rates, schedule_move, transfer_for_list)
from control_common.trajectory import JointTrajectory, TimeLaw, WarpedTrajectory, load_point_to_point_tables


def _law(seed: int, n: int = 41, unpaced: float = 15.0) -> TimeLaw:
    rng = np.random.default_rng(seed)
    return TimeLaw.from_rates(unpaced, rng.uniform(0.05, 1.0, n))


@pytest.mark.parametrize("seed", range(4))
def test_a_time_law_integrates_its_rates_from_0_to_the_unpaced_duration(seed):
    """τ runs from 0 to the unpaced duration, continuous with a continuous rate (checked at
    every knot from both sides, to 1e-12 s of round-off), its rate the knots' between them, and
    τ̇ and τ̈ are τ's derivatives (central differences, h = 1e-5 s: O(h²) ~ 1e-9 on these
    quadratics, so 1e-6 is round-off and not slack)."""
    law = _law(seed)
    assert law.evaluate(0.0)[0] == 0.0 and law.evaluate(law.duration)[0] == pytest.approx(law.unpaced, abs=1e-12)
    for k, tk in enumerate(law.times[1:-1], start=1):
        left, right = law.evaluate(tk - 1e-12), law.evaluate(tk + 1e-12)
        assert left[0] == pytest.approx(right[0], abs=1e-9) and left[1] == pytest.approx(right[1], abs=1e-9)
        assert law.evaluate(tk)[0] == pytest.approx(law.taus[k], abs=1e-12)
        assert law.evaluate(tk)[1] == pytest.approx(law.rates[k], abs=1e-12)
    h = 1e-5
    for t in np.linspace(0.01, law.duration - 0.01, 97):
        tau_m, tau_p = (law.evaluate(t + d)[0] for d in (-h, h))
        _, rate, acc = law.evaluate(t)
        assert (tau_p - tau_m) / (2 * h) == pytest.approx(rate, abs=1e-6)
        rate_m, rate_p = law.evaluate(t - h)[1], law.evaluate(t + h)[1]
        if not any(t - h < tk < t + h for tk in law.times):     # τ̈ is piecewise constant: not across a knot
            assert (rate_p - rate_m) / (2 * h) == pytest.approx(acc, abs=1e-6)


def test_a_law_needs_positive_rates():
    with pytest.raises(ValueError, match="positive rates"):
        TimeLaw.from_rates(15.0, [1.0, 0.0, 1.0])


def test_a_warped_trajectory_is_the_same_path_with_the_chain_rules_rates():
    """Played on a law, the quintic passes the same joint angles (at the law's τ) and its rate
    and acceleration are the chain rule's: equal to central differences of q(t) (h = 1e-4 s:
    O(h²) ~ 1e-8 rad/s, tolerance 1e-6), ending at q_f at the law's duration."""
    c = load_point_to_point_tables()["table8"]
    trajectory = JointTrajectory(c)
    law = _law(7, unpaced=trajectory.duration)
    warped = WarpedTrajectory(trajectory, law)
    assert warped.duration == law.duration and warped.constraints is c
    np.testing.assert_allclose(warped.evaluate(warped.duration)[0], c.q_f, atol=1e-12)
    h = 1e-4
    for t in np.linspace(0.2, law.duration - 0.2, 53):
        if any(t - h < tk < t + h for tk in law.times):
            continue
        q, qd, qdd = warped.evaluate(t)
        np.testing.assert_allclose(q, trajectory.evaluate(law.evaluate(t)[0])[0], atol=1e-12)
        qm, qp = warped.evaluate(t - h)[0], warped.evaluate(t + h)[0]
        np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-6)
        qdm, qdp = warped.evaluate(t - h)[1], warped.evaluate(t + h)[1]
        np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-6)
    with pytest.raises(ValueError, match="time law is for a"):
        WarpedTrajectory(trajectory, TimeLaw.from_rates(trajectory.duration + 1.0, [1.0, 1.0]))


def _swing(params, swings: float = 4.0):
    """The swing path of tests/test_ballast.py: the first moment Y out by ``swings`` corridor
    half-widths and back (Z fixed), from level."""
    a = 2.0 * params.ballast.tank_y
    b, Z0, Y0 = math.radians(5.0), 2.0e5, 1.0e4
    k = transfer_for_list(params, CraneMoments(0.0, Z0), -b)
    return (lambda s: CraneMoments(Y0 + swings * k * a * math.sin(math.pi * s), Z0)), -Y0 / a, b


def test_the_pump_paced_rates_keep_their_acceleration_and_slow_only_where_water_moves(params):
    """Rates ≤ 1 everywhere, 1 somewhere (where the list stays inside its band and the next
    slow stretch is far enough to brake for), well below 1 where the water moves, and r²
    changes by at most 2 α a per point (a the unpaced step: the warp's τ̈ ≤ α, to 1e-12 of
    round-off); the law built on them keeps |τ̈| ≤ α between its knots."""
    along, level, b = _swing(params)
    path = _Path(along)
    alpha = 0.2
    r = pump_paced_rates(params, path, 15.0, b, 0.95 * params.ballast.pump_max_flow, transfer0=level,
                         acceleration=alpha)
    a = 15.0 / (path.n - 1)
    assert len(r) == path.n and max(r) <= 1.0 and min(r) > 0.0
    assert np.abs(np.diff(np.square(r))).max() <= 2 * alpha * a + 1e-12
    assert max(r) == 1.0 and min(r) < 0.5        # at its own speed where the list stays in its band
    law = TimeLaw.from_rates(15.0, r)
    assert law.duration > 15.0
    assert all(abs(r1 - r0) / (t1 - t0) <= alpha + 1e-9
               for (t0, t1), (r0, r1) in zip(zip(law.times, law.times[1:]), zip(r, r[1:])))


def test_a_warped_move_keeps_its_bound_and_beats_the_uniform_pace_on_a_swing(params):
    """On the swing (4 half-widths out and back): the warped plan's simulated list (the pump
    through its lag on the schedule) stays within the bound, it is shorter than the uniformly
    paced plan and no shorter than the pump's lower bound; the schedule is planned on the warped
    path (its corridor at the crane's warped positions)."""
    along, level, b = _swing(params)
    law = ScheduleLaw(gain=0.2, preview=params.ballast.pump_time_constant)
    uniform = schedule_move(params, along, 15.0, b, law, flow_fraction=0.95, transfer0=level)
    warped = schedule_move(params, along, 15.0, b, law, flow_fraction=0.95, transfer0=level, pace="warped",
                           warp_acceleration=0.2)
    bound = pump_limited_end(params, along, 15.0, b, transfer0=level)
    print(f"\nswing: uniform {uniform.duration:.1f} s, warped {warped.duration:.1f} s, the pump's lower bound "
          f"{bound:.1f} s")
    assert uniform.time_law is None and warped.time_law is not None
    assert bound <= warped.duration < uniform.duration
    assert warped.duration == warped.time_law.duration
    assert warped.peak_list <= b
    on_law = _WarpedPath(_Path(along), warped.time_law)
    peak = _simulate_schedule(params, law, on_law, warped.duration, warped.schedule, level, dt=0.25,
                              after=3.0 * params.ballast.pump_time_constant)
    assert peak == warped.peak_list


def test_a_move_the_pump_keeps_up_with_is_not_warped(params):
    """A path that needs no water: the unpaced move, no law."""
    along, level, b = _swing(params, swings=0.0)
    law = ScheduleLaw(gain=0.2, preview=params.ballast.pump_time_constant)
    plan = schedule_move(params, along, 15.0, b, law, flow_fraction=0.95, transfer0=level, pace="warped")
    assert plan.duration == 15.0 and plan.time_law is None


def test_a_bad_pace_is_refused(params):
    along, _, b = _swing(params)
    with pytest.raises(ValueError, match="pace must be 'uniform' or 'warped'"):
        schedule_move(params, along, 15.0, b, ScheduleLaw(gain=0.2, preview=5.0), flow_fraction=0.95,
                      pace="fast")


@pytest.mark.slow      # job_load_3's six legs planned with their time laws (~3-6 s)
def test_the_crane_plays_a_legs_law_once_and_only_from_the_legs_start():
    """``CraneTick._leg_law``: the leg is 2 × move + (a box on the hook); its law is played by
    the leg's first transport when the joints are within LAW_START_TOLERANCE of the planned
    start, never again (a RESUME re-plans at the uniform pace), and not from elsewhere (a
    respawned controller resuming mid-transport); outside a job, or without a law, None."""
    from crane_control_node.tick import LAW_START_TOLERANCE, CraneTick
    from loading_runs.profile import crane_tick, resolve_profile
    from loading_runs.scenario import load_scenario
    from loading_runs.closed_loop import scenario_model_params
    sc = load_scenario("job_load_3")
    tick = crane_tick(sc, resolve_profile(sc), scenario_model_params(sc), 0.02)
    assert isinstance(tick, CraneTick) and len(tick.time_laws) == len(tick.leg_starts) == 6
    place0 = tick.leg_starts[1]
    off = np.array([LAW_START_TOLERANCE * 2.0, 0.0, 0.0])
    assert tick._leg_law(0, 5000.0, place0 + off) is None                 # away from the start: uniform
    assert tick._leg_law(0, 5000.0, place0) is tick.time_laws[1]          # the place leg of move 0
    assert tick._leg_law(0, 5000.0, place0) is None                       # once
    assert tick._leg_law(None, 0.0, place0) is None
    pick1 = tick.leg_starts[2]
    assert tick._leg_law(1, 0.0, pick1 + 0.5 * off) is tick.time_laws[2]  # within the tolerance
