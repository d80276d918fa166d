"""Scalar fast paths of per-tick code give the same bits as the general numpy code."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from crane_control_node.sway_control import cross3
from control_common.trajectory import QuinticProfile

finite = st.floats(-1e6, 1e6, allow_nan=False)
vec3 = st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=3, max_size=3)


@settings(max_examples=300, deadline=None)
@given(vec3, vec3)
def test_cross3_is_np_cross_bit_for_bit(a, b):
    a, b = np.array(a), np.array(b)
    with np.errstate(all="ignore"):
        want = np.cross(a, b)
        got = cross3(a, b)
    assert got.dtype == want.dtype and got.shape == (3,)
    assert np.array_equal(got, want, equal_nan=True)


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-1, 1), st.floats(-1, 1), st.floats(-3, 3), st.floats(-1, 1),
       st.floats(-1, 1), st.floats(0.5, 30), st.floats(0, 40))
def test_scalar_trajectory_evaluation_is_the_array_one(q_i, qd_i, qdd_i, q_f, qd_f, qdd_f, t_f, t):
    p = QuinticProfile(q_i, qd_i, qdd_i, q_f, qd_f, qdd_f, t_f)
    for tt in (t, t_f, 0.0):
        got = p.evaluate(float(tt))                # scalar path
        want = p.evaluate(np.array([tt]))          # array path
        assert all(isinstance(v, float) for v in got)
        assert [np.float64(v).tobytes() for v in got] == [w[0].tobytes() for w in want]
