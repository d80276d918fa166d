"""Independent reference computations used by the physics tests.

Nothing here calls the model's kernel: the point is to check the model against a second,
differently written derivation (rotation matrices and finite differences instead of the
kernel's closed-form axes and cross products).
"""
from __future__ import annotations

import math

import numpy as np


def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def crane_links(params, q):
    """Per link (mass, CoG in body frame, R_body_link, principal inertia in the link frame).

    Link frames here are 'arm along local x': the slew rotates about z, the luff and the
    knuckle rotate about local −y so that a positive angle raises the arm (DESIGN §2).
    Table 5 axes (x = joint axis, y = along arm, z = third) map to local (−y, x, z).
    """
    c = params.crane
    t1, t2, t3 = q
    R1 = Rz(t1)
    R2 = Rz(t1) @ Ry(-t2)
    R3 = Rz(t1) @ Ry(-(t2 + t3))
    ex = np.array([1.0, 0.0, 0.0])
    luff = np.array([0.0, 0.0, c.h])
    knuckle = luff + R2 @ (c.L1 * ex)
    # Table 5 (Ixx joint axis, Iyy along arm, Izz third) in local (x along arm, y, z)
    def local(I):
        return np.diag([I[1], I[0], I[2]])
    return [
        (c.base_mass, R1 @ (-c.base_cog_offset * ex), R1, local(c.base_inertia)),
        (c.boom_mass, luff + R2 @ (c.boom_cog * ex), R2, local(c.boom_inertia)),
        (c.jib_mass, knuckle + R3 @ (c.jib_cog * ex), R3, local(c.jib_inertia)),
    ]


def crane_tip_reference(params, q):
    c = params.crane
    t1, t2, t3 = q
    ex = np.array([1.0, 0.0, 0.0])
    return np.array([0, 0, c.h]) + Rz(t1) @ Ry(-t2) @ (c.L1 * ex) + Rz(t1) @ Ry(-(t2 + t3)) @ (c.L2 * ex)


def fixed_base_crane_inertia(params, q, eps=1e-6):
    """Joint-space inertia of the crane on a fixed base, by central finite differences.

    M(q) = Σ m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i with J_v from CoG positions and J_ω from
    Ṙ Rᵀ of each link's rotation matrix.
    """
    q = np.asarray(q, dtype=float)
    n = len(q)
    links0 = crane_links(params, q)
    M = np.zeros((n, n))
    for i, (m, r0, R0, Iloc) in enumerate(links0):
        Jv = np.zeros((3, n))
        Jw = np.zeros((3, n))
        for j in range(n):
            dq = np.zeros(n)
            dq[j] = eps
            _, rp, Rp, _ = crane_links(params, q + dq)[i]
            _, rm, Rm, _ = crane_links(params, q - dq)[i]
            Jv[:, j] = (rp - rm) / (2 * eps)
            W = ((Rp - Rm) / (2 * eps)) @ R0.T
            Jw[:, j] = [W[2, 1], W[0, 2], W[1, 0]]
        Ib = R0 @ Iloc @ R0.T
        M += m * Jv.T @ Jv + Jw.T @ Ib @ Jw
    return M


def composite_spatial_inertia(params, q, point_masses=()):
    """6x6 rigid-body inertia about the body origin of ship + locked crane (+ point masses).

    Parallel-axis theorem on each body: [[m I, −m S(r)], [m S(r), I_c + m(|r|² I − r rᵀ)]].
    ``point_masses`` is a sequence of (mass, position) added without rotational inertia.
    """
    s = params.ship
    bodies = [(s.mass, s.cog_body, s.inertia_cog)]
    for m, r, R, Iloc in crane_links(params, q):
        bodies.append((m, r, R @ Iloc @ R.T))
    for m, r in point_masses:
        bodies.append((m, np.asarray(r, float), np.zeros((3, 3))))
    M = np.zeros((6, 6))
    for m, r, Ic in bodies:
        S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        M[0:3, 0:3] += m * np.eye(3)
        M[0:3, 3:6] += -m * S
        M[3:6, 0:3] += m * S
        M[3:6, 3:6] += Ic + m * (r @ r * np.eye(3) - np.outer(r, r))
    return M


def critically_damped(params, crane_pose=(math.pi, 0.663, -0.995)):
    """Copy of ``params`` with heave, roll and pitch damping set near critical.

    Equilibria do not depend on damping; Table 4's R33 = 1e9 N s/m is 20x overdamped
    (time constant ~ R33/C33 = 214 s), which would make settling tests take hours of
    simulated time.  Surge, sway and yaw damping stay as in Table 4.
    """
    s = params.ship
    Mb = composite_spatial_inertia(params, crane_pose) + s.added_mass
    d33 = 2 * math.sqrt(s.C33 * Mb[2, 2])
    d44 = 2 * math.sqrt(s.C44 * Mb[3, 3])
    d55 = 2 * math.sqrt(s.C55 * Mb[4, 4])
    return params.replace(ship__D33=d33, ship__D44=d44, ship__D55=d55)


def zero_crossing_periods(t, y):
    """Periods from successive upward zero crossings of y(t) (linear interpolation)."""
    t = np.asarray(t)
    y = np.asarray(y)
    idx = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return np.diff(tc)
