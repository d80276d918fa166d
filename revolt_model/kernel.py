"""Hot path of the plant: state derivative and fixed-step RK4, compiled with numba.

Everything that runs every physics sub-step is here, written as scalar/small-array code
that numba compiles once (``cache=True``) and that also runs as plain Python with
``NUMBA_DISABLE_JIT=1`` for debugging.

Formulation (DESIGN.md §3).  Quasi-velocities ω = [v_b, ω_b, q̇_c]; kinetic energy
T = ½ ωᵀ B(q_c) ω with B = B_ship + Σ B_i; the added mass A adds to the ship block.
The crane joints are velocity sources, so only the ship's 6 rows are dynamic.  The state
holds the ship's generalized momentum p = (B_ss + A) ν + B_sc q̇_c (body frame, about the
body origin) and integrates the Kirchhoff / Boltzmann–Hamel equations

    ṗ_v = p_v × ω_b + F_b,      ṗ_ω = p_ω × ω_b + p_v × v_b + M_b,

then recovers ν = (B_ss + A)⁻¹ (p − B_sc q̇_c).  A step in q̇_c therefore conserves
momentum exactly (the ship recoils), which is what an ideal velocity source does.

State vector x (world frame unless said):
    0:6   η = [x, y, z, φ, θ, ψ] of the body origin (zyx Euler angles, rad)
    6:12  p = [p_v, p_ω] ship generalized momentum (body frame)
    12:15 q_c = [slew, luff, knuckle] (rad)
    15    L, unstretched wire length (m)
    16:19 spreader CoG position (m)
    19:22 spreader CoG velocity (m/s)
    22:24 z, the contact friction's bristle deflection (m; the contact surface's axes: the
          world's on the quay, the body's on deck; :func:`_friction`)
    24:   ξ, the fluid-memory states (``hydrodynamics: cummins``; none otherwise)
Input vector u (held constant over a control tick):
    0:3   q̇_c command (rad/s)      3   L̇ winch payout (m/s)
    4:7   external force on the ship at the body origin, world frame (N)
    7:10  external moment on the ship, world frame (N m)
    10:13 external force on the spreader, world frame (N)
    13:15 the wind at 10 m, world (m/s; ``P[P_WIND_ON]`` runs only, 0 otherwise; the Simulation
          fills it from its :class:`~.wind.WindField` at the tick's start)
    15:   optional: the first-order wave load on the ship (body frame, about the body
          origin; N, N m) sampled at every RK4 stage time of the tick, t0 + j h/2 for
          j = 0 … 2n (n sub-steps of h): 6 (2n + 1) values (:func:`wave_load_samples`)

Hydrodynamics (``P[P_CUMMINS]``): 0 = the thesis' Table 4 constants (linear C33/C44/C55 about
the design floating position, the ship's weight balanced by the design buoyancy); 1 = the
Cummins equation, (M + A(∞)) ν̇ + μ + D ν + τ_hs = τ_wave + …, with A(∞) in ``added_mass``,
the fluid memory μ = Cr ξ, ξ̇ = Ar ξ + Br ν (matrices in the tail of P after :data:`NP`),
the hull's own buoyancy τ_hs = τ0 − C_b (η − η_design) (buoyancy only: every weight, the
ship's at its CoG included, acts at its own height) and a linear viscous D.

Wind and current (``P[P_WIND_ON]``, ``P[P_CURRENT_ON]``, both 0 in the thesis'
runs, whose path is then unchanged): Fossen's (2021 §10.1) wind load on the hull's windage,
X = q C_X(γ) A_Fw, Y = q C_Y(γ) A_Lw, N = q C_N(γ) A_Lw L_oa, q = ½ ρ_a V_r², with
C_X = −c_x cos γ, C_Y = c_y sin γ, C_N = c_n sin 2γ of the ship's horizontal velocity relative
to the wind (:func:`_drag_form`: the signs for this project's y to port, z up), the lateral and
longitudinal force at the windage centroid's height; the current in the linear damping
D (ν − ν_c) and the fluid memory's input (relative velocity), and a quadratic drag of the same
form on the underwater areas at their centroid (:func:`_environment_loads`); the spreader's
quadratic air drag against the wind at its height (:func:`spreader_air_drag`) replaces the
linear one in a wind run.

Mooring (``P[P_MOORING_ON]``, DESIGN §9 ``mooring: quay``): the lines' and fenders' wrench of
:func:`.mooring.mooring_wrench` from the packed tables in P (``mooring_line_table``,
``mooring_fender_table``: up to :data:`.mooring.MAX_LINES` / ``MAX_FENDERS`` records), added to
the body-frame loads beside the external wrench.
"""
from __future__ import annotations

import math

import numpy as np

from .rotations import cross, euler_rate_matrix, rot_zyx

from .jit import jit
from .mooring import MAX_FENDERS, MAX_LINES, RECORD, mooring_wrench

# ---------------------------------------------------------------- layouts
NX = 24
X_ETA, X_P, X_Q, X_L, X_RS, X_VS, X_Z = 0, 6, 12, 15, 16, 19, 22
NU = 15
U_QD, U_LD, U_FSHIP, U_MSHIP, U_FSPR, U_WIND = 0, 3, 4, 7, 10, 13

# parameter vector P: one ordered table of (name, size); the offsets below and
# ship_crane.pack_parameters (which fills each entry by name) both derive from it
PARAMETERS = (
    ("gravity", 1),                # m/s², g
    ("ship_mass", 1),              # kg
    ("ship_cog", 3),               # m, ship CoG in the body frame
    ("ship_inertia", 9),           # kg m², about the CoG, body axes, row-major
    ("added_mass", 36),            # A (6x6, row-major)
    ("damping", 36),               # D (6x6, row-major)
    ("C33", 1), ("C44", 1), ("C55", 1),      # hydrostatic restoring
    ("deck_height", 1),            # m, body-origin z at the design floating position
    ("L1", 1), ("L2", 1), ("h", 1),          # m, crane geometry
    ("base_cog_offset", 1), ("boom_cog", 1), ("jib_cog", 1),   # m
    ("base_mass", 1), ("boom_mass", 1), ("jib_mass", 1),       # kg
    ("base_inertia", 3), ("boom_inertia", 3), ("jib_inertia", 3),   # kg m², (joint/luff axis, along arm, third)
    ("spreader_mass", 1), ("spreader_length", 1), ("spreader_width", 1), ("spreader_height", 1),
    ("spreader_drag", 1),          # N s/m, linear drag per axis
    ("wind", 3),                   # m/s, world: air velocity at the spreader
    ("wire_EA", 1), ("wire_damping_ratio", 1),
    ("container_top", 3),          # m, world: top-face centre
    ("container_length", 1), ("container_width", 1), ("container_height", 1),
    ("contact_stiffness", 1), ("contact_damping_ratio", 1),
    ("contact_friction", 1),       # -, μ_k (sliding)
    ("static_friction", 1),        # -, μ_s (breakaway; the slot of the regularised Coulomb law's speed before)
    ("gravity_on", 1), ("hydrostatics_on", 1), ("fixed_ship", 1), ("contact_on", 1),   # switches, 0/1
    # hydrodynamics: cummins (0 = thesis)
    ("cummins_on", 1),             # switch, 0/1
    ("buoyancy_stiffness", 36),    # C_b (6x6, row-major): the hull's buoyancy only, about the body origin
    ("design_buoyancy", 6),        # τ0: world force (N) and moments about the body origin (N m) at the design pose
    ("memory_states", 1),          # n_ξ, the fluid memory's order; Ar, Br, Cr follow NP in P
    ("seakeeping_yaw", 1),         # rad, ψ0: the seakeeping frame's heading (the ship's mean heading)
    # mooring at the quay (mooring.py; 0 = none): fixed-size tables of RECORD numbers a record
    ("mooring_on", 1),             # switch, 0/1
    ("mooring_lines", 1),          # n_lines used (≤ MAX_LINES)
    ("mooring_line_table", MAX_LINES * RECORD),       # fairlead (body, m), bollard (world, m), k (N/m), L0 (m), c (N s/m)
    ("mooring_fenders", 1),        # n_fenders used (≤ MAX_FENDERS)
    ("mooring_fender_table", MAX_FENDERS * RECORD),   # face point (world, m), hull normal (body), h (m), k_f (N/m), c_f (N s/m)
    # wind and current: every entry 0 unless the run has them (ship_crane.parameter_values)
    ("wind_on", 1),                # switch, 0/1
    ("air_density", 1),            # kg/m³, ρ_a
    ("wind_coefficients", 3),      # -, (c_x, c_y, c_n) of the hull's windage
    ("windage", 3),                # A_Fw (m²), A_Lw (m²), z_w (m, body z of the windage centroid)
    ("length_overall", 1),         # m, L_oa: the yaw moments' length
    ("wind_profile", 2),           # the NORSOK profile's C (-) for the run's U0, its lowest height (m)
    ("spreader_drag_coefficients", 3),   # -, C_d per world axis
    ("current_on", 1),             # switch, 0/1
    ("current_velocity", 2),       # m/s, world (vx, vy)
    ("water_density", 1),          # kg/m³, ρ_w
    ("current_coefficients", 3),   # -, (c_x, c_y, c_n) of the hull's underwater body
    ("underwater_areas", 3),       # A_Fc (m²), A_Lc (m²), z_c (m, body z of their centroid)
    # the loading job: where the contact surface is, what hangs below the spreader
    ("contact_frame", 1),          # 0: container_top in the world (the quay); 1: in the ship's body frame (the deck)
    ("payload_height", 1),         # m, a locked container's height below the spreader's bottom (0: empty)
    # stick-slip friction (_friction) and the corner guides (_guides)
    ("presliding_displacement", 1),   # m, the bristles' deflection at breakaway
    ("stribeck_velocity", 1),      # m/s
    ("contact_yaw", 1),            # rad, the contact box's heading in its frame (about its z)
    ("contact_guides", 1),         # switch, 0/1: the contact box has corner guides (a box's top, a fitted slot)
    ("load_yaw", 1),               # rad, the hanging load's world heading (held over a tick)
    ("load_yaw_free", 1),          # switch, 0/1: the load has a yaw (the rotator's run); 0: squared to the box
    ("flipper_geometry", 6),       # the spreader's flippers: clearance, straight, lead-in, capture, tip width (m), stiffness (N/m)
    ("slot_guide_geometry", 6),    # a slot's guides for a locked box: the same six
)


def _layout(table) -> tuple[dict[str, int], int]:
    """({name: offset}, total size) of an ordered (name, size) table, entries back to back."""
    offsets, at = {}, 0
    for name, size in table:
        if name in offsets or size < 1:
            raise ValueError(f"parameter table: {name!r} repeated or of size {size}")
        offsets[name], at = at, at + size
    return offsets, at


PARAMETER_OFFSET, NP = _layout(PARAMETERS)
#: Offsets as module-level ints (numba freezes globals into the compiled code as constants).
P_G = PARAMETER_OFFSET["gravity"]
P_MSHIP = PARAMETER_OFFSET["ship_mass"]
P_RCG = PARAMETER_OFFSET["ship_cog"]
P_IG = PARAMETER_OFFSET["ship_inertia"]
P_A = PARAMETER_OFFSET["added_mass"]
P_D = PARAMETER_OFFSET["damping"]
P_C33 = PARAMETER_OFFSET["C33"]
P_C44 = PARAMETER_OFFSET["C44"]
P_C55 = PARAMETER_OFFSET["C55"]
P_Z0 = PARAMETER_OFFSET["deck_height"]
P_L1 = PARAMETER_OFFSET["L1"]
P_L2 = PARAMETER_OFFSET["L2"]
P_H = PARAMETER_OFFSET["h"]
P_BOFF = PARAMETER_OFFSET["base_cog_offset"]
P_KCOG = PARAMETER_OFFSET["boom_cog"]
P_NCOG = PARAMETER_OFFSET["jib_cog"]
P_M1 = PARAMETER_OFFSET["base_mass"]
P_M2 = PARAMETER_OFFSET["boom_mass"]
P_M3 = PARAMETER_OFFSET["jib_mass"]
P_I1 = PARAMETER_OFFSET["base_inertia"]
P_I2 = PARAMETER_OFFSET["boom_inertia"]
P_I3 = PARAMETER_OFFSET["jib_inertia"]
P_MS = PARAMETER_OFFSET["spreader_mass"]
P_SLEN = PARAMETER_OFFSET["spreader_length"]
P_SWID = PARAMETER_OFFSET["spreader_width"]
P_SHGT = PARAMETER_OFFSET["spreader_height"]
P_DRAG = PARAMETER_OFFSET["spreader_drag"]
P_WIND = PARAMETER_OFFSET["wind"]
P_EA = PARAMETER_OFFSET["wire_EA"]
P_WZETA = PARAMETER_OFFSET["wire_damping_ratio"]
P_CTOP = PARAMETER_OFFSET["container_top"]
P_CLEN = PARAMETER_OFFSET["container_length"]
P_CWID = PARAMETER_OFFSET["container_width"]
P_CHGT = PARAMETER_OFFSET["container_height"]
P_KC = PARAMETER_OFFSET["contact_stiffness"]
P_CFRAME = PARAMETER_OFFSET["contact_frame"]
P_PAYH = PARAMETER_OFFSET["payload_height"]
P_MUS = PARAMETER_OFFSET["static_friction"]
P_ZBA = PARAMETER_OFFSET["presliding_displacement"]
P_VSTR = PARAMETER_OFFSET["stribeck_velocity"]
P_CYAW = PARAMETER_OFFSET["contact_yaw"]
P_GUIDES = PARAMETER_OFFSET["contact_guides"]
P_LYAW = PARAMETER_OFFSET["load_yaw"]
P_LYAW_FREE = PARAMETER_OFFSET["load_yaw_free"]
P_FLIP = PARAMETER_OFFSET["flipper_geometry"]
P_SLOT = PARAMETER_OFFSET["slot_guide_geometry"]
P_ZC = PARAMETER_OFFSET["contact_damping_ratio"]
P_MU = PARAMETER_OFFSET["contact_friction"]
P_GRAV_ON = PARAMETER_OFFSET["gravity_on"]
P_HYDRO_ON = PARAMETER_OFFSET["hydrostatics_on"]
P_FIXED_SHIP = PARAMETER_OFFSET["fixed_ship"]
P_CONTACT_ON = PARAMETER_OFFSET["contact_on"]
P_CUMMINS = PARAMETER_OFFSET["cummins_on"]
P_CB = PARAMETER_OFFSET["buoyancy_stiffness"]
P_TAU0 = PARAMETER_OFFSET["design_buoyancy"]
P_NMEM = PARAMETER_OFFSET["memory_states"]
P_PSI0 = PARAMETER_OFFSET["seakeeping_yaw"]
P_MOORING_ON = PARAMETER_OFFSET["mooring_on"]
P_NLINES = PARAMETER_OFFSET["mooring_lines"]
P_LINES = PARAMETER_OFFSET["mooring_line_table"]
P_NFENDERS = PARAMETER_OFFSET["mooring_fenders"]
P_FENDERS = PARAMETER_OFFSET["mooring_fender_table"]
P_WIND_ON = PARAMETER_OFFSET["wind_on"]
P_RHO_A = PARAMETER_OFFSET["air_density"]
P_CWIND = PARAMETER_OFFSET["wind_coefficients"]
P_AWIND = PARAMETER_OFFSET["windage"]
P_LOA = PARAMETER_OFFSET["length_overall"]
P_WPROF = PARAMETER_OFFSET["wind_profile"]
P_SCD = PARAMETER_OFFSET["spreader_drag_coefficients"]
P_CURRENT_ON = PARAMETER_OFFSET["current_on"]
P_VCUR = PARAMETER_OFFSET["current_velocity"]
P_RHO_W = PARAMETER_OFFSET["water_density"]
P_CCUR = PARAMETER_OFFSET["current_coefficients"]
P_ACUR = PARAMETER_OFFSET["underwater_areas"]

# observation vector (see observe())
O_TIP = 0          # 3 tip position, world
O_VTIP = 3         # 3 tip velocity, world
O_NU = 6           # 6 ship body twist
O_TENSION = 12
O_STRETCH = 13
O_CONTACT = 14     # normal contact force on the spreader, N
O_WIRELEN = 15     # tip-to-spreader distance, m
O_GUIDE_MZ = 16    # the guides' yaw moment on the load about world z, N m (at the held load_yaw)
O_GUIDE_KZ = 17    # its stiffness −∂M/∂ψ, N m/rad (the yaw plant integrates it implicitly)
O_GUIDE_CZ = 18    # its damping on the yaw rate, N m s/rad
NO = 19


# ---------------------------------------------------------------- small math
@jit
def mv(A, x):
    """3x3 matrix times 3-vector (A may be any layout)."""
    out = np.empty(3)
    for r in range(3):
        out[r] = A[r, 0] * x[0] + A[r, 1] * x[1] + A[r, 2] * x[2]
    return out


@jit
def mtv(A, x):
    """Transpose of a 3x3 matrix times 3-vector."""
    out = np.empty(3)
    for c in range(3):
        out[c] = A[0, c] * x[0] + A[1, c] * x[1] + A[2, c] * x[2]
    return out


@jit
def solve_spd(A, b):
    """Solve A x = b for a small symmetric positive definite A (Cholesky, no pivoting)."""
    n = A.shape[0]
    Lc = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= Lc[j, k] * Lc[j, k]
        Lc[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= Lc[i, k] * Lc[j, k]
            Lc[i, j] = s / Lc[j, j]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= Lc[i, k] * y[k]
        y[i] = s / Lc[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= Lc[k, i] * x[k]
        x[i] = s / Lc[i, i]
    return x


# ---------------------------------------------------------------- crane kinematics
@jit
def crane_frames(q, P):
    """Crane geometry in the ship body frame for joint angles q = [slew, luff, knuckle].

    Returns (G, E): G rows are points [luff joint p2, knuckle p3, tip, base CoG r1,
    boom CoG r2, jib CoG r3]; E rows are unit vectors [slew axis a1 (= body z),
    luff/knuckle axis a2, boom direction u2, jib direction u3, horizontal boom
    direction xs, slew-frame lateral ys].
    """
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    L1, L2, h = P[P_L1], P[P_L2], P[P_H]
    E = np.empty((6, 3))
    # a1 = body z
    E[0, 0] = 0.0
    E[0, 1] = 0.0
    E[0, 2] = 1.0
    # a2 = -ys, positive luff raises the boom
    E[1, 0] = s1
    E[1, 1] = -c1
    E[1, 2] = 0.0
    # u2 = c2 xs + s2 z
    E[2, 0] = c2 * c1
    E[2, 1] = c2 * s1
    E[2, 2] = s2
    # u3 = c23 xs + s23 z
    E[3, 0] = c23 * c1
    E[3, 1] = c23 * s1
    E[3, 2] = s23
    E[4, 0] = c1
    E[4, 1] = s1
    E[4, 2] = 0.0
    E[5, 0] = -s1
    E[5, 1] = c1
    E[5, 2] = 0.0
    G = np.empty((6, 3))
    for k in range(3):
        p2 = h * E[0, k]
        p3 = p2 + L1 * E[2, k]
        G[0, k] = p2
        G[1, k] = p3
        G[2, k] = p3 + L2 * E[3, k]
        G[3, k] = -P[P_BOFF] * E[4, k]
        G[4, k] = p2 + P[P_KCOG] * E[2, k]
        G[5, k] = p3 + P[P_NCOG] * E[3, k]
    return G, E


@jit
def tip_in_world(eta, q, P):
    """Crane tip (m, world) with the ship at pose η = [x, y, z, φ, θ, ψ] and joints q:
    c + R(φ, θ, ψ) r_tip(q).  One compiled call for controllers that need it often."""
    G, _ = crane_frames(q, P)
    R = rot_zyx(eta[3], eta[4], eta[5])
    out = np.empty(3)
    for i in range(3):
        out[i] = eta[i] + R[i, 0] * G[2, 0] + R[i, 1] * G[2, 1] + R[i, 2] * G[2, 2]
    return out


@jit
def link_inertias_body(E, P):
    """Inertia tensors (3x3 each) of base, boom and jib about their CoGs, body axes."""
    I = np.zeros((3, 3, 3))
    # principal axes per link: (x, y, z) of the app. A link frames
    ax = np.empty((3, 3, 3))
    # base: x = luff-axis direction (ys), y = horizontal along the boom (xs), z = slew axis
    for k in range(3):
        ax[0, 0, k] = E[5, k]
        ax[0, 1, k] = E[4, k]
        ax[0, 2, k] = E[0, k]
    # boom: x = joint axis a2, y = u2, z = a2 x u2
    n2 = cross(E[1], E[2])
    n3 = cross(E[1], E[3])
    for k in range(3):
        ax[1, 0, k] = E[1, k]
        ax[1, 1, k] = E[2, k]
        ax[1, 2, k] = n2[k]
        ax[2, 0, k] = E[1, k]
        ax[2, 1, k] = E[3, k]
        ax[2, 2, k] = n3[k]
    base = (P_I1, P_I2, P_I3)
    for i in range(3):
        for a in range(3):
            Ia = P[base[i] + a]
            for r in range(3):
                for c in range(3):
                    I[i, r, c] += Ia * ax[i, a, r] * ax[i, a, c]
    return I


@jit
def joint_velocity_jacobians(G, E):
    """Joint-space Jacobians (body frame) of the three link CoGs and the tip.

    Returns (Jv, Jw): Jv[i] is the 3x3 map q̇_c → linear velocity of point i
    (i = base CoG, boom CoG, jib CoG, tip) relative to the ship; Jw[i] the 3x3 map
    q̇_c → angular velocity of link i (i = base, boom, jib).
    """
    Jv = np.zeros((4, 3, 3))
    Jw = np.zeros((3, 3, 3))
    a1 = E[0]
    a2 = E[1]
    pts = (G[3], G[4], G[5], G[2])
    for i in range(4):
        r = pts[i]
        c1 = cross(a1, r)
        for k in range(3):
            Jv[i, k, 0] = c1[k]
        if i >= 1:
            d = r - G[0]
            c2 = cross(a2, d)
            for k in range(3):
                Jv[i, k, 1] = c2[k]
        if i >= 2:
            d = r - G[1]
            c3 = cross(a2, d)
            for k in range(3):
                Jv[i, k, 2] = c3[k]
    for i in range(3):
        for k in range(3):
            Jw[i, k, 0] = a1[k]
        if i >= 1:
            for k in range(3):
                Jw[i, k, 1] = a2[k]
        if i >= 2:
            for k in range(3):
                Jw[i, k, 2] = a2[k]
    return Jv, Jw


@jit
def ship_block(G, Ilinks, P):
    """Rigid-body ship block B_ss (6x6, about the body origin) of ship + crane, no added mass."""
    masses = (P[P_M1], P[P_M2], P[P_M3])
    cogs = (G[3], G[4], G[5])
    mtot = P[P_MSHIP]
    c = np.empty(3)
    IO = np.empty((3, 3))
    rcg = P[P_RCG:P_RCG + 3]
    for k in range(3):
        c[k] = P[P_MSHIP] * rcg[k]
    for r in range(3):
        for cc in range(3):
            IO[r, cc] = P[P_IG + 3 * r + cc]
    _add_point_inertia(IO, P[P_MSHIP], rcg)
    for i in range(3):
        m = masses[i]
        mtot += m
        for k in range(3):
            c[k] += m * cogs[i][k]
        for r in range(3):
            for cc in range(3):
                IO[r, cc] += Ilinks[i, r, cc]
        _add_point_inertia(IO, m, cogs[i])
    B = np.zeros((6, 6))
    for k in range(3):
        B[k, k] = mtot
    # [[M I, -S(c)], [S(c), I_O]]
    B[0, 4] = c[2]
    B[0, 5] = -c[1]
    B[1, 3] = -c[2]
    B[1, 5] = c[0]
    B[2, 3] = c[1]
    B[2, 4] = -c[0]
    for r in range(3):
        for cc in range(3):
            B[3 + r, cc] = B[cc, 3 + r]
            B[3 + r, 3 + cc] = IO[r, cc]
    return B


@jit
def seakeeping_jacobian(eta, P):
    """J (6×6) with η̇_sk = J ν: the seakeeping frame's velocity (the world turned by ψ0, then
    the Euler-angle rates) of the body twist ν: blkdiag(Rz(ψ0)ᵀ R, T)."""
    return _seakeeping_jacobian(rot_zyx(eta[3], eta[4], eta[5]), euler_rate_matrix(eta[3], eta[4]), P)


@jit
def _seakeeping_jacobian(R, T, P):
    c0 = math.cos(P[P_PSI0])
    s0 = math.sin(P[P_PSI0])
    J = np.zeros((6, 6))
    for c in range(3):
        J[0, c] = c0 * R[0, c] + s0 * R[1, c]
        J[1, c] = -s0 * R[0, c] + c0 * R[1, c]
        J[2, c] = R[2, c]
        for r in range(3):
            J[3 + r, 3 + c] = T[r, c]
    return J


@jit
def _seakeeping_jacobian_rate(J, eta, nu):
    """J̇ along the motion: the linear block Rz(ψ0)ᵀ R S(ω), the angular block Ṫ(φ, θ)."""
    w = nu[3:6]
    Jd = np.zeros((6, 6))
    # d/dt (Rz0ᵀ R) = (Rz0ᵀ R) S(ω), S(ω) x = ω × x
    for r in range(3):
        a0, a1, a2 = J[r, 0], J[r, 1], J[r, 2]
        Jd[r, 0] = a1 * w[2] - a2 * w[1]
        Jd[r, 1] = a2 * w[0] - a0 * w[2]
        Jd[r, 2] = a0 * w[1] - a1 * w[0]
    # (φ̇, θ̇) = rows 0 and 1 of T ω, T = J's angular block
    phid = J[3, 3] * w[0] + J[3, 4] * w[1] + J[3, 5] * w[2]
    thd = J[4, 3] * w[0] + J[4, 4] * w[1] + J[4, 5] * w[2]
    cf, sf = math.cos(eta[3]), math.sin(eta[3])
    ct, st = math.cos(eta[4]), math.sin(eta[4])
    tt = st / ct
    sec2 = 1.0 / (ct * ct)
    # ∂T/∂φ φ̇ + ∂T/∂θ θ̇ for T = [[1, sφ tθ, cφ tθ], [0, cφ, −sφ], [0, sφ/cθ, cφ/cθ]]
    Jd[3, 4] = cf * tt * phid + sf * sec2 * thd
    Jd[3, 5] = -sf * tt * phid + cf * sec2 * thd
    Jd[4, 4] = -sf * phid
    Jd[4, 5] = -cf * phid
    Jd[5, 4] = cf / ct * phid + sf * st * sec2 * thd
    Jd[5, 5] = -sf / ct * phid + cf * st * sec2 * thd
    return Jd


@jit
def added_mass_body(eta, P):
    """Jᵀ A(∞) J: the seakeeping-frame added mass on the body twist (``hydrodynamics: cummins``)."""
    return _added_mass_on_twist(seakeeping_jacobian(eta, P), P)


@jit
def _added_mass_on_twist(J, P):
    AJ = np.zeros((6, 6))
    for r in range(6):
        for c in range(6):
            acc = 0.0
            for k in range(6):
                acc += P[P_A + 6 * r + k] * J[k, c]
            AJ[r, c] = acc
    out = np.zeros((6, 6))
    for r in range(6):
        for c in range(6):
            acc = 0.0
            for k in range(6):
                acc += J[k, r] * AJ[k, c]
            out[r, c] = acc
    return out


@jit
def _add_point_inertia(IO, m, r):
    rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    for a in range(3):
        for b in range(3):
            IO[a, b] += m * ((rr if a == b else 0.0) - r[a] * r[b])


@jit
def crane_relative_momentum(G, Ilinks, Jv, Jw, qd, P):
    """B_sc q̇_c: momentum about the body origin of the crane's motion relative to the ship."""
    masses = (P[P_M1], P[P_M2], P[P_M3])
    cogs = (G[3], G[4], G[5])
    pc = np.zeros(6)
    for i in range(3):
        m = masses[i]
        vr = mv(Jv[i], qd)
        wr = mv(Jw[i], qd)
        rxv = cross(cogs[i], vr)
        Iw = mv(Ilinks[i], wr)
        for k in range(3):
            pc[k] += m * vr[k]
            pc[3 + k] += m * rxv[k] + Iw[k]
    return pc


# ---------------------------------------------------------------- wind and current
@jit
def _drag_form(ur, vr, rho, c_x, c_y, c_n, A_F, A_L, L_oa):
    """(X, Y, N) of Fossen's (2021 §10.1) symmetric-ship form for a ship moving at (ur, vr)
    (m/s, the yaw frame: x along the heading, y to port) relative to the fluid of density rho:
    q = ½ ρ V_r², γ = atan2(v_r, u_r) the angle of the relative flow's origin from the bow
    (Fossen's γ_r = −atan2(v_r, u_r) with his y to starboard), X = −c_x cos γ q A_F,
    Y = −c_y sin γ q A_L, N = −c_n sin 2γ q A_L L_oa (Fossen's Y and N with y and z turned
    over: the load pushes the ship where the fluid goes, and an oblique flow turns the bow
    downstream, broadside on)."""
    V2 = ur * ur + vr * vr
    if V2 == 0.0:
        return 0.0, 0.0, 0.0
    g = math.atan2(vr, ur)
    q = 0.5 * rho * V2
    return -c_x * math.cos(g) * q * A_F, -c_y * math.sin(g) * q * A_L, -c_n * math.sin(2.0 * g) * q * A_L * L_oa


@jit
def _add_fluid_load(fx, fy, us, vs, c, s, R, rho, P, coef, areas, Fb, Mb):
    """One fluid's quadratic hull load (world fluid velocity (fx, fy) m/s; the ship's horizontal
    velocity (us, vs) in the yaw frame of heading (c, s) = (cos ψ, sin ψ)) into (Fb, Mb): body
    frame, about the body origin, the horizontal force at the area centroid (0, 0, z) and the
    yaw moment about world z."""
    uf = c * fx + s * fy
    vf = -s * fx + c * fy
    X, Y, N = _drag_form(us - uf, vs - vf, rho, P[coef], P[coef + 1], P[coef + 2], P[areas], P[areas + 1], P[P_LOA])
    Fw = np.empty(3)
    Fw[0] = c * X - s * Y
    Fw[1] = s * X + c * Y
    Fw[2] = 0.0
    fb = mtv(R, Fw)
    z = P[areas + 2]
    for k in range(3):
        Fb[k] += fb[k]
        Mb[k] += R[2, k] * N            # Rᵀ (0, 0, N)
    # (0, 0, z) × fb
    Mb[0] -= z * fb[1]
    Mb[1] += z * fb[0]


@jit
def _environment_loads(eta, R, v, u, P, Fb, Mb):
    """The wind's and the current's quadratic loads on the hull, added to (Fb, Mb) (body
    frame, about the body origin); ``v``: the body origin's body-frame velocity."""
    c = math.cos(eta[5])
    s = math.sin(eta[5])
    vw = mv(R, v)
    us = c * vw[0] + s * vw[1]
    vs = -s * vw[0] + c * vw[1]
    if P[P_WIND_ON] != 0.0:
        _add_fluid_load(u[U_WIND], u[U_WIND + 1], us, vs, c, s, R, P[P_RHO_A], P, P_CWIND, P_AWIND, Fb, Mb)
    if P[P_CURRENT_ON] != 0.0:
        _add_fluid_load(P[P_VCUR], P[P_VCUR + 1], us, vs, c, s, R, P[P_RHO_W], P, P_CCUR, P_ACUR, Fb, Mb)


@jit
def environment_wrench(eta, nu, u, P):
    """The wind's and the current's quadratic hull loads (6: body frame, about the body origin;
    N, N m) for pose η, body twist ν and input u (the wind at u[U_WIND:U_WIND + 2])."""
    R = rot_zyx(eta[3], eta[4], eta[5])
    Fb = np.zeros(3)
    Mb = np.zeros(3)
    _environment_loads(eta, R, nu[0:3], u, P, Fb, Mb)
    out = np.empty(6)
    for k in range(3):
        out[k] = Fb[k]
        out[3 + k] = Mb[k]
    return out


@jit
def spreader_air_drag(rs, vs, u, P):
    """The spreader's quadratic air drag (3, N, world): ½ ρ_a C_d,i A_i |v_r,i| v_r,i per world
    axis, A = (width·height, length·height, length·width) the box's projected areas (its
    length along world x), v_r = w(z) − v_s, w(z) the wind at 10 m (u[U_WIND:]) scaled by the
    NORSOK profile 1 + C ln(z/10) at the spreader's height z (not below the profile's lowest)."""
    z = rs[2]
    if z < P[P_WPROF + 1]:
        z = P[P_WPROF + 1]
    f = 1.0 + P[P_WPROF] * math.log(z / 10.0)
    L, W, H = P[P_SLEN], P[P_SWID], P[P_SHGT]
    A = (W * H, L * H, L * W)
    out = np.empty(3)
    for k in range(3):
        wk = f * u[U_WIND + k] if k < 2 else 0.0
        vr = wk - vs[k]
        out[k] = 0.5 * P[P_RHO_A] * P[P_SCD + k] * A[k] * abs(vr) * vr
    return out


# ---------------------------------------------------------------- dynamics
@jit
def _friction(vt0, vt1, z0, z1, fn, P, m, dz):
    """Elasto-plastic stick-slip friction (Dupont, Hayward, Armstrong & Altpeter 2002): the
    tangential force (f0, f1) on the load (N, the surface's axes) for its slip velocity
    (vt0, vt1) (m/s) relative to the surface, bristle deflection z (m) and normal force fn (N);
    writes ż into dz[0:2].

        ż = v − α(z, v) |v| z / z_ss(v),   F = −fn (σ0 z) − c_t ż,
        z_ss(v) = g(v) / σ0,   g(v) = μ_k + (μ_s − μ_k) exp(−(|v| / v_s)²),   σ0 = μ_s / z_b

    α = 0 (purely elastic: the bristles store the displacement and give it back, no slip) while
    |z| ≤ z_ba = 0.9 μ_k / σ0 or z points against v (unloading), rising smoothly to 1 at z_ss
    (full sliding at g(v) fn).  So a load under a tangential force below the breakaway stays
    put however that force oscillates (LuGre, without the α, drifts under such a load).  c_t
    damps the bristles' presliding oscillation (critically, contact_damping_ratio, for the
    load's mass m on the stiffness σ0 fn)."""
    mus = P[P_MUS]
    muk = P[P_MU]
    sigma0 = mus / P[P_ZBA]
    vn = math.sqrt(vt0 * vt0 + vt1 * vt1)
    r = vn / P[P_VSTR]
    zss = (muk + (mus - muk) * math.exp(-r * r)) / sigma0
    zba = 0.9 * muk / sigma0
    zn = math.sqrt(z0 * z0 + z1 * z1)
    alpha = 0.0
    if z0 * vt0 + z1 * vt1 > 0.0 and zn > zba:
        if zn >= zss:
            alpha = 1.0
        else:
            alpha = 0.5 + 0.5 * math.sin(math.pi * ((zn - 0.5 * (zss + zba)) / (zss - zba)))
    rate = alpha * vn / zss
    dz[0] = vt0 - rate * z0
    dz[1] = vt1 - rate * z1
    ct = 2.0 * P[P_ZC] * math.sqrt(sigma0 * fn * m)
    return -fn * sigma0 * z0 - ct * dz[0], -fn * sigma0 * z1 - ct * dz[1]


#: m: a corner beyond the guides' capture rests on the guide's top while the load's bottom is
#: within this of the top's height (the crane's hook load, a 5 t box and the 1.5 t spreader,
#: resting on the slot guides' tops compresses the contact by 1.3 cm), or wherever the face would
#: be pressed deeper than the top.  Otherwise the guide's face stands between the corner and the
#: top: the face law holds it (continuous in the displacement).  Without this bound a corner pushed out past the
#: capture while the flippers still reached below the roof (an empty spreader lifting off a rolling
#: deck box) was put on the tops 0.25 m above it at once: 1.2 MN of contact, the spreader thrown up
#: at 6.7 m/s and the wire snatched to 7 x its weight.
TIP_CONTACT_BAND = 0.03


@jit
def _guides(u, v, wu, wv, e_yaw, zeta, vz, m, P):
    """The corner guides' load on the hanging body (docs/guides.md), in the contact box's axes:
    returns (F_u, F_v, F_z) (N), the yaw moment about the load's centre (N m, +z), its
    stiffness −∂M/∂ψ (N m/rad), its yaw damping (N m s/rad) and the height of the guides' tips
    above the top (m) if a corner is beyond the capture, over a tip, else 0; scalars only (no
    allocation).

    (u, v): the load's centre from the box's top centre, along and across the box (m), (wu, wv)
    its horizontal velocity (m/s, the box's axes), e_yaw its heading relative to the box's
    (rad, taken modulo a half turn: the corner castings are symmetric), zeta the load's bottom
    above the box's top (m), vz its vertical velocity relative to the box (m/s).

    At each of the four corners a face along and one across the box, at the box's corner
    (ISO 668's corner fittings are within 0.1 m of it): an empty spreader's flippers (outside
    the load, reaching below it: they catch the box's corner when the load's corner is
    displaced inward) or a locked box's slot guides (outside the slot, standing above it: they
    catch the box's corner displaced outward).  A face's clearance from the box at the mating
    plane's height ζ is c(ζ) = clearance for ζ ≤ straight, flaring by tan β = (capture −
    clearance) / lead-in above it; where the corner's displacement d toward the face exceeds
    c(ζ) the face pushes with N = k (d − c) cos β + damping, horizontally N cos β back toward
    alignment and N sin β up (the slope carries the load).  A corner beyond the capture
    (capture < d < capture + tip width) with the load's bottom within :data:`TIP_CONTACT_BAND` of
    the tips, or with the face pressed deeper than the top, sits on the guide's tip, h = straight
    + lead-in above the top: :func:`_surface_loads` lets the load rest there as on the top (the
    same normal law and friction), raised by h; otherwise the face's law holds such a corner.  Friction on the guides' faces is not modelled."""
    g0 = P_SLOT if P[P_PAYH] > 0.0 else P_FLIP
    side = 1.0 if P[P_PAYH] > 0.0 else -1.0       # slot guides on the box (+), flippers on the load (−)
    c0, hs, hl, cap, tip, k = P[g0], P[g0 + 1], P[g0 + 2], P[g0 + 3], P[g0 + 4], P[g0 + 5]
    htot = hs + hl
    fu = 0.0
    fv = 0.0
    fz = 0.0
    mz = 0.0
    kz = 0.0
    cz = 0.0
    tips = 0.0
    if zeta >= htot or zeta <= -P[P_CHGT]:
        return fu, fv, fz, mz, kz, cz, tips
    tanb = (cap - c0) / hl
    if zeta > hs:
        c = c0 + (zeta - hs) * tanb
        cosb = 1.0 / math.sqrt(1.0 + tanb * tanb)
        sinb = tanb * cosb
        dcdz = tanb
    else:
        c = c0
        cosb = 1.0
        sinb = 0.0
        dcdz = 0.0
    cg = 2.0 * P[P_ZC] * math.sqrt(k * m)
    ce = math.cos(e_yaw)
    se = math.sin(e_yaw)
    a = 0.5 * P[P_CLEN]
    b = 0.5 * P[P_CWID]
    for corner in range(4):
        sx = 1.0 if corner == 0 or corner == 3 else -1.0
        sy = 1.0 if corner < 2 else -1.0
        rx = ce * sx * a - se * sy * b            # the load's corner from its centre (box axes)
        ry = se * sx * a + ce * sy * b
        ex = u + rx - sx * a                      # its displacement from the box's corner
        ey = v + ry - sy * b
        over = 0.0
        for axis in range(2):
            s_ = sx if axis == 0 else sy
            e = ex if axis == 0 else ey
            ed = wu if axis == 0 else wv
            d = side * s_ * e                     # toward the face
            pen = (d - c) * cosb
            if d > cap and (zeta >= htot - TIP_CONTACT_BAND or pen >= htot - zeta):
                # on the guide's top (or past it): of the face and the top the shallower contact holds
                if d - cap < tip and d - cap > over:
                    over = d - cap
                continue
            if pen <= 0.0:
                continue
            rate = (side * s_ * ed - dcdz * vz) * cosb
            n = k * pen + cg * rate
            if n <= 0.0:
                continue
            fh = -side * s_ * n * cosb
            fz += n * sinb
            k2 = k * cosb * cosb
            c2 = cg * cosb * cosb
            if axis == 0:
                fu += fh
                mz -= ry * fh
                kz += k2 * ry * ry
                cz += c2 * ry * ry
            else:
                fv += fh
                mz += rx * fh
                kz += k2 * rx * rx
                cz += c2 * rx * rx
        if over > 0.0:
            tips = htot
    return fu, fv, fz, mz, kz, cz, tips


@jit
def _surface_loads(d0, d1, d2, w0, w1, w2, yaw, zb, P, m, dz):
    """The contact box's load on the hanging body in the box's frame's axes: (F_x, F_y, F_z) (N)
    of the penalty normal force on its top, the stick-slip friction (ż into dz) and the guides
    (if the box has them), and the guides' yaw moment, stiffness and damping (scalars).
    (d0, d1, d2): the load's centre (the spreader's CoG) from the top's centre, (w0, w1, w2) its
    velocity relative to the box's surface point under it, ``yaw`` its heading in the frame's
    axes (rad), ``zb`` the friction's bristle deflection (2)."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    cy = math.cos(P[P_CYAW])
    sy = math.sin(P[P_CYAW])
    u = cy * d0 + sy * d1                         # along and across the box
    v = -sy * d0 + cy * d1
    zeta = d2 - 0.5 * P[P_SHGT] - P[P_PAYH]    # the load's bottom above the top
    pen = -zeta
    touching = False
    if pen > 0.0 and pen < P[P_CHGT]:
        if abs(u) < 0.5 * (P[P_SLEN] + P[P_CLEN]) and abs(v) < 0.5 * (P[P_SWID] + P[P_CWID]):
            cc = 2.0 * P[P_ZC] * math.sqrt(P[P_KC] * m)
            fn = P[P_KC] * pen - cc * w2
            if fn > 0.0:
                touching = True
                fz = fn
                fx, fy = _friction(w0, w1, zb[0], zb[1], fn, P, m, dz)
    if not touching:
        # off the surface the bristles relax (in 0.05 s, five physics steps): the next touchdown starts unloaded
        dz[0] = -zb[0] / 0.05
        dz[1] = -zb[1] / 0.05
    mz = 0.0
    kz = 0.0
    czz = 0.0
    if P[P_GUIDES] != 0.0:
        e = 0.0
        if P[P_LYAW_FREE] != 0.0:
            e = yaw - P[P_CYAW]
            e -= math.pi * math.floor(e / math.pi + 0.5)
        gu, gv, gz, mz, kz, czz, tips = _guides(u, v, cy * w0 + sy * w1, -sy * w0 + cy * w1, e, zeta, w2, m, P)
        fx += cy * gu - sy * gv
        fy += sy * gu + cy * gv
        fz += gz
        pt = tips - zeta
        if tips > 0.0 and not touching and pt > 0.0:
            # resting on the guides' tips (a corner beyond their capture): as on the top, raised by
            # their height, steel on steel (the same bristles)
            fn = P[P_KC] * pt - 2.0 * P[P_ZC] * math.sqrt(P[P_KC] * m) * w2
            if fn > 0.0:
                fz += fn
                f0, f1 = _friction(w0, w1, zb[0], zb[1], fn, P, m, dz)
                fx += f0
                fy += f1
    return fx, fy, fz, mz, kz, czz


@jit
def _spreader_loads(rs, vs, rtip, vtip, L, Ldot, P, eta, R, v, w, zb, dz):
    """Wire tension and unit vector, contact force; returns (tension, u, stretch, F_contact
    (world), dist, F_reaction (body frame, on the ship), r_reaction (body frame, where), the
    guides' yaw moment (N m), its stiffness (N m/rad) and damping (N m s/rad)); the friction's ż
    into dz.

    The contact surface is the top of ``container_top``'s box (turned by ``contact_yaw``): in
    the world (the quay, ``contact_frame`` 0: fixed) or in the ship's body frame (a deck slot,
    ``contact_frame`` 1: the box turns and moves with the hull; penetration, footprint and
    the friction's slip velocity taken in the body axes at the load's bottom centre (the load
    stays upright: on a listing deck its bottom is off its centre's projection), and the
    force's reaction acts on the ship at that contact point).  The hanging body's bottom is the spreader's, lowered by a
    locked container's ``payload_height``; its mass is ``spreader_mass`` (the payload's added)."""
    d = rs - rtip
    dist = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    u = d / dist if dist > 1e-12 else np.array([0.0, 0.0, -1.0])
    stretch = dist - L
    tension = 0.0
    if stretch > 0.0:
        k = P[P_EA] / L
        c = 2.0 * P[P_WZETA] * math.sqrt(k * P[P_MS])
        rate = (u[0] * (vs[0] - vtip[0]) + u[1] * (vs[1] - vtip[1]) + u[2] * (vs[2] - vtip[2])) - Ldot
        tension = k * stretch + c * rate
        if tension < 0.0:
            tension = 0.0
    Fc = np.zeros(3)
    Fr = np.zeros(3)
    rc = np.zeros(3)
    mz = 0.0
    kz = 0.0
    cz = 0.0
    if P[P_CONTACT_ON] == 0.0:
        dz[0] = -zb[0] / 0.05
        dz[1] = -zb[1] / 0.05
    elif P[P_CFRAME] == 0.0:
        Fc[0], Fc[1], Fc[2], mz, kz, cz = _surface_loads(
            rs[0] - P[P_CTOP], rs[1] - P[P_CTOP + 1], rs[2] - P[P_CTOP + 2], vs[0], vs[1], vs[2], P[P_LYAW],
            zb, P, P[P_MS], dz)
    else:
        cb = P[P_CTOP:P_CTOP + 3]
        top_w = eta[0:3] + mv(R, cb)
        db = mtv(R, rs - top_w)                       # the spreader from the top's centre, body axes
        # the load does not tilt with the hull: its bottom centre is hb below its centre along the
        # world's vertical, hb Rᵀ e_z in the body axes (on a deck listing 5°, 0.24 m to the low
        # side of the centre's projection along the body's z); the contact is taken there
        hb = 0.5 * P[P_SHGT] + P[P_PAYH]
        for k in range(3):
            db[k] -= hb * R[2, k]
        db[2] += hb
        rc[0] = cb[0] + db[0]
        rc[1] = cb[1] + db[1]
        rc[2] = cb[2]
        vsurf = mv(R, v + cross(w, rc))               # the deck's point under the spreader, world
        vrel = mtv(R, vs - vsurf)
        # the load's heading in the body's axes: its world yaw less the ship's (the tilt neglected)
        Fr[0], Fr[1], Fr[2], mz, kz, cz = _surface_loads(db[0], db[1], db[2], vrel[0], vrel[1], vrel[2],
                                                         P[P_LYAW] - eta[5], zb, P, P[P_MS], dz)
        Fc = mv(R, Fr)
        for k in range(3):
            Fr[k] = -Fr[k]                            # on the ship: minus the load's
    return tension, u, stretch, Fc, dist, Fr, rc, mz, kz, cz


@jit
def _evaluate(x, u, P, dx, obs, stage):
    """Core of the model: fills dx = ẋ(x, u) and the observation vector obs; ``stage``: which
    of the tick's wave-load samples in ``u`` applies (ignored when ``u`` has none)."""
    g = P[P_G] * P[P_GRAV_ON]
    eta = x[X_ETA:X_ETA + 6]
    q = x[X_Q:X_Q + 3]
    qd = u[U_QD:U_QD + 3]
    L = x[X_L]
    Ldot = u[U_LD]
    rs = x[X_RS:X_RS + 3]
    vs = x[X_VS:X_VS + 3]
    fixed = P[P_FIXED_SHIP] != 0.0

    R = rot_zyx(eta[3], eta[4], eta[5])
    G, E = crane_frames(q, P)
    Ilinks = link_inertias_body(E, P)
    Jv, Jw = joint_velocity_jacobians(G, E)
    tip = G[2]

    T = euler_rate_matrix(eta[3], eta[4])
    # the current in the body frame, ν_c = (Rᵀ V_c, 0) (a current run only)
    current = P[P_CURRENT_ON] != 0.0 and not fixed
    if current:
        nuc = np.zeros(6)
        Vc = np.zeros(3)
        Vc[0] = P[P_VCUR]
        Vc[1] = P[P_VCUR + 1]
        vcb = mtv(R, Vc)
        for k in range(3):
            nuc[k] = vcb[k]
    # ship twist from momentum
    nu = np.zeros(6)
    cummins = P[P_CUMMINS] != 0.0 and not fixed
    if cummins:
        J = _seakeeping_jacobian(R, T, P)      # η̇_sk = J ν (see seakeeping_jacobian)
    if not fixed:
        B = ship_block(G, Ilinks, P)
        if cummins:
            Ab = _added_mass_on_twist(J, P)
            for r in range(6):
                for c in range(6):
                    B[r, c] += Ab[r, c]
        else:
            for r in range(6):
                for c in range(6):
                    B[r, c] += P[P_A + 6 * r + c]
        pc = crane_relative_momentum(G, Ilinks, Jv, Jw, qd, P)
        if current:
            # the added mass's momentum is A ν_r, ν_r = ν − ν_c (the water's frame): p = (B + A) ν − A ν_c + B_sc q̇_c
            rhs = x[X_P:X_P + 6] - pc
            for r in range(6):
                for c in range(3):
                    rhs[r] += (Ab[r, c] if cummins else P[P_A + 6 * r + c]) * nuc[c]
            nu = solve_spd(B, rhs)
        else:
            nu = solve_spd(B, x[X_P:X_P + 6] - pc)
    v = nu[0:3]
    w = nu[3:6]

    # crane tip in world
    vr_tip = mv(Jv[3], qd)
    rtip = eta[0:3] + mv(R, tip)
    vtip = mv(R, v + cross(w, tip) + vr_tip)

    tension, uw, stretch, Fc, dist, Fr, rc, gmz, gkz, gcz = _spreader_loads(
        rs, vs, rtip, vtip, L, Ldot, P, eta, R, v, w, x[X_Z:X_Z + 2], dx[X_Z:X_Z + 2])

    # spreader
    Fs = -tension * uw + Fc
    Fs[2] -= P[P_MS] * g
    if P[P_WIND_ON] != 0.0:
        Fa = spreader_air_drag(rs, vs, u, P)
        for k in range(3):
            Fs[k] += Fa[k] + u[U_FSPR + k]
    else:
        for k in range(3):
            Fs[k] += -P[P_DRAG] * (vs[k] - P[P_WIND + k]) + u[U_FSPR + k]
    for k in range(3):
        dx[X_RS + k] = vs[k]
        dx[X_VS + k] = Fs[k] / P[P_MS]

    # ship
    for k in range(3):
        dx[X_Q + k] = qd[k]
    dx[X_L] = Ldot
    if fixed:
        for k in range(12):
            dx[k] = 0.0
        for k in range(NX, x.size):
            dx[k] = 0.0
    else:
        # gravity vector in body frame: R^T (0, 0, -g) = -g * third row of R
        gb = np.empty(3)
        for k in range(3):
            gb[k] = -g * R[2, k]
        Fb = np.zeros(3)
        Mb = np.zeros(3)
        masses = (P[P_M1], P[P_M2], P[P_M3])
        cogs = (G[3], G[4], G[5])
        for i in range(3):
            f = masses[i] * gb
            Fb += f
            Mb += cross(cogs[i], f)
        # wire reaction at the tip (pulls the tip toward the spreader) and external wrench
        ftip = mtv(R, tension * uw)
        Fb += ftip
        Mb += cross(tip, ftip)
        if P[P_CFRAME] != 0.0:            # the load on a deck slot bears on the hull there
            Fb += Fr
            Mb += cross(rc, Fr)
        Fext = np.empty(3)
        Mext = np.empty(3)
        for k in range(3):
            Fext[k] = u[U_FSHIP + k]
            Mext[k] = u[U_MSHIP + k]
        Fb += mtv(R, Fext)
        Mb += mtv(R, Mext)
        if P[P_WIND_ON] != 0.0 or current:
            _environment_loads(eta, R, v, u, P, Fb, Mb)
        # the velocity through the water, ν_r = ν − ν_c, which the water's loads see (ν in calm water)
        nur = nu
        if current:
            nur = nu - nuc
        if P[P_MOORING_ON] != 0.0:
            # the quay's lines and fenders (mooring.py), body frame about the body origin
            Fm, Mm = mooring_wrench(eta, nu, P[P_LINES:P_LINES + MAX_LINES * RECORD], int(P[P_NLINES]),
                                    P[P_FENDERS:P_FENDERS + MAX_FENDERS * RECORD], int(P[P_NFENDERS]))
            Fb += Fm
            Mb += Mm
        if cummins:
            # the ship's own weight at its CoG (the hull's buoyancy below carries it)
            rcg = P[P_RCG:P_RCG + 3]
            f = P[P_MSHIP] * gb
            Fb += f
            Mb += cross(rcg, f)
        if P[P_HYDRO_ON] != 0.0 and cummins:
            # buoyancy: τ = τ0 − C_b (η − η_design), force in world, moments conjugate to the
            # Euler angles (mapped to the body as Tᵀ τ, as the thesis' restoring below)
            d3 = eta[2] - P[P_Z0]
            tau = np.empty(6)
            for r in range(6):
                tau[r] = P[P_TAU0 + r] - (P[P_CB + 6 * r + 2] * d3 + P[P_CB + 6 * r + 3] * eta[3]
                                          + P[P_CB + 6 * r + 4] * eta[4])
            for k in range(3):
                Fb[k] += R[0, k] * tau[0] + R[1, k] * tau[1] + R[2, k] * tau[2]
                Mb[k] += T[0, k] * tau[3] + T[1, k] * tau[4] + T[2, k] * tau[5]
        elif P[P_HYDRO_ON] != 0.0:
            # hydrostatics: ship weight balanced by design buoyancy; linear restoring
            fz = -P[P_C33] * (eta[2] - P[P_Z0])
            for k in range(3):
                Fb[k] += R[2, k] * fz
            m_phi = P[P_C44] * eta[3]
            m_theta = P[P_C55] * eta[4]
            for k in range(3):
                Mb[k] -= T[0, k] * m_phi + T[1, k] * m_theta
        # Linear seakeeping loads (cummins): the fluid memory and the first-order wave load are
        # generalized forces of the seakeeping frame (the world turned by the mean heading ψ0),
        # as the database and the frequency-domain solution define them: forces along its
        # axes, moments conjugate to the Euler angles; the memory's input is the seakeeping-
        # frame velocity η̇.  (Applied in the body frame instead, a heaving ship's large
        # vertical loads tilt with the roll and pump it parametrically.)
        nm = int(P[P_NMEM])
        waves = u.size > NU
        if cummins:
            ed = np.zeros(6)                  # η̇_sk = J ν
            for r in range(6):
                for c in range(6):
                    ed[r] += J[r, c] * nu[c]
            edr = ed                          # the memory's input: the velocity through the water
            if current:
                edr = np.zeros(6)
                for r in range(6):
                    for c in range(6):
                        edr[r] += J[r, c] * nur[c]
        if cummins and (nm > 0 or waves):
            tau = np.zeros(6)
            if waves:
                w0 = NU + 6 * stage
                for k in range(6):
                    tau[k] = u[w0 + k]
            if nm > 0:
                # μ = Cr ξ, ξ̇ = Ar ξ + Br η̇_sk
                a_r = NP
                b_r = a_r + nm * nm
                c_r = b_r + nm * 6
                for r in range(6):
                    acc = 0.0
                    for c in range(nm):
                        acc += P[c_r + nm * r + c] * x[NX + c]
                    tau[r] -= acc
                for r in range(nm):
                    acc = 0.0
                    for c in range(nm):
                        acc += P[a_r + nm * r + c] * x[NX + c]
                    for c in range(6):
                        acc += P[b_r + 6 * r + c] * edr[c]
                    dx[NX + r] = acc
            # to the body: Jᵀ τ (forces R ᵀ Rz(ψ0) τ, moments Tᵀ τ)
            for k in range(3):
                for r in range(3):
                    Fb[k] += J[r, k] * tau[r]
                    Mb[k] += J[3 + r, 3 + k] * tau[3 + r]
        # linear damping on body-origin velocities (through the water: ν − ν_c)
        for r in range(3):
            for c in range(6):
                Fb[r] -= P[P_D + 6 * r + c] * nur[c]
                Mb[r] -= P[P_D + 6 * (r + 3) + c] * nur[c]
        pv = x[X_P:X_P + 3].copy()
        pw = x[X_P + 3:X_P + 6].copy()
        if cummins:
            # A(∞) acts in the seakeeping frame, −A η̈ with η̇ = J ν (the database's and the
            # frequency domain's added-mass force): its kinetic energy ½ η̇ᵀ A η̇ gives the body
            # block Jᵀ A J above and the momentum Jᵀ A η̇, whose rate is Jᵀ A η̈ + J̇ᵀ A η̇.
            # So the rigid-body Kirchhoff terms take the rigid momentum p − Jᵀ A η̇ only, and
            # J̇ᵀ A η̇ is added.  (A body-frame A would couple the heave acceleration into sway
            # through the roll angle and roll the ship parametrically.)
            Jd = _seakeeping_jacobian_rate(J, eta, nu)
            Aed = np.zeros(6)
            for r in range(6):
                for c in range(6):
                    Aed[r] += P[P_A + 6 * r + c] * edr[c]
            for r in range(6):
                pa = 0.0
                extra = 0.0
                for c in range(6):
                    pa += J[c, r] * Aed[c]
                    extra += Jd[c, r] * Aed[c]
                if r < 3:
                    pv[r] -= pa
                    Fb[r] += extra
                else:
                    pw[r - 3] -= pa
                    Mb[r - 3] += extra
        dpv = cross(pv, w) + Fb
        dpw = cross(pw, w) + cross(pv, v) + Mb
        if current and not cummins:
            # the water's Kirchhoff term takes its own velocity: p_A,v × v_r = p_A,v × v − p_A,v × v_c,
            # p_A = A ν_r (no Munk moment on a ship drifting with the water)
            pav = np.zeros(3)
            for r in range(3):
                for c in range(6):
                    pav[r] += P[P_A + 6 * r + c] * nur[c]
            dpw -= cross(pav, nuc[0:3])
        rdot = mv(R, v)
        edot = mv(T, w)
        for k in range(3):
            dx[X_ETA + k] = rdot[k]
            dx[X_ETA + 3 + k] = edot[k]
            dx[X_P + k] = dpv[k]
            dx[X_P + 3 + k] = dpw[k]

    for k in range(3):
        obs[O_TIP + k] = rtip[k]
        obs[O_VTIP + k] = vtip[k]
    for k in range(6):
        obs[O_NU + k] = nu[k]
    obs[O_TENSION] = tension
    obs[O_STRETCH] = stretch
    obs[O_CONTACT] = Fc[2]
    obs[O_WIRELEN] = dist
    obs[O_GUIDE_MZ] = gmz
    obs[O_GUIDE_KZ] = gkz
    obs[O_GUIDE_CZ] = gcz


@jit
def derivative(x, u, P):
    dx = np.empty(x.size)
    obs = np.empty(NO)
    _evaluate(x, u, P, dx, obs, 0)
    return dx


@jit
def observe(x, u, P):
    dx = np.empty(x.size)
    obs = np.empty(NO)
    _evaluate(x, u, P, dx, obs, 0)
    return obs


@jit
def advance(x, u, P, dt, n):
    """n classical RK4 steps of size dt with the input u held (zero-order hold); a wave load
    in ``u`` is sampled at each stage's own time (see the module docstring)."""
    nx = x.size
    dx = np.empty(nx)
    obs = np.empty(NO)
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xt = np.empty(nx)
    y = x.copy()
    waves = u.size > NU
    for s in range(n):
        j = 2 * s if waves else 0
        _evaluate(y, u, P, k1, obs, j)
        for i in range(nx):
            xt[i] = y[i] + 0.5 * dt * k1[i]
        _evaluate(xt, u, P, k2, obs, j + 1 if waves else 0)
        for i in range(nx):
            xt[i] = y[i] + 0.5 * dt * k2[i]
        _evaluate(xt, u, P, k3, obs, j + 1 if waves else 0)
        for i in range(nx):
            xt[i] = y[i] + dt * k3[i]
        _evaluate(xt, u, P, k4, obs, j + 2 if waves else 0)
        for i in range(nx):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    _evaluate(y, u, P, dx, obs, 2 * n if waves else 0)
    return y, obs


@jit
def gust_sum(omega, amplitude, phase, t):
    """Σ_j a_j cos(ω_j t + φ_j) (m/s): the gust of a :class:`~.wind.WindField` at time t (s),
    ω_j = 2π f_j (rad/s); one compiled call per tick instead of four numpy operations."""
    acc = 0.0
    for j in range(omega.size):
        acc += amplitude[j] * math.cos(omega[j] * t + phase[j])
    return acc


@jit
def wave_load_samples(c_re, c_im, omega, kx, ky, rot_re, rot_im, x, y, ramp_time, t0, half_step, m, out):
    """The first-order wave load at t0 + j·half_step, j = 0 … m−1, into ``out`` (m·6):
    F(t) = Re Σ_j c_j e^{i(ω_j t − k_j·r)} for the ship's horizontal position r = (x, y)
    (``c`` (n, 6): the load phasors of the components for a ship at the origin; ``rot`` =
    e^{iω_j half_step}, constant), faded in by ½(1 − cos(π t / ramp_time)) while t < ``ramp_time``."""
    for i in range(m * 6):
        out[i] = 0.0
    for j in range(omega.size):
        ph = omega[j] * t0 - (kx[j] * x + ky[j] * y)
        zr = math.cos(ph)
        zi = math.sin(ph)
        dr = rot_re[j]
        di = rot_im[j]
        for s in range(m):
            for k in range(6):
                out[6 * s + k] += c_re[j, k] * zr - c_im[j, k] * zi
            zr, zi = zr * dr - zi * di, zr * di + zi * dr
    if t0 < ramp_time:
        for s in range(m):
            ts = t0 + s * half_step
            fade = 0.5 * (1.0 - math.cos(math.pi * ts / ramp_time)) if ts < ramp_time else 1.0
            for k in range(6):
                out[6 * s + k] *= fade
