"""msgs_py.ros.messages: message objects <-> records round trips, stamps."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from msgs_py.ros import messages
from msgs_py.timing import seconds_to_ns
from msgs_py.errors import ConversionError

finite = st.floats(-1e6, 1e6, allow_nan=False)
vec3 = st.tuples(finite, finite, finite)
# Pitch kept 0.01 rad away from ±π/2 (gimbal lock, where roll and yaw are not unique).
rpy_st = st.tuples(st.floats(-math.pi + 1e-6, math.pi - 1e-6),
                   st.floats(-math.pi / 2 + 0.01, math.pi / 2 - 0.01),
                   st.floats(-math.pi + 1e-6, math.pi - 1e-6))


def test_stamps_exact_for_20ms_ticks():
    # A 20 ms control period for up to ~55 h of simulated time: the stamp must be exact.
    for k in list(range(0, 5000)) + [10**6, 10**7 - 1]:
        t = k * 0.02
        assert messages.time_to_ns(messages.time_msg(t)) == k * 20_000_000
        assert seconds_to_ns(messages.time_to_seconds(messages.time_msg(t))) == k * 20_000_000


def test_negative_time_and_ns_input():
    s = messages.time_msg(-1.7)
    assert (s.sec, s.nanosec) == (-2, 300_000_000)
    assert messages.time_to_ns(messages.time_msg(123_456_789_012, ns=True)) == 123_456_789_012


@settings(max_examples=100, deadline=None)
@given(vec3, rpy_st, vec3, vec3, st.integers(0, 10**7))
def test_odometry_round_trip(pos, rpy, lin, ang, k):
    msg = messages.odometry(k * 0.02, pos, rpy, lin, ang)
    out = messages.odometry_to_numpy(msg)
    assert seconds_to_ns(out.t) == k * 20_000_000
    # Positions/velocities are stored as float64: exact.
    np.testing.assert_array_equal(out.position, pos)
    np.testing.assert_array_equal(out.linear, lin)
    np.testing.assert_array_equal(out.angular, ang)
    np.testing.assert_allclose(out.rpy, rpy, atol=1e-12)  # as in the Euler round trip
    assert (out.frame_id, out.child_frame_id) == ("world", "revolt")


def test_joint_state_round_trip_and_reorder():
    msg = messages.crane_joint_state(1.0, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    out = messages.joint_state_to_numpy(msg)
    assert out.names == ("slew", "luff", "knuckle")
    np.testing.assert_array_equal(out.position, [0.1, 0.2, 0.3])
    assert out.effort.size == 0
    back = messages.joint_state_to_numpy(msg, ["knuckle", "slew"])
    np.testing.assert_array_equal(back.velocity, [3.0, 1.0])
    with pytest.raises(ConversionError, match="winch"):
        messages.joint_state_to_numpy(msg, ["winch"])


def test_winch_messages():
    st_ = messages.winch_state(0.0, 2.5, -0.1, 14715.0)
    assert messages.winch_scalar(st_, "position") == 2.5
    assert messages.winch_scalar(st_, "effort") == 14715.0
    assert messages.winch_scalar(messages.winch_speed_cmd(0.0, 0.3), "velocity") == 0.3
    assert messages.winch_scalar(messages.winch_length_error(0.0, -0.01, 0.0)) == -0.01
    with pytest.raises(ConversionError):
        messages.winch_scalar(messages.winch_speed_cmd(0.0, 0.3), "position")


def test_bad_shapes_raise_conversion_errors():
    with pytest.raises(ConversionError, match=r"position: expected 3 values"):
        messages.joint_state(0.0, ["a", "b", "c"], position=[1.0, 2.0])
    with pytest.raises(ConversionError, match=r"point: expected shape \(3,\)"):
        messages.point_stamped(0.0, [1.0, 2.0])


def test_point_vector_wrench_round_trip():
    p = messages.point_to_numpy(messages.point_stamped(2.04, [1.5, -2.0, 3.25]))
    assert seconds_to_ns(p.t) == 2_040_000_000 and p.frame_id == "world"
    np.testing.assert_array_equal(p.xyz, [1.5, -2.0, 3.25])
    v = messages.vector3_to_numpy(messages.vector3_stamped(0.0, [0.1, 0.2, 0.0]))
    np.testing.assert_array_equal(v.xyz, [0.1, 0.2, 0.0])
    w = messages.wrench_to_numpy(messages.wrench_stamped(0.0, [1e5, 0, 0], [0, 0, 2e6]))
    np.testing.assert_array_equal(w.force, [1e5, 0, 0])
    np.testing.assert_array_equal(w.torque, [0, 0, 2e6])


def test_joint_reference_and_p2p_goal_round_trip():
    r = messages.joint_reference_to_numpy(messages.joint_reference(3.0, [1, 2, 3], [4, 5, 6], [7, 8, 9]))
    np.testing.assert_array_equal(np.r_[r.q, r.qd, r.qdd], np.arange(1, 10))
    g = messages.p2p_goal_to_numpy(messages.p2p_goal(0.0, [0, 0.663, -0.995], [0] * 3, [0.1] * 3,
                                         [1.326, 0.702, -1.006], [0] * 3, [-0.1] * 3, 10.0))
    np.testing.assert_array_equal(g.q_f, [1.326, 0.702, -1.006])
    assert g.t_f == 10.0 and g.names == ("slew", "luff", "knuckle")


def test_clock_fsm_diagnostics():
    assert messages.clock_to_seconds(messages.clock(12.34)) == pytest.approx(12.34, abs=1e-9)  # 1 ns grid
    assert messages.string_to_str(messages.fsm_state("WIRE_CONTROL")) == "WIRE_CONTROL"
    d = messages.diagnostic_array(1.0, [("WARN", "revolt_sim", "late commands", {"count": 2})])
    assert d.status[0].values[0].value == "2"
    with pytest.raises(ConversionError):
        messages.diagnostic_array(1.0, [("BAD", "x", "y", {})])
