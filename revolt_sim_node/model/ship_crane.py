"""User-facing view of the ship–crane rigid-body model: kinematics, Jacobians, mass matrix.

The hot path lives in :mod:`.kernel`; this class wraps the same functions for tests,
controllers and users' scripts (one implementation of the kinematics, not two).
"""
from __future__ import annotations

import numpy as np

from ..validation import finite_vector
from . import kernel as K
from .params import ModelParams, load_params


def pack_parameters(params: ModelParams, *, gravity: bool = True, hydrostatics: bool = True,
                    fixed_ship: bool = False, contact: bool = True) -> np.ndarray:
    """Flatten ``params`` into the kernel's parameter vector (layout in :mod:`.kernel`)."""
    s, c, sp, w, ct, co = params.ship, params.crane, params.spreader, params.wire, params.container, params.contact
    P = np.zeros(K.NP)
    P[K.P_G] = params.environment.gravity
    P[K.P_MSHIP] = s.mass
    P[K.P_RCG:K.P_RCG + 3] = s.cog_body
    P[K.P_IG:K.P_IG + 9] = s.inertia_cog.ravel()
    P[K.P_A:K.P_A + 36] = s.added_mass.ravel()
    P[K.P_D:K.P_D + 36] = s.damping.ravel()
    P[K.P_C33], P[K.P_C44], P[K.P_C55] = s.C33, s.C44, s.C55
    P[K.P_Z0] = s.deck_height
    P[K.P_L1], P[K.P_L2], P[K.P_H] = c.L1, c.L2, c.h
    P[K.P_BOFF], P[K.P_KCOG], P[K.P_NCOG] = c.base_cog_offset, c.boom_cog, c.jib_cog
    P[K.P_M1], P[K.P_M2], P[K.P_M3] = c.base_mass, c.boom_mass, c.jib_mass
    P[K.P_I1:K.P_I1 + 3] = c.base_inertia
    P[K.P_I2:K.P_I2 + 3] = c.boom_inertia
    P[K.P_I3:K.P_I3 + 3] = c.jib_inertia
    P[K.P_MS], P[K.P_SLEN], P[K.P_SWID], P[K.P_SHGT] = sp.mass, sp.length, sp.width, sp.height
    P[K.P_DRAG] = sp.drag_coefficient
    P[K.P_EA], P[K.P_WZETA] = w.EA, w.damping_ratio
    P[K.P_CTOP:K.P_CTOP + 3] = ct.top_centre
    P[K.P_CLEN], P[K.P_CWID], P[K.P_CHGT] = ct.length, ct.width, ct.height
    P[K.P_KC], P[K.P_ZC] = co.stiffness, co.damping_ratio
    P[K.P_MU], P[K.P_VEPS] = co.friction_coefficient, co.friction_velocity
    P[K.P_GRAV_ON] = float(gravity)
    P[K.P_HYDRO_ON] = float(hydrostatics)
    P[K.P_FIXED_SHIP] = float(fixed_ship)
    P[K.P_CONTACT_ON] = float(contact)
    return P


def _as_joints(q_c) -> np.ndarray:
    return finite_vector(q_c, 3, "q_c", "[slew, luff, knuckle]")


class ShipCraneModel:
    """Kinematics and inertia of ReVolt with the crane mounted at the body origin.

    All vectors are in the ship body frame ``revolt`` (DESIGN.md §2) unless a method
    says otherwise.  Quasi-velocities are ω = [v_b, ω_b, q̇_c] (body-frame velocities
    of the body origin, then joint rates).
    """

    LINKS = ("base", "boom", "jib")

    def __init__(self, params: ModelParams | None = None):
        self.params = params if params is not None else load_params()
        self.P = pack_parameters(self.params)
        # compile (or load from numba's cache) the kinematics now, not inside a control tick:
        # on a fresh machine the first call compiles for seconds, long enough to trip the
        # simulator's command watchdog if it happened in a node's first tick
        self.mass_matrix((0.0, 0.5, -0.5))
        self.tip_jacobian((0.0, 0.5, -0.5))
        # the controllers' compiled helpers too (the SVD one compiles for ~2 s on a cold cache)
        K.tip_in_world(np.zeros(6), np.array([0.0, 0.5, -0.5]), self.P)
        K.damped_inverse_3x3(np.eye(3), 1.0, 1.0)

    # -- kinematics ---------------------------------------------------------------
    def crane_points(self, q_c) -> dict[str, np.ndarray]:
        """Named points (body frame, m): luff joint, knuckle, tip and the three link CoGs."""
        G, _ = K.crane_frames(_as_joints(q_c), self.P)
        names = ("luff_joint", "knuckle", "tip", "base_cog", "boom_cog", "jib_cog")
        return {n: G[i].copy() for i, n in enumerate(names)}

    def crane_tip(self, q_c) -> np.ndarray:
        """Crane tip position in the body frame, m (reach r = L1 cos θ2 + L2 cos(θ2+θ3))."""
        G, _ = K.crane_frames(_as_joints(q_c), self.P)
        return G[2].copy()

    def tip_jacobian(self, q_c) -> np.ndarray:
        """3x3 Jacobian d(tip, body frame)/d q_c."""
        q = _as_joints(q_c)
        G, E = K.crane_frames(q, self.P)
        Jv, _ = K.joint_velocity_jacobians(G, E)
        return Jv[3].copy()

    def link_cogs(self, q_c) -> np.ndarray:
        """3x3 array, row i = CoG of base, boom, jib in the body frame, m."""
        G, _ = K.crane_frames(_as_joints(q_c), self.P)
        return G[3:6].copy()

    def link_inertias(self, q_c) -> np.ndarray:
        """(3, 3, 3) inertia tensors of base, boom, jib about their CoGs in body axes."""
        _, E = K.crane_frames(_as_joints(q_c), self.P)
        return K.link_inertias_body(E, self.P)

    # -- inertia ------------------------------------------------------------------
    def body_jacobians(self, q_c) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """[(mass, 3x3 inertia about CoG in body axes, 6x9 Jacobian ω → [v_cog, ω_body])].

        Ship first, then base, boom, jib (eq. 74–77).
        """
        q = _as_joints(q_c)
        G, E = K.crane_frames(q, self.P)
        Jv, Jw = K.joint_velocity_jacobians(G, E)
        inertias = K.link_inertias_body(E, self.P)
        ship = self.params.ship
        out = [(ship.mass, ship.inertia_cog, self._jacobian(ship.cog_body, np.zeros((3, 3)), np.zeros((3, 3))))]
        for i, m in enumerate(self.params.crane.link_masses):
            out.append((m, inertias[i], self._jacobian(G[3 + i], Jv[i], Jw[i])))
        return out

    @staticmethod
    def _jacobian(r, Jv_q, Jw_q) -> np.ndarray:
        J = np.zeros((6, 9))
        J[0:3, 0:3] = np.eye(3)
        J[0:3, 3:6] = -_skew(r)          # v + ω × r = v − S(r) ω
        J[0:3, 6:9] = Jv_q
        J[3:6, 3:6] = np.eye(3)
        J[3:6, 6:9] = Jw_q
        return J

    def mass_matrix(self, q_c) -> np.ndarray:
        """9x9 rigid-body B(q_c) (eq. 69–71) for ω = [v_b, ω_b, q̇_c]; no added mass."""
        B = np.zeros((9, 9))
        for m, I, J in self.body_jacobians(q_c):
            Mi = np.zeros((6, 6))
            Mi[0:3, 0:3] = m * np.eye(3)
            Mi[3:6, 3:6] = I
            B += J.T @ Mi @ J
        return 0.5 * (B + B.T)

    def added_mass(self) -> np.ndarray:
        """6x6 added mass A (Table 4) acting on the ship block."""
        return self.params.ship.added_mass

    @property
    def crane_mass(self) -> float:
        return float(np.sum(self.params.crane.link_masses))


def _skew(r) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
