"""Rotations of the project, in one place (DESIGN §2): zyx Euler angles, rotation matrices,
quaternions, cross products.

Conventions: attitude as roll φ, pitch θ, yaw ψ with R_world_body = Rz(ψ)·Ry(θ)·Rx(φ)
(REP-103, Fossen zyx, thesis eq. 11); quaternions in ROS order [x, y, z, w].

* :func:`rot_zyx`, :func:`euler_rate_matrix`, :func:`cross` are compiled with numba
  (``cache=True``, like :mod:`revolt_model.kernel`, whose hot path calls them) and
  are as callable from plain Python (they take and return float64 arrays).  :func:`cross`
  computes the same products and differences as ``np.cross``, bit for bit.
* :func:`quaternion_from_euler`, :func:`euler_from_quaternion` take one angle set or
  (N, 3) / (N, 4) arrays; for one angle set both run :func:`quaternion_from_rpy` /
  :func:`rpy_from_quaternion` (plain ``math`` on floats, what the per-tick message codecs
  call directly); :func:`quaternion_to_matrix` is the matrix of a quaternion.

Used by the kernel and by ``msgs_py`` alike; no other module writes a rotation.

numba caches a compiled caller with its callees inside, and invalidates a cache only when
the caller's own file changes ("Cache invalidation ... changes in symbols defined in another
file are not detected", numba's caching notes): after editing the jitted functions here,
delete ``revolt_model/__pycache__/*.nb[ic]`` (a stale kernel cache next to fresh
ones here once failed a Python call of :func:`cross` with "NRT_adapt_ndarray_to_python:
'descr' is NULL").
"""
from __future__ import annotations

import math
from typing import Sequence, Union

import numpy as np

from .jit import jit

ArrayLike = Union[Sequence[float], np.ndarray]


class RotationError(ValueError):
    """Angles or quaternions of the wrong shape."""


# ---------------------------------------------------------------- compiled (kernel hot path)
@jit
def rot_zyx(phi, theta, psi):
    """R_world_body = Rz(ψ) Ry(θ) Rx(φ) (thesis eq. 11, Fossen)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    R = np.empty((3, 3))
    R[0, 0] = cp * ct
    R[0, 1] = -sp * cf + cp * st * sf
    R[0, 2] = sp * sf + cp * cf * st
    R[1, 0] = sp * ct
    R[1, 1] = cp * cf + sf * st * sp
    R[1, 2] = -cp * sf + st * sp * cf
    R[2, 0] = -st
    R[2, 1] = ct * sf
    R[2, 2] = ct * cf
    return R


@jit
def euler_rate_matrix(phi, theta):
    """T(Θ) with Θ̇ = T(Θ) ω_b (zyx Euler angles; singular at θ = ±90°)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    T = np.empty((3, 3))
    T[0, 0] = 1.0
    T[0, 1] = sf * tt
    T[0, 2] = cf * tt
    T[1, 0] = 0.0
    T[1, 1] = cf
    T[1, 2] = -sf
    T[2, 0] = 0.0
    T[2, 1] = sf / ct
    T[2, 2] = cf / ct
    return T


@jit
def cross(a, b):
    """a × b of two float64 3-vectors (the products and differences of ``np.cross``)."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


# ---------------------------------------------------------------- quaternions
def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of one roll/pitch/yaw (rad, floats), R = Rz(ψ)Ry(θ)Rx(φ): the
    scalar path of :func:`quaternion_from_euler`, plain ``math`` (per-tick message codecs)."""
    cr, cp, cy = math.cos(0.5 * roll), math.cos(0.5 * pitch), math.cos(0.5 * yaw)
    sr, sp, sy = math.sin(0.5 * roll), math.sin(0.5 * pitch), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def rpy_from_quaternion(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """Roll/pitch/yaw (rad) of one quaternion (floats, normalised first): the scalar path of
    :func:`euler_from_quaternion`, plain ``math``.  A zero quaternion is no rotation: its angles
    are NaN, as NumPy's 0/0 gives on the array path (a foreign publisher's message may carry one)."""
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n == 0.0:
        return (math.nan, math.nan, math.nan)
    x, y, z, w = x / n, y / n, z / n, w / n
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def quaternion_from_euler(rpy: ArrayLike) -> np.ndarray:
    """Quaternion [x, y, z, w] of roll/pitch/yaw ``rpy`` (rad), R = Rz(ψ)Ry(θ)Rx(φ).

    Accepts shape (3,) or (N, 3); returns (4,) or (N, 4), unit norm, w >= 0 not enforced.
    """
    if isinstance(rpy, (tuple, list, np.ndarray)) and np.shape(rpy) == (3,):
        r, p, y = (float(v) for v in rpy)
        return np.array(quaternion_from_rpy(r, p, y))
    a = np.asarray(rpy, dtype=float)
    if a.shape[-1:] != (3,):
        raise RotationError(f"rpy: expected last dimension 3, got shape {a.shape}")
    cr, cp, cy = np.cos(a[..., 0] / 2), np.cos(a[..., 1] / 2), np.cos(a[..., 2] / 2)
    sr, sp, sy = np.sin(a[..., 0] / 2), np.sin(a[..., 1] / 2), np.sin(a[..., 2] / 2)
    return np.stack([sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy,
                     cr * cp * cy + sr * sp * sy], axis=-1)


def euler_from_quaternion(q: ArrayLike) -> np.ndarray:
    """Roll/pitch/yaw (rad) of quaternion(s) [x, y, z, w] (normalised first).

    Pitch in [-π/2, π/2], roll and yaw in (-π, π].  Shape (4,) -> (3,), (N, 4) -> (N, 3).
    """
    if isinstance(q, (tuple, list, np.ndarray)) and np.shape(q) == (4,):
        x, y, z, w = (float(v) for v in q)
        return np.array(rpy_from_quaternion(x, y, z, w))
    a = np.asarray(q, dtype=float)
    if a.shape[-1:] != (4,):
        raise RotationError(f"quaternion: expected last dimension 4, got shape {a.shape}")
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    x, y, z, w = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def quaternion_to_matrix(q: ArrayLike) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion [x, y, z, w] (normalised first)."""
    arr = np.asarray(q, dtype=float)
    if arr.shape != (4,):
        raise RotationError(f"quaternion: expected shape (4,), got {arr.shape}")
    # np.linalg.norm's own sum (the dot product) and a correctly rounded sqrt; the products below
    # on Python floats are the same IEEE operations as on NumPy scalars, without their overhead
    x, y, z, w = (arr / math.sqrt(arr.dot(arr))).tolist()
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> tuple[float, float, float, float]:
    """Hamilton product a ⊗ b of two quaternions (x, y, z, w): the rotation b, then a
    (R(a ⊗ b) = R(a) R(b)); plain ``math`` on floats."""
    ax, ay, az, aw = (float(v) for v in a)
    bx, by, bz, bw = (float(v) for v in b)
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)
