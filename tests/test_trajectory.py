"""Quintic point-to-point profiles (eq. 88–94, app. E/P) and the Table 7/8 data."""
import math

import numpy as np
import pytest

from control_common.trajectory import JointTrajectory, QuinticProfile, load_point_to_point_tables

TABLES = load_point_to_point_tables()


@pytest.mark.parametrize("name", ["table7", "table8"])
def test_profiles_meet_all_six_constraints(name):
    c = TABLES[name]
    traj = JointTrajectory(c)
    q0, qd0, qdd0 = traj.evaluate(0.0)
    # Round-off of a degree-5 polynomial with |a_k t^k| ≲ 10 rad: ~1e-14; 1e-9 as required.
    np.testing.assert_allclose(q0, c.q_i, atol=1e-9)
    np.testing.assert_allclose(qd0, c.qd_i, atol=1e-9)
    np.testing.assert_allclose(qdd0, c.qdd_i, atol=1e-9)
    for j, p in enumerate(traj.profiles):
        q, qd, qdd = p.evaluate(c.t_f[j])
        np.testing.assert_allclose([q, qd, qdd], [c.q_f[j], c.qd_f[j], c.qdd_f[j]], atol=1e-9)


def test_rate_and_acceleration_are_derivatives_of_the_position():
    # eq. 94 (and its derivative) against central differences of eq. 88: the difference
    # error is h²/6 · max|q'''| ≈ 1e-8 · 0.1 with h = 1e-4 s; 1e-7 bounds it.
    traj = JointTrajectory(TABLES["table8"])
    t = np.linspace(0.1, 9.9, 50)
    h = 1e-4
    q_p, qd_p, _ = traj.evaluate(t + h)
    q_m, qd_m, _ = traj.evaluate(t - h)
    _, qd, qdd = traj.evaluate(t)
    np.testing.assert_allclose((q_p - q_m) / (2 * h), qd, atol=1e-7)
    np.testing.assert_allclose((qd_p - qd_m) / (2 * h), qdd, atol=1e-7)


def test_holds_final_angle_after_t_f():
    c = TABLES["table8"]
    traj = JointTrajectory(c)
    assert traj.duration == 15.0
    q, qd, qdd = traj.evaluate(12.0)   # slew still moving, luff and knuckle done
    assert qd[0] != 0.0
    np.testing.assert_array_equal(q[1:], c.q_f[1:])
    np.testing.assert_array_equal(qd[1:], 0.0)
    np.testing.assert_array_equal(qdd[1:], 0.0)
    q, qd, qdd = traj.evaluate(100.0)
    np.testing.assert_array_equal(q, c.q_f)
    np.testing.assert_array_equal(qd, 0.0)


def test_tables_are_in_project_slew_convention():
    # θ1_ours = π − θ1_thesis: Table 7 slew q_i 0 → π, q_f 1.326 → π − 1.326, the slew
    # accelerations change sign; luff/knuckle as printed.  Exact decimal data: 1e-12.
    t7, t8 = TABLES["table7"], TABLES["table8"]
    np.testing.assert_allclose(t7.q_i, [math.pi, 0.663, -0.995], atol=1e-12)
    np.testing.assert_allclose(t7.q_f, [math.pi - 1.326, 0.702, -1.006], atol=1e-12)
    np.testing.assert_allclose(t7.qdd_i, [-0.1, 0.1, 0.1], atol=1e-12)
    np.testing.assert_allclose(t7.qdd_f, [0.1, -0.1, -0.1], atol=1e-12)
    np.testing.assert_allclose(t8.qdd_f, [0.05, -0.1, -0.1], atol=1e-12)
    np.testing.assert_allclose(t8.t_f, [15.0, 10.0, 10.0], atol=1e-12)


def test_with_endpoints_replaces_only_the_angles():
    c = TABLES["table8"].with_endpoints(q_i=[3.0, 0.5, -1.2], q_f=[1.5, 0.8, -0.9])
    traj = JointTrajectory(c)
    q, _, qdd = traj.evaluate(0.0)
    np.testing.assert_allclose(q, [3.0, 0.5, -1.2], atol=1e-12)
    np.testing.assert_allclose(qdd, TABLES["table8"].qdd_i, atol=1e-12)
    q, _, _ = traj.evaluate(20.0)
    np.testing.assert_allclose(q, [1.5, 0.8, -0.9], atol=1e-12)


@pytest.mark.parametrize("t_f", [0.0, -1.0, math.nan])
def test_bad_duration(t_f):
    with pytest.raises(ValueError, match="t_f"):
        QuinticProfile(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, t_f)


def test_negative_time_is_refused():
    with pytest.raises(ValueError, match="≥ 0 s"):
        QuinticProfile(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 10.0).evaluate(-0.1)
