"""Mooring at the quay (DESIGN §9 ``mooring: quay``): tension-only lines from
bollards on the quay to fairleads on the ship and compression-only fenders on the quay face.

Plant layer (numpy and the project's numba :func:`~.jit.jit`, no rclpy).  Frames as DESIGN §2:
world z up, origin on the calm water; the ship's body frame at deck level, midship, on the
centreline, x forward, y to port, z up; η = (x, y, z, φ, θ, ψ) with R = Rz(ψ) Ry(θ) Rx(φ).
The ship (ψ = 0 at the world origin) lies with its port side (+y) along the quay.

Lines (Fossen's notation, world vectors unless said): the fairlead at body point r_f is at
p_f = p + R r_f; the bollard b is world-fixed; d = |b − p_f|, u = (b − p_f)/d and

    T = k (d − L0) + c ḋ   when d > L0, else 0;   T is never negative (clipped at 0),

with k = EA / L0 and ḋ = −u · v_f, v_f = R (v + ω × r_f).  The line pulls the fairlead
towards the bollard: the body wrench is f_b = Rᵀ T u at r_f, m_b = r_f × f_b.

Fenders: the uncompressed face of a fender is a world-fixed point q on its axis (the normal
of the quay face, world −y, at the fender's height H_f out from the quay face).  The hull's
side at the berth is the body plane n_bᵀ r = h (n_b = body +y, h = B/2, the port side, flat
over the parallel midbody the fenders stand at).  The fender's compression is how deep its
face point lies inside that plane, measured along the hull's normal:

    δ = h − n_bᵀ r_q,  r_q = Rᵀ (q − p);      F = k_f δ + c_f δ̇  when δ > 0, else 0,

never pulling (clipped at 0), δ̇ = n_bᵀ (v + ω × r_q), and the force pushes the hull along
−n_b (frictionless contact: normal to the hull), applied on the line through r_q along n_b
(the moment is r_q × f_b).  This is the gradient of V = ½ k_f δ², so the undamped mooring is
conservative (:func:`mooring_potential`); for the ship's small yaw and roll at the berth the
hull normal is the quay's normal to within cos of a degree.

Packed tables (flat float arrays, one record of :data:`RECORD` numbers each, for the
kernel's parameter vector):

* line record: fairlead (body, 3, m), bollard (world, 3, m), k (N/m), L0 (m), c (N s/m);
* fender record: face point q (world, 3, m), hull normal n_b (body, 3, -), h (m), k_f (N/m),
  c_f (N s/m).

The builder (:func:`build_quay_mooring`) chooses each line's L0 so that it carries the
documented pretension at the ship's initial pose, and each fender's face position on the quay
face so that the fenders carry equal shares of the lines' net pull towards the quay there (a
millimetre or two of compression: the ship starts at rest against its fenders), see
:class:`QuayMooring`.

numba caches a compiled caller with its callees inside and does not see a change in another
file: after editing the compiled functions here, delete ``revolt_model/__pycache__/*.nb[ic]``
(the kernel's cache holds :func:`mooring_wrench`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .jit import jit
from .rotations import rot_zyx

#: Numbers per packed record (a line's and a fender's alike).
RECORD = 9
#: Room in the kernel's parameter vector: at most this many lines and fenders.
MAX_LINES = 8
MAX_FENDERS = 8
#: The lines of the quay mooring, in table order (model.yaml ``mooring``: ``<name>_fairlead``,
#: ``<name>_bollard``).
LINE_NAMES = ("head_line", "forward_spring", "aft_spring", "stern_line")

# record fields
_FAIR, _BOLL, _K, _L0, _C = 0, 3, 6, 7, 8          # line
_FACE, _NORMAL, _H, _KF, _CF = 0, 3, 6, 7, 8       # fender


# ---------------------------------------------------------------- compiled (kernel hot path)
@jit
def _line_tension(R, eta, nu, lines, a):
    """The line of record ``a`` at pose η (R = R(Θ)) and body twist ν: its tension
    T = k (d − L0) + c ḋ (N; 0 when slack, negative when the damping outruns the stretch: the
    callers clip it) and u (body frame), the unit vector from the fairlead to the bollard."""
    rx, ry, rz = lines[a], lines[a + 1], lines[a + 2]
    # b − p_f in the body frame: Rᵀ (b − p) − r_f
    ex = lines[a + 3] - eta[0]
    ey = lines[a + 4] - eta[1]
    ez = lines[a + 5] - eta[2]
    gx = R[0, 0] * ex + R[1, 0] * ey + R[2, 0] * ez - rx
    gy = R[0, 1] * ex + R[1, 1] * ey + R[2, 1] * ez - ry
    gz = R[0, 2] * ex + R[1, 2] * ey + R[2, 2] * ez - rz
    d = math.sqrt(gx * gx + gy * gy + gz * gz)
    stretch = d - lines[a + 7]
    if stretch <= 0.0 or d <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    ux, uy, uz = gx / d, gy / d, gz / d
    # fairlead velocity in the body frame: v + ω × r_f; ḋ = −u · v_f
    vx = nu[0] + nu[4] * rz - nu[5] * ry
    vy = nu[1] + nu[5] * rx - nu[3] * rz
    vz = nu[2] + nu[3] * ry - nu[4] * rx
    ddot = -(ux * vx + uy * vy + uz * vz)
    return lines[a + 6] * stretch + lines[a + 8] * ddot, ux, uy, uz


@jit
def _fender_contact(R, eta, fenders, a):
    """The fender of record ``a`` at pose η (R = R(Θ)): its compression δ = h − n_bᵀ r_q (m,
    negative: a gap) and r_q = Rᵀ (q − p), its face point in the body frame."""
    ex = fenders[a] - eta[0]
    ey = fenders[a + 1] - eta[1]
    ez = fenders[a + 2] - eta[2]
    qx = R[0, 0] * ex + R[1, 0] * ey + R[2, 0] * ez
    qy = R[0, 1] * ex + R[1, 1] * ey + R[2, 1] * ez
    qz = R[0, 2] * ex + R[1, 2] * ey + R[2, 2] * ez
    return fenders[a + 6] - (fenders[a + 3] * qx + fenders[a + 4] * qy + fenders[a + 5] * qz), qx, qy, qz


@jit
def mooring_wrench(eta, nu, lines, n_lines, fenders, n_fenders):
    """Body-frame force (N) and moment about the body origin (N m) of the lines and fenders
    on the ship at pose η with body twist ν = (v_b, ω_b); ``lines``/``fenders``: the packed
    tables (flat, :data:`RECORD` numbers a record), ``n_lines``/``n_fenders`` records used."""
    R = rot_zyx(eta[3], eta[4], eta[5])
    F = np.zeros(3)
    M = np.zeros(3)
    v0, v1, v2 = nu[0], nu[1], nu[2]
    w0, w1, w2 = nu[3], nu[4], nu[5]
    for i in range(n_lines):
        a = RECORD * i
        t, ux, uy, uz = _line_tension(R, eta, nu, lines, a)
        if t <= 0.0:
            continue
        rx, ry, rz = lines[a], lines[a + 1], lines[a + 2]
        fx, fy, fz = t * ux, t * uy, t * uz
        F[0] += fx
        F[1] += fy
        F[2] += fz
        M[0] += ry * fz - rz * fy
        M[1] += rz * fx - rx * fz
        M[2] += rx * fy - ry * fx
    for i in range(n_fenders):
        a = RECORD * i
        delta, qx, qy, qz = _fender_contact(R, eta, fenders, a)
        if delta <= 0.0:
            continue
        nx, ny, nz = fenders[a + 3], fenders[a + 4], fenders[a + 5]
        vx = v0 + w1 * qz - w2 * qy
        vy = v1 + w2 * qx - w0 * qz
        vz = v2 + w0 * qy - w1 * qx
        f = fenders[a + 7] * delta + fenders[a + 8] * (nx * vx + ny * vy + nz * vz)
        if f <= 0.0:
            continue
        fx, fy, fz = -f * nx, -f * ny, -f * nz
        F[0] += fx
        F[1] += fy
        F[2] += fz
        M[0] += qy * fz - qz * fy
        M[1] += qz * fx - qx * fz
        M[2] += qx * fy - qy * fx
    return F, M


@jit
def mooring_loads(eta, nu, lines, n_lines, fenders, n_fenders):
    """Each line's tension (N, ≥ 0) and each fender's compression δ (m, negative: a gap) at pose
    η and twist ν: the numbers :func:`mooring_wrench` applies, per record (the berth's limits,
    :mod:`.berth`, check them every tick)."""
    R = rot_zyx(eta[3], eta[4], eta[5])
    tensions = np.zeros(n_lines)
    compression = np.zeros(n_fenders)
    for i in range(n_lines):
        t = _line_tension(R, eta, nu, lines, RECORD * i)[0]
        tensions[i] = t if t > 0.0 else 0.0
    for i in range(n_fenders):
        compression[i] = _fender_contact(R, eta, fenders, RECORD * i)[0]
    return tensions, compression


# ---------------------------------------------------------------- Python side (telemetry, scene, energy)
@dataclass(frozen=True)
class MooringState:
    """The mooring at one instant: line tensions (N, ≥ 0), fender forces (N, ≥ 0) and
    compressions (m, > 0 when touching), and the world end points for the 3D scene."""
    line_names: tuple
    tensions: np.ndarray          # (n_lines,) N
    line_stretch: np.ndarray      # (n_lines,) m, d − L0 (negative: slack)
    fairleads: np.ndarray         # (n_lines, 3) m, world
    bollards: np.ndarray          # (n_lines, 3) m, world
    fender_forces: np.ndarray     # (n_fenders,) N
    fender_compression: np.ndarray  # (n_fenders,) m, δ (negative: a gap)
    fender_faces: np.ndarray      # (n_fenders, 3) m, world: the uncompressed face points q
    fender_contacts: np.ndarray   # (n_fenders, 3) m, world: the hull-side points opposite q


def mooring_state(eta, nu, mooring: "QuayMooring") -> MooringState:
    """Each line's tension and each fender's force at pose η and twist ν, with the world end
    points: the same rules as :func:`mooring_wrench` (one record at a time)."""
    eta = np.asarray(eta, dtype=float)
    nu = np.asarray(nu, dtype=float)
    R = rot_zyx(eta[3], eta[4], eta[5])
    p = eta[0:3]
    v, w = nu[0:3], nu[3:6]
    L = mooring.line_records
    tensions, stretch, fair, boll = [], [], [], []
    for rec in L:
        r = rec[_FAIR:_FAIR + 3]
        pf = p + R @ r
        g = rec[_BOLL:_BOLL + 3] - pf
        d = float(np.linalg.norm(g))
        s = d - rec[_L0]
        t = 0.0
        if s > 0.0 and d > 0.0:
            u_b = R.T @ (g / d)
            t = max(0.0, rec[_K] * s - rec[_C] * float(u_b @ (v + np.cross(w, r))))
        tensions.append(t)
        stretch.append(s)
        fair.append(pf)
        boll.append(rec[_BOLL:_BOLL + 3].copy())
    forces, comp, faces, contacts = [], [], [], []
    for rec in mooring.fender_records:
        q = rec[_FACE:_FACE + 3]
        rq = R.T @ (q - p)
        n = rec[_NORMAL:_NORMAL + 3]
        delta = rec[_H] - float(n @ rq)
        f = 0.0
        if delta > 0.0:
            f = max(0.0, rec[_KF] * delta + rec[_CF] * float(n @ (v + np.cross(w, rq))))
        forces.append(f)
        comp.append(delta)
        faces.append(q.copy())
        contacts.append(p + R @ (rq + delta * n))
    return MooringState(mooring.line_names, np.array(tensions), np.array(stretch), np.array(fair).reshape(-1, 3),
                        np.array(boll).reshape(-1, 3), np.array(forces), np.array(comp),
                        np.array(faces).reshape(-1, 3), np.array(contacts).reshape(-1, 3))


def mooring_potential(eta, mooring: "QuayMooring") -> float:
    """The elastic energy stored in the taut lines, ½ k (d − L0)², and the compressed fenders,
    ½ k_f δ² (J): the potential of the undamped mooring's forces."""
    s = mooring_state(eta, np.zeros(6), mooring)
    k = mooring.line_records[:, _K]
    kf = mooring.fender_records[:, _KF]
    return float(0.5 * np.sum(k * np.clip(s.line_stretch, 0.0, None) ** 2)
                 + 0.5 * np.sum(kf * np.clip(s.fender_compression, 0.0, None) ** 2))


# ---------------------------------------------------------------- the quay mooring (builder)
@dataclass(frozen=True)
class QuayMooring:
    """A built mooring: the packed line and fender records and what the builder chose.

    ``line_records`` (n_lines, 9), ``fender_records`` (n_fenders, 9): the kernel's tables
    (module docstring).  ``pose``: the ship pose the lines were pretensioned at;
    ``pretension`` (N): each line's tension there; ``quay_face_y`` (m, world): the quay face the
    fenders stand on (the mean of their mounts: the hull's trim and heel at ``pose`` stagger
    them by millimetres); ``fender_precompression`` (m): each fender's δ at ``pose``."""
    line_names: tuple
    line_records: np.ndarray
    fender_records: np.ndarray
    pose: np.ndarray
    pretension: np.ndarray
    quay_face_y: float
    fender_precompression: np.ndarray
    fender_rated_deflection: float
    line_mbl: float

    @property
    def n_lines(self) -> int:
        return int(self.line_records.shape[0])

    @property
    def n_fenders(self) -> int:
        return int(self.fender_records.shape[0])

    def tables(self) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's fixed-size tables: (MAX_LINES · 9,), (MAX_FENDERS · 9,), unused records zero."""
        lines = np.zeros(MAX_LINES * RECORD)
        fenders = np.zeros(MAX_FENDERS * RECORD)
        lines[:self.line_records.size] = self.line_records.ravel()
        fenders[:self.fender_records.size] = self.fender_records.ravel()
        return lines, fenders

    def loads(self, eta, nu) -> tuple[np.ndarray, np.ndarray]:
        """:func:`mooring_loads` of this mooring: (tensions N, fender compressions m)."""
        lines, fenders = self._tables
        return mooring_loads(np.asarray(eta, dtype=float), np.asarray(nu, dtype=float), lines, self.n_lines,
                             fenders, self.n_fenders)

    @cached_property
    def _tables(self):
        return self.tables()

    def wrench(self, eta, nu) -> tuple[np.ndarray, np.ndarray]:
        """:func:`mooring_wrench` of this mooring (body force N, moment N m about the body origin)."""
        lines, fenders = self.tables()
        return mooring_wrench(np.asarray(eta, dtype=float), np.asarray(nu, dtype=float), lines, self.n_lines,
                              fenders, self.n_fenders)


def line_stiffness(EA: float, L0: float) -> float:
    """k = EA / L0 (N/m) of a line of axial stiffness EA (N) and unstretched length L0 (m)."""
    return EA / L0


def pretensioned_length(distance: float, pretension: float, EA: float) -> float:
    """L0 (m) such that T = (EA / L0)(d − L0) equals ``pretension`` (N) at the distance d (m):
    L0 = d / (1 + T0 / EA)."""
    return distance / (1.0 + pretension / EA)


def build_quay_mooring(mp, eta0, *, ship_mass: float, hull_side_y: float) -> QuayMooring:
    """The quay mooring of the parameters ``mp`` (:class:`~.params.MooringParams`) with the ship
    at pose ``eta0``: every line pretensioned to ``mp.pretension_fraction`` · MBL there, and the
    fenders (on the quay face, ``fender_height`` out from it) placed so that each carries an
    equal share of the lines' net pull towards the quay at ``eta0``.

    ``ship_mass`` (kg): the mass of the line–ship and fender–ship systems whose fraction of
    critical damping the damping ratios give, c = 2 ζ √(k m); ``hull_side_y`` (m, body): the
    port side's plane, B/2."""
    eta0 = np.asarray(eta0, dtype=float)
    R = rot_zyx(eta0[3], eta0[4], eta0[5])
    p = eta0[0:3]
    EA = mp.line_ea_per_mbl * mp.line_mbl
    T0 = mp.pretension_fraction * mp.line_mbl
    lines, pull = [], np.zeros(3)
    for name in LINE_NAMES:
        r = np.asarray(getattr(mp, f"{name}_fairlead"), dtype=float)
        b = np.asarray(getattr(mp, f"{name}_bollard"), dtype=float)
        g = b - (p + R @ r)
        d = float(np.linalg.norm(g))
        if not d > 0.0:
            raise ValueError(f"mooring.{name}: the fairlead is on the bollard")
        L0 = pretensioned_length(d, T0, EA)
        k = line_stiffness(EA, L0)
        c = 2.0 * mp.line_damping_ratio * math.sqrt(k * ship_mass)
        lines.append(np.concatenate([r, b, [k, L0, c]]))
        pull += T0 * g / d
    lines = np.array(lines)
    # fenders: face points q_i = (x_i, y_q − H_f, z_f) on the quay face y = y_q
    kf = mp.fender_rated_reaction / mp.fender_rated_deflection
    cf = 2.0 * mp.fender_damping_ratio * math.sqrt(kf * ship_mass)
    n_b = np.array([0.0, 1.0, 0.0])
    n_w = R @ n_b
    xs = np.asarray(mp.fender_x, dtype=float)

    # each fender carries an equal share f of the lines' net pull towards the quay, so the ship
    # starts at rest: compression δ = f / k_f, and its face point q_i on its axis (x_i, ·, z_f)
    # where the hull side is δ deep (the faces line up to ~mm: the hull's trim and heel tilt
    # its side against the quay; symmetric x_i then balance the yaw moment too)
    if not pull[1] >= 0.0:
        raise ValueError("mooring: the lines push the ship off the quay at the initial pose "
                         f"(net world y pull {pull[1]:.1f} N); check the bollards' positions")
    f = pull[1] / (xs.size * n_w[1])
    delta = f / kf
    y_face = np.array([p[1] + (hull_side_y - delta - n_w[0] * (x - p[0]) - n_w[2] * (mp.fender_z - p[2])) / n_w[1]
                       for x in xs])
    q = np.column_stack([xs, y_face, np.full(xs.size, mp.fender_z)])
    dl = hull_side_y - (q - p) @ n_w
    y_q = float(np.mean(y_face)) + mp.fender_height
    fenders = np.column_stack([q, np.tile(n_b, (xs.size, 1)), np.full(xs.size, hull_side_y),
                               np.full(xs.size, kf), np.full(xs.size, cf)])
    if lines.shape[0] > MAX_LINES or fenders.shape[0] > MAX_FENDERS:
        raise ValueError(f"mooring: at most {MAX_LINES} lines and {MAX_FENDERS} fenders")
    return QuayMooring(LINE_NAMES, lines, fenders, eta0.copy(), np.full(len(LINE_NAMES), T0), float(y_q),
                       dl, float(mp.fender_rated_deflection), float(mp.line_mbl))
