"""revolt_model.rotations: the one rotation module (kernel and msgs_py alike)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from revolt_model.rotations import (euler_from_quaternion, quaternion_from_euler,
                                             quaternion_to_matrix, rot_zyx)

# Pitch kept 0.01 rad away from ±π/2 (gimbal lock, where roll and yaw are not unique).
rpy_st = st.tuples(st.floats(-math.pi + 1e-6, math.pi - 1e-6),
                   st.floats(-math.pi / 2 + 0.01, math.pi / 2 - 0.01),
                   st.floats(-math.pi + 1e-6, math.pi - 1e-6))


@settings(max_examples=300, deadline=None)
@given(rpy_st)
def test_euler_quaternion_round_trip(rpy):
    q = quaternion_from_euler(rpy)
    # unit norm to rounding (a few ulp of 1)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-15 * 10)
    # asin near |θ| = π/2 - 0.01 amplifies rounding by 1/cos θ ≈ 100: 1e-12 rad is ample.
    np.testing.assert_allclose(euler_from_quaternion(q), rpy, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(rpy_st)
def test_quaternion_matches_zyx_matrix(rpy):
    # Both are products of three rotations in float64: agree to ~10 ulp.
    np.testing.assert_allclose(quaternion_to_matrix(quaternion_from_euler(rpy)),
                               rot_zyx(*rpy), atol=1e-14 * 10)


def test_rep103_axes():
    # yaw +90°: body x (forward) points along world +y; roll +90°: body y points along world +z.
    np.testing.assert_allclose(rot_zyx(0, 0, math.pi / 2) @ [1, 0, 0],
                               [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rot_zyx(math.pi / 2, 0, 0) @ [0, 1, 0],
                               [0, 0, 1], atol=1e-15)
    # zyx order: pitch is applied after yaw about the yawed axis -> R = Rz Ry, not Ry Rz.
    r = rot_zyx(0, 0.3, 0.5)
    np.testing.assert_allclose(r, rot_zyx(0, 0, 0.5)
                               @ rot_zyx(0, 0.3, 0), atol=1e-15)


def test_vectorised_rotations():
    rpy = np.array([[0.1, 0.2, 0.3], [-0.4, 0.5, -2.0]])
    np.testing.assert_allclose(euler_from_quaternion(quaternion_from_euler(rpy)), rpy,
                               atol=1e-14)


def test_scalar_and_array_quaternion_paths_agree():
    """The scalar fast paths (one angle set, plain math) and the (N, 3) numpy paths."""
    rpy = np.array([[0.1, 0.2, 0.3], [-0.4, 0.5, -2.0]])
    q = quaternion_from_euler(rpy)
    for i in range(2):
        np.testing.assert_allclose(quaternion_from_euler(rpy[i]), q[i], atol=1e-16)
        np.testing.assert_allclose(quaternion_from_euler(tuple(rpy[i])), q[i], atol=1e-16)
        np.testing.assert_allclose(euler_from_quaternion(list(q[i])), rpy[i], atol=1e-14)


def test_a_zero_quaternion_has_nan_angles_on_both_paths():
    """A zero quaternion is no rotation (a foreign publisher may send one): NaN angles, on the
    scalar path as on the array path, never a ZeroDivisionError; the FSM holds on NaN."""
    assert all(math.isnan(v) for v in euler_from_quaternion([0.0, 0.0, 0.0, 0.0]))
    with np.errstate(invalid="ignore"):
        assert np.isnan(euler_from_quaternion(np.zeros((2, 4)))).all()
