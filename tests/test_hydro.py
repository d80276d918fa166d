"""ReVolt's hull, hydrodynamic database and fluid-memory fit.

Fast tests read the stored ``revolt_model/params/revolt_hydro.npz``; the slow ones run
Capytaine (the ``hydro`` extra) on the coarse mesh. Every tolerance says why it is that size;
the figures are printed (``pytest -s``).
"""
from __future__ import annotations

import json
import shutil
import zipfile

import numpy as np
import pytest

from revolt_model import hull
from revolt_model.hydro import (ANTISYMMETRIC_DOFS, DEFAULT_FILE, HEADING, MIRROR_SIGN, OMEGA,
                                         MEMORY_KEYS, REQUIRED_KEYS, SYMMETRIC_DOFS, FluidMemory, HydroDatabase,
                                         HydroDataError, _l2_error, significant_entries,
                                         weight_stiffness)
from revolt_model.params import load_params

RHO, G = hull.RHO, hull.G


@pytest.fixture(scope="module")
def db() -> HydroDatabase:
    return HydroDatabase.load()


@pytest.fixture(scope="module")
def memory(db) -> FluidMemory:
    return FluidMemory.fit(db)


def _ship_mass_matrix(db):
    """Rigid-body M (6, 6) about the body origin: m = ρ∇ (floating freely at the design draught),
    CoG at (x_B, 0, -5.007) (DESIGN §2's VCG; x_G = x_B, the trim equilibrium), inertia of
    Table 4 about the CoG."""
    p = load_params().ship
    m = db.rho * db.displaced_volume
    r = np.array([db.centre_of_buoyancy[0], 0.0, p.vcg - p.depth])
    S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    IG = np.array([[p.Ixx, -p.Ixy, -p.Ixz], [-p.Ixy, p.Iyy, -p.Iyz], [-p.Ixz, -p.Iyz, p.Izz]])
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = IG - m * S @ S
    return M, m, r


def _total_stiffness(db, m, r):
    """Buoyancy (stored) + the weight of the ship at r."""
    return db.hydrostatic_stiffness + weight_stiffness(m, r, db.g)


def test_buoyancy_plus_weight_is_the_thesis_restoring(db):
    """The stored buoyancy stiffness plus the ship's weight (m = ρ∇ at the Delftship VCG, x_G =
    LCB) gives the thesis' restoring about the deck origin: C33 = ρgA_wp, C44 = ρg∇·0.387 m
    (app. D eq. 23), pitch ρg∇·GM_L with KM_L = 76.591 m (app. D eq. 28: 1.627e9), and no
    roll–yaw term (the weight cancels the buoyancy's C46). The hull's figures are exact: 1e-3."""
    m = db.rho * db.displaced_volume
    C = _total_stiffness(db, m, (db.centre_of_buoyancy[0], 0.0, 7.493 - 12.5))
    print(f"\nC33 {C[2, 2]:.4e} N/m, C44 {C[3, 3]:.4e} N m/rad, C55 {C[4, 4]:.4e} N m/rad, C35 {C[2, 4]:.4e} N, "
          f"C46 {C[3, 5]:.1e}")
    assert C[2, 2] == pytest.approx(7.425399915e6, rel=1e-3)
    assert C[3, 3] == pytest.approx(9.112331903e6, rel=1e-3)
    # GM_L is about the centre of floatation; about midship C55 has A_wp x_F² more, which the
    # heave coupling C35 = -ρgA_wp x_F takes back when heave is free: C55 - C35²/C33
    assert C[4, 4] - C[2, 4] ** 2 / C[2, 2] == pytest.approx(
        db.rho * db.g * db.displaced_volume * (76.591 - 7.493), rel=1e-3)
    assert abs(C[3, 5]) < 1e-6 * C[3, 3]


# ---------------------------------------------------------------------------------------------
# hull

def test_hull_matches_the_delftship_report():
    """The fitted shape has the Delftship figures; the panel mesh (an inscribed polyhedron) is
    within its discretisation error of them."""
    shape = hull.revolt_hull()
    mesh = hull.hull_mesh(shape)
    rows = hull.match_table(shape, mesh)
    print(f"\n{'':22s} {'Delftship':>11s} {'shape':>11s} {'mesh':>11s}  (mesh-Delftship)/Delftship")
    for name, ref, s, m, unit in rows:
        rel = (m - ref) / abs(ref) if np.isfinite(m) else float("nan")
        print(f"{name:22s} {ref:11.4f} {s:11.4f} {m:11.4f} {unit:5s} {rel:+.4%}")
    print(f"shape parameters: {shape}")
    by = {r[0]: r for r in rows}
    # The shape: Newton to a 1e-9 residual on a quadrature converged to ~1e-6 (n = 240):
    # every fitted figure to 1e-5 relative.
    for name in ("L_wl", "B_wl", "T", "volume", "A_wp", "KB", "I_T", "I_L", "A_midship"):
        _, ref, s, _, _ = by[name]
        assert s == pytest.approx(ref, rel=1e-5), name
    # C_B follows from ∇; the report prints it to 4 decimals (0.53351 → 0.5335): ± half a digit
    assert by["C_B (60 x 14.5 x T)"][2] == pytest.approx(0.5335, abs=5e-5)
    for name in ("LCB", "LCF"):                      # lengths that can be ~0: absolute, 1e-5 L
        assert by[name][2] == pytest.approx(by[name][1], abs=1e-5 * hull.DELFTSHIP["length_wl"]), name
    # The mesh: a polyhedron inscribed in the convex-ish sections loses O(h²) of volume: 12
    # girth panels give -0.3 %; 0.5 % bounds it. Waterplane figures are integrated on the
    # waterline polygon of 64 stations (-0.05 % area): 0.2 %. Centres: within 2 cm.
    m = {r[0]: r[3] for r in rows}
    assert m["L_wl"] == pytest.approx(hull.DELFTSHIP["length_wl"], rel=1e-12)
    # no station falls exactly on midship, where the waterline is flat (1 - ξ^4): 1e-6
    assert m["B_wl"] == pytest.approx(hull.DELFTSHIP["beam_wl"], rel=1e-6)
    assert m["volume"] == pytest.approx(hull.DELFTSHIP["volume"], rel=5e-3)
    for name in ("A_wp", "I_T", "I_L"):
        assert m[name] == pytest.approx(by[name][1], rel=2e-3), name
    for name in ("KB", "LCB", "LCF"):
        assert m[name] == pytest.approx(by[name][1], abs=0.02), name
    # Not fitted, a check of the shape: the wetted area within 1.5 % (it is +0.8 %).
    assert m["wetted area"] == pytest.approx(hull.DELFTSHIP["wetted_area"], rel=0.015)


def test_hull_metacentre_and_roll_restoring_match_the_thesis():
    """KM_T = KB + I_T/∇ = 7.880 m (app. D), so the buoyancy + ship-weight roll stiffness about
    the deck origin is ρ g ∇ GM with GM = 7.880 - 7.493 = 0.387 m: the thesis' C44 without
    crane, 9.112e6 N m/rad (app. D eq. 23). Exact hull figures: to 1e-4."""
    hs = hull.shape_hydrostatics(hull.revolt_hull())
    km = hs["kb"] + hs["i_t"] / hs["volume"]
    C = hull.buoyancy_stiffness(hs)
    m = RHO * hs["volume"]
    c44 = C[3, 3] - m * G * (7.493 - 12.5)
    print(f"\nKM_T {km:.4f} m (Delftship 7.880); C44 buoyancy {C[3, 3]:.4e}, + weight {c44:.4e} N m/rad "
          f"(thesis 9.112e6); C33 {C[2, 2]:.4e} N/m (thesis' rho g A_wp 7.425e6)")
    assert km == pytest.approx(7.880, abs=1e-3)
    assert c44 == pytest.approx(9.112331903e6, rel=1e-3)
    assert C[2, 2] == pytest.approx(7.425399915e6, rel=1e-5)


def test_mesh_resolves_the_shortest_wave_and_is_closed():
    """Fine mesh: every panel's radius (half its longest diagonal) below λ/8 at ω = 3 rad/s
    (Capytaine's rule of thumb), waterline panels (where the pressure of short waves is)
    below λ/6; normals outwards (positive volume); the waterline exactly on z = 0."""
    lam = 2 * np.pi * G / 3.0 ** 2
    half = hull.hull_mesh()
    lid = hull.lid_mesh()
    n_girth = hull.MESH_LEVELS["fine"]["n_girth"]
    d = half.panel_sizes()
    wl = d.reshape(-1, n_girth)[:, 0]
    print(f"\n{2 * half.n_faces} hull + {2 * lid.n_faces} lid panels; λ(3 rad/s) = {lam:.2f} m; largest panel "
          f"diagonal {d.max():.2f} m (λ/{lam / d.max():.1f}), at the waterline ≤ {wl.max():.2f} m (λ/{lam / wl.max():.1f})")
    assert d.max() / 2 < lam / 8
    assert wl.max() < lam / 6
    assert hull.mesh_hydrostatics(half)["volume"] > 0
    assert np.all(np.abs(half.vertices.reshape(-1, n_girth + 1, 3)[:, 0, 2]) == 0.0)
    assert half.vertices[:, 1].min() >= 0.0
    p = lid.vertices[lid.faces]
    nz = (np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]) + np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))[:, 2]
    assert np.all(nz < 0)                            # the lid's normals point down


# ---------------------------------------------------------------------------------------------
# the stored database

def test_database_keys_shapes_and_metadata(db):
    assert DEFAULT_FILE.stat().st_size < 1024 * 1024
    with np.load(DEFAULT_FILE) as z:
        keys = set(z.files)
    assert set(REQUIRED_KEYS) <= keys and keys - set(REQUIRED_KEYS) == {"added_mass_zero", *MEMORY_KEYS}
    np.testing.assert_allclose(db.omega, np.arange(1, 31) * 0.1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.degrees(db.heading), np.arange(0, 360, 15.0), rtol=0, atol=1e-12)
    assert db.depth == np.inf and db.rho == 1025.0 and db.g == 9.81
    md = db.metadata
    print(f"\n{DEFAULT_FILE.stat().st_size / 1024:.0f} KiB; capytaine {md['capytaine_version']}, "
          f"{md['mesh']['hull_panels']} + {md['mesh']['lid_panels']} panels, solved in {md['solve_time_s']:.0f} s "
          f"on {md['date']}; {md['generator_command']}")
    assert md["capytaine_version"] == "3.0.0"
    assert md["mesh"]["hull_panels"] == 2 * hull.hull_mesh().n_faces
    # hydrostatic keys are the hull's (body frame: z_B = KB - 12.5 m)
    assert db.displaced_volume == pytest.approx(hull.DELFTSHIP["volume"], rel=1e-5)
    assert db.waterplane_area == pytest.approx(hull.DELFTSHIP["waterplane_area"], rel=1e-5)
    np.testing.assert_allclose(db.centre_of_buoyancy, [1.038, 0.0, 3.152 - 12.5], atol=1e-4)


def test_added_mass_and_damping_are_symmetric_and_damping_dissipative(db):
    """Exact theory: A, B symmetric. Capytaine's indirect BEM is not exactly: measured ≤ 0.3 %
    of √(M_ii M_jj); 1 % bounds it. diag B ≥ 0 (to 1e-6 of its peak: it is 0 at low ω).
    The port/starboard symmetry decouples (surge, heave, pitch) from (sway, roll, yaw): those
    entries are zero but for the solver's noise (its tabulated Green function, interpolated to
    ~1e-5): measured ≤ 1.2e-5 of √(M_ii M_jj), bounded at 1e-4."""
    worst = {}
    for name, M in (("A", db.added_mass), ("B", db.radiation_damping), ("A_inf", db.added_mass_inf[None])):
        scale = np.sqrt(np.abs(np.einsum("wii,wjj->wij", M, M))).max(axis=0)
        asym = np.abs(M - M.transpose(0, 2, 1)).max(axis=0) / scale
        worst[name] = asym.max()
        assert asym.max() < 0.01, name
        cross = np.abs(M[:, list(SYMMETRIC_DOFS)][:, :, list(ANTISYMMETRIC_DOFS)]).max(axis=0)
        cross_scale = scale[np.ix_(SYMMETRIC_DOFS, ANTISYMMETRIC_DOFS)]
        assert np.all(cross < 1e-4 * cross_scale), name
    diag = np.diagonal(db.radiation_damping, axis1=1, axis2=2)
    print(f"\nmax asymmetry / √(M_ii M_jj): {worst}; min diag B / peak {np.min(diag / diag.max(axis=0)):.2e}")
    assert np.all(diag >= -1e-6 * diag.max(axis=0))
    assert np.all(np.diag(db.added_mass_inf) > 0)


def test_long_wave_heave_excitation_is_the_waterplane_buoyancy_in_phase(db):
    """ω = 0.1 rad/s (λ = 6.2 km): X3 → ρ g A_wp − ω²(ρ∇ + A33), in phase with the elevation at
    the origin, for every heading. The ω² term is the fluid's acceleration (Froude–Krylov) and
    the diffraction; the remainder is O(k² L²) ≈ 4e-3 for the phase of head seas and 1e-5 in
    magnitude: 0.2 % and 0.5° bound them (and a conjugated or mis-signed convention fails)."""
    w = 0.1
    X3 = db.excitation[0, :, 2]
    ref = db.rho * db.g * db.waterplane_area - w ** 2 * (db.rho * db.displaced_volume + db.added_mass[0, 2, 2])
    print(f"\nρgA_wp {db.rho * db.g * db.waterplane_area:.4e} N/m; long-wave reference {ref:.4e}; |X3(0.1)| "
          f"{np.abs(X3).min():.4e}…{np.abs(X3).max():.4e}, phase {np.degrees(np.angle(X3)).min():+.3f}…"
          f"{np.degrees(np.angle(X3)).max():+.3f}°")
    np.testing.assert_allclose(np.abs(X3), ref, rtol=2e-3)
    assert np.all(np.abs(np.degrees(np.angle(X3))) < 0.5)


def _froude_krylov_on_mesh(omega, beta, rho=RHO, g=G):
    """Independent Froude–Krylov force (6,) in the file's convention, by one-point panel
    integration of p = ρ g e^{kz} e^{-ik(x cos β + y sin β)} (ζ = Re{e^{iωt}} at the origin,
    travelling towards β) over the full mesh; moments about the body origin."""
    full = hull.hull_mesh().full()
    v = full.vertices[full.faces]
    c = v.mean(axis=1)
    na = 0.5 * (np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1]))         # outward normal × area
    k = omega ** 2 / g
    p = rho * g * np.exp(k * c[:, 2]) * np.exp(-1j * k * (c[:, 0] * np.cos(beta) + c[:, 1] * np.sin(beta)))
    r = c - np.array([0.0, 0.0, hull.ORIGIN_ABOVE_WATER])
    F = -(p[:, None] * na).sum(axis=0)
    M = -(p[:, None] * np.cross(r, na)).sum(axis=0)
    return np.concatenate([F, M])


@pytest.mark.parametrize("omega", [0.1, 0.5])
def test_froude_krylov_convention_against_an_independent_integration(db, omega):
    """The stored Froude–Krylov force equals this test's own integration in the stated
    convention (frame, heading, e^{+iωt}, moments about the deck origin) for all 24 headings —
    including the mirrored ones. Capytaine integrates the same panels with its own centres and
    normals of the non-planar quads: 0.5 % of each DOF's largest value (over ω, β) bounds the
    difference (measured ≤ 0.2 %)."""
    i = int(np.argmin(np.abs(db.omega - omega)))
    ours = np.array([_froude_krylov_on_mesh(omega, b) for b in db.heading])
    scale = np.abs(db.froude_krylov).max(axis=(0, 1))      # each DOF's largest over ω and β
    err = np.abs(db.froude_krylov[i] - ours).max(axis=0) / scale
    print(f"\nω = {omega}: max |stored - independent| / max|F| per DOF: {np.round(err, 5)}")
    assert np.all(err < 5e-3)


def test_pitch_moment_of_long_waves_has_the_sign_of_the_wave_slope(db):
    """A head wave (β = π, travelling to -x) at ω = 0.1: ζ ∝ e^{iωt + ikx}, slope ∂ζ/∂x = ik ζ,
    so a rising surface towards the bow (slope > 0) lifts the bow: a bow-up moment, which is
    negative about +y (x forward, z up). Hydrostatically M5 ≈ -ρ g (A x_F + i k ∫x² dA): the
    imaginary part is negative for head and positive for following seas; the real part is the
    buoyancy of the waterplane's offset centre (LCF 1.5 m aft: bow-down... M5 = -ρ g A x_F > 0).
    Magnitudes to 20 %: the surge force's lever about the deck (k ∇ · 9.35 m ≈ 13 % of k ∫x²)
    and diffraction are not in the estimate."""
    w = 0.1
    k = w ** 2 / db.g
    hs = hull.shape_hydrostatics(hull.revolt_hull())
    ixx = hs["waterplane_moments"]["xx"]
    est_im = -db.rho * db.g * k * ixx
    est_re = -db.rho * db.g * hs["waterplane_area"] * hs["lcf"]
    head = db.excitation[0, list(np.degrees(db.heading)).index(180.0), 4]
    follow = db.excitation[0, 0, 4]
    print(f"\nX5(0.1, head) {head:.4e}, (following) {follow:.4e}; estimate {est_re:.4e} ± {abs(est_im):.4e}j")
    assert head.imag < 0 < follow.imag
    assert head.imag == pytest.approx(est_im, rel=0.2)
    assert follow.imag == pytest.approx(-est_im, rel=0.2)
    assert head.real == pytest.approx(est_re, rel=0.2) and follow.real == pytest.approx(est_re, rel=0.2)


def test_long_wave_horizontal_forces_follow_the_fluid_acceleration(db):
    """ω = 0.1: the surge force of a wave travelling to +x (β = 0) and the sway force of one
    travelling to port (β = 90°) are the fluid's horizontal acceleration at the origin,
    u̇ = iω² ζ (ζ = Re{e^{iωt}}), times the displaced plus added mass: X ≈ iω²(ρ∇ + A_ii); the
    opposite headings flip the sign. Checks 'towards', y to port and e^{+iωt} for the horizontal
    DOFs. The remainder is the diffraction's phase lag and O(kL)²: measured 0.9 % (surge) and
    0.6 % (sway) in magnitude, a 3° phase; 2 % and 5° bound them."""
    w = 0.1
    deg = list(np.degrees(db.heading))
    for dof, towards in ((0, 0.0), (1, 90.0)):
        ref = w ** 2 * (db.rho * db.displaced_volume + db.added_mass[0, dof, dof])
        for b, sign in ((towards, 1.0), (towards + 180.0, -1.0)):
            X = db.excitation[0, deg.index(b), dof]
            print(f"\nX{dof + 1}(0.1, {b:5.1f}°) = {X:.4e}; iω²(ρ∇ + A) = {sign * ref:.4e}j")
            assert abs(X) == pytest.approx(ref, rel=0.02)
            assert abs(np.degrees(np.angle(X / (1j * sign)))) < 5.0


def test_port_starboard_mirror_and_heading_wrap(db):
    """X_j(2π - β) = s_j X_j(β) with s = (+, -, +, -, +, -) (y → -y changes sway, roll, yaw);
    the interpolation wraps β: -15° is 345°, 360° is 0°, and halfway between stored headings is
    the mean (linear)."""
    deg = np.degrees(db.heading)
    scale = np.abs(db.excitation).max(axis=(0, 1))
    for n, b in enumerate(deg):
        m = int(np.argmin(np.abs(deg - (360.0 - b) % 360.0)))
        # mirrored headings are copies (exact); the self-mirrored 0° and 180° have their sway,
        # roll and yaw at the diffraction solver's symmetry noise: measured ≤ 1.3e-4 of the
        # DOF's largest (yaw; a 1e3 N m oscillation in head seas), bounded at 5e-4
        tol = 5e-4 if m == n else 1e-12
        np.testing.assert_allclose(db.excitation[:, m] / scale, db.excitation[:, n] * MIRROR_SIGN / scale,
                                   rtol=0, atol=tol)
    # beam seas from starboard (β = 90°, travelling to port) push to port: sway force in phase
    # with the elevation's slope… at least nonzero and opposite to β = 270°
    assert np.all(np.abs(db.excitation[:, 6, 1]) > 0)
    np.testing.assert_allclose(db.X(0.7, -np.pi / 12), db.X(0.7, np.radians(345.0)), rtol=1e-12)
    np.testing.assert_allclose(db.X(1.3, 2 * np.pi), db.excitation[12, 0], rtol=1e-12)
    mid = db.X(1.25, np.radians(352.5))
    np.testing.assert_allclose(mid, 0.25 * (db.excitation[11, 23] + db.excitation[11, 0]
                                            + db.excitation[12, 23] + db.excitation[12, 0]), rtol=1e-10)


def test_interpolation_of_A_and_B(db):
    """On the grid A, B are the stored values; B → 0 at ω = 0; A(0) is the stored A(0);
    above 3 rad/s B follows the (ω_N/ω)² tail and A is held."""
    np.testing.assert_allclose(db.A(db.omega), db.added_mass, rtol=1e-12)
    np.testing.assert_allclose(db.B(db.omega), db.radiation_damping, rtol=1e-12)
    np.testing.assert_allclose(db.B(0.0), 0.0, atol=0)
    np.testing.assert_allclose(db.A(0.0), db.added_mass_zero, rtol=1e-12)
    np.testing.assert_allclose(db.B(6.0), db.radiation_damping[-1] / 4, rtol=1e-12)
    np.testing.assert_allclose(db.A(6.0), db.added_mass[-1], rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# retardation functions and the state-space fit

@pytest.mark.slow      # a brute-force quadrature (~3-7 s)
def test_retardation_closed_form_equals_brute_force_quadrature(db):
    """The segment-exact K(t) equals a brute-force trapezoid of (2/π)∫B(ω)cos ωt dω on a 5e-4
    rad/s grid to 100 rad/s (plus the analytic remainder of the ω⁻² tail beyond at t = 0): the
    trapezoid's own error is ~(Δω t)²/12 ≈ 2e-5 at t = 30 s, the neglected oscillating
    remainder ~B_N ω_N²/(100² t) ≈ 1e-4 K(0) at 1 s: 1e-3 of √(K_ii(0) K_jj(0)) bounds both."""
    t = np.array([0.0, 0.7, 3.0, 11.0, 30.0])
    K = db.retardation(t)
    w = np.arange(0.0, 100.0, 5e-4)
    Bw = db.B(w).reshape(len(w), 36)
    wn, bn = db.omega[-1], db.radiation_damping[-1].reshape(36)
    for n, tt in enumerate(t):
        brute = (2 / np.pi) * np.trapezoid(Bw * np.cos(w * tt)[:, None], w, axis=0)
        # remainder ∫_100^∞ bn (wn/ω)² cos ωt dω = bn wn² / 100 at t = 0, oscillating and small later
        if tt == 0.0:
            brute += (2 / np.pi) * bn * wn ** 2 / 100.0
        scale = np.abs(K[0]).reshape(36) + 1e-300
        assert np.all(np.abs(K[n].reshape(36) - brute) <= 1e-3 * np.sqrt(np.outer(np.diag(K[0]), np.diag(K[0]))).reshape(36) + 1e-12 * scale), tt


def test_fluid_memory_fit_matches_K_and_is_small_stable_passive(db, memory):
    """The state space's K_fit(t) = Cr e^{Ar t} Br matches the quadrature K(t) within 5 % (L2 over
    0–30 s) on every significant entry (peak ≥ 5 % of √(peak K_ii K_jj));
    ≤ 34 states (18 + 16, see FluidMemory: the roll response needs the 16); every eigenvalue of Ar in the open left half plane; passive: the symmetric part
    of B_fit(ω) positive semidefinite on 0.0001–10000 rad/s, to 1e-8 of its peak in the
    balanced units (the constraint is imposed on a 1200-point grid; between its points the
    eigenvalue can dip by round-off only)."""
    t = np.arange(0.0, 30.0 + 1e-9, 0.05)
    K = db.retardation(t)
    Kf = memory.retardation(t)
    sig = sorted(significant_entries(db))
    errs = {(i, j): _l2_error(Kf[:, i, j], K[:, i, j]) for i, j in sig}
    eig = np.linalg.eigvals(memory.Ar)
    w = np.unique(np.concatenate([np.geomspace(1e-4, 0.1, 200), np.arange(0.1, 10.0, 0.002), np.geomspace(10, 1e4, 300)]))
    d = 1 / np.sqrt(np.abs(np.diagonal(db.radiation_damping, axis1=1, axis2=2)).max(axis=0))
    Bf = memory.damping(w) * np.outer(d, d)
    low = np.array([np.linalg.eigvalsh(0.5 * (b + b.T)).min() for b in Bf])
    peak = np.array([np.linalg.eigvalsh(0.5 * (b + b.T)).max() for b in Bf]).max()
    names = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    print(f"\nfluid memory: {memory.n_states} states {memory.orders} (surge-heave-pitch, sway-roll-yaw); "
          f"slowest pole {-eig.real.max():.3f} 1/s, fastest {-eig.real.min():.2f} 1/s")
    for (i, j), e in errs.items():
        print(f"  K {names[i]:>5s}-{names[j]:<5s} L2 error {e:6.2%}   peak {np.abs(K[:, i, j]).max():.3e}")
    print(f"  passivity: min eigenvalue of Sym B_fit (balanced) {low.min():.2e} at {w[low.argmin()]:.4f} rad/s; peak {peak:.2f}")
    Bgrid = memory.damping(db.omega)
    Agrid = memory.added_mass(db.omega, db.added_mass_inf)
    for i in range(6):
        print(f"  {names[i]:>5s}: B_fit/B at 0.5,1,2,3 rad/s "
              f"{np.round(Bgrid[[4, 9, 19, 29], i, i] / db.radiation_damping[[4, 9, 19, 29], i, i], 3)}, "
              f"A_fit/A {np.round(Agrid[[4, 9, 19, 29], i, i] / db.added_mass[[4, 9, 19, 29], i, i], 3)}")
    assert memory.n_states <= 34
    assert eig.real.max() < 0
    assert max(errs.values()) < 0.05
    assert low.min() > -1e-8 * peak


def test_added_mass_implied_by_the_memory_is_the_bem_added_mass(db, memory):
    """Kramers–Kronig: A(∞) + Im K̂(iω)/ω of the fit ≈ the BEM A(ω). Not imposed by the fit (it
    sees B only), so a check of A, B and A(∞) together and of the B tail beyond 3 rad/s:
    measured ≤ 4 % on the diagonals (heave: the tail's share), 6 % bounds it; a
    frequency-domain comparison can use ``frequency_response(..., memory=…)`` to avoid it."""
    A_fit = memory.added_mass(db.omega[4:], db.added_mass_inf)
    rel = np.abs(np.diagonal(A_fit, axis1=1, axis2=2) / np.diagonal(db.added_mass[4:], axis1=1, axis2=2) - 1)
    print(f"\nmax |A_fit/A - 1| over 0.5-3 rad/s per DOF: {np.round(rel.max(axis=0), 4)}")
    assert rel.max() < 0.06


def test_discretisation_of_the_memory_is_exact_zoh(memory):
    """Φ, Γ of a step h: a constant ν over one step advances ξ as the continuous system does
    (checked against a 2000-step RK4 to 1e-8 relative)."""
    h = 0.0025
    Phi, Gam = memory.discretize(h)
    rng = np.random.default_rng(1)
    xi0, nu = rng.normal(size=memory.n_states), rng.normal(size=6)
    x = xi0.copy()
    f = lambda x: memory.Ar @ x + memory.Br @ nu  # noqa: E731
    dt = h / 2000
    for _ in range(2000):
        k1 = f(x); k2 = f(x + dt / 2 * k1); k3 = f(x + dt / 2 * k2); k4 = f(x + dt * k3)  # noqa: E702
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(Phi @ xi0 + Gam @ nu, x, rtol=1e-8, atol=1e-8 * np.abs(x).max())


def test_frequency_response_long_waves_heave_follows_the_surface(db, memory):
    """The freely floating ship (m = ρ∇, Table 4 inertia, restoring of buoyancy + weight) in a
    25 s wave heaves with the surface: |x3| within 5 % of the amplitude (the long-wave
    limit), for head, beam and quartering seas; the memory twin agrees to 1 %."""
    M, m, r = _ship_mass_matrix(db)
    C = _total_stiffness(db, m, r)
    w = 2 * np.pi / 25.0
    for deg in (180.0, 90.0, 135.0):
        x = db.frequency_response(M, C, w, np.radians(deg))
        xm = db.frequency_response(M, C, w, np.radians(deg), memory=memory)
        print(f"\nβ = {deg:5.1f}°: |heave| {abs(x[2]):.4f} m/m, |roll| {np.degrees(abs(x[3])):.3f}°/m, "
              f"|pitch| {np.degrees(abs(x[4])):.3f}°/m; memory twin |heave| {abs(xm[2]):.4f}")
        assert abs(x[2]) == pytest.approx(1.0, abs=0.05)
        assert abs(xm[2]) == pytest.approx(abs(x[2]), rel=0.01)


def test_released_ship_in_calm_water_never_gains_energy(db, memory):
    """Linear Cummins model of the free ship, (M + A∞) η̈ + Cr ξ + C η = 0, ξ̇ = Ar ξ + Br η̇,
    released from a heave, roll and pitch offset with the memory at rest, stepped exactly (the
    matrix exponential of the whole linear system, 0.05 s steps to 300 s): the mechanical energy
    ½ η̇ᵀ(M + A∞)η̇ + ½ ηᵀCη never exceeds its start (a passive memory returns at most what it
    took: 1e-9 relative is round-off), and the restored motions die out. Surge, sway and yaw
    have no restoring."""
    from scipy.linalg import expm
    M, m, r = _ship_mass_matrix(db)
    C = _total_stiffness(db, m, r)
    C = 0.5 * (C + C.T)                   # the weight cancels the buoyancy's C46 (x_G = x_B)
    Mi = np.linalg.inv(M + db.added_mass_inf)
    n = memory.n_states
    S = np.zeros((12 + n, 12 + n))
    S[:6, 6:12] = np.eye(6)
    S[6:12, :6] = -Mi @ C
    S[6:12, 12:] = -Mi @ memory.Cr
    S[12:, 6:12] = memory.Br
    S[12:, 12:] = memory.Ar
    h = 0.05
    Phi = expm(S * h)
    x = np.zeros(12 + n)
    x[2], x[3], x[4] = 0.5, np.radians(3.0), np.radians(1.0)
    Ms = 0.5 * ((M + db.added_mass_inf) + (M + db.added_mass_inf).T)

    def energy(x):
        return 0.5 * x[6:12] @ Ms @ x[6:12] + 0.5 * x[:6] @ C @ x[:6]

    E0 = energy(x)
    E = []
    for _ in range(int(300 / h)):
        x = Phi @ x
        E.append(energy(x))
    E = np.array(E)
    print(f"\nreleased ship: E(0) {E0:.4e} J, max E/E(0) {E.max() / E0:.6f}, E(60 s)/E(0) {E[int(60 / h) - 1] / E0:.3e}, "
          f"E(300 s)/E(0) {E[-1] / E0:.3e}")
    assert E.max() <= E0 * (1 + 1e-9)
    # heave and pitch die out (to < 2 % of the offsets). Roll (natural period ≈ 25 s, where the
    # wave radiation damping B44 is < 1 % of its peak) rings down slowly: potential flow has
    # almost no roll damping there, the viscous part is the model's D44. What is left besides is
    # a steady drift in sway/yaw that potential flow does not damp (K̂(0) = 0).
    print(f"  after 300 s: heave {x[2]:.2e} m, roll {np.degrees(x[3]):.2e}°, pitch {np.degrees(x[4]):.2e}°, "
          f"drift velocities {np.round(x[6:12][[0, 1, 5]], 5)}")
    assert abs(x[2]) < 0.02 * 0.5 and abs(x[4]) < 0.02 * np.radians(1.0)
    assert E[-1] < 0.05 * E0


# ---------------------------------------------------------------------------------------------
# bad files

def _rewrite(src, dst, drop=(), replace=None):
    with np.load(src) as z:
        data = {k: z[k] for k in z.files if k not in drop}
    data.update(replace or {})
    np.savez(dst, **data)


def test_missing_file_names_the_file(tmp_path):
    p = tmp_path / "nope.npz"
    with pytest.raises(HydroDataError, match=r"nope\.npz.*not found"):
        HydroDatabase.load(p)


@pytest.mark.parametrize("key", ["excitation", "added_mass_inf", "metadata", "omega"])
def test_missing_key_names_file_and_key(tmp_path, key):
    p = tmp_path / "h.npz"
    _rewrite(DEFAULT_FILE, p, drop=(key,))
    with pytest.raises(HydroDataError, match=rf"h\.npz: missing key\(s\) '{key}'"):
        HydroDatabase.load(p)


@pytest.mark.parametrize("key, value, msg", [
    ("added_mass", np.zeros((30, 6, 5)), r"'added_mass' has shape \(30, 6, 5\), expected \(30, 6, 6\)"),
    ("excitation", np.zeros((30, 24, 6)), r"'excitation' must be complex"),
    ("radiation_damping", np.full((30, 6, 6), np.nan), r"'radiation_damping' has non-finite values"),
    ("omega", np.linspace(3.0, 0.1, 30), r"'omega' must be positive and strictly increasing"),
    ("metadata", np.array("{not json"), r"'metadata' is not valid JSON"),
    ("heading", np.zeros(23), r"'excitation' has shape \(30, 24, 6\), expected \(30, 23, 6\)"),
])
def test_wrong_content_names_file_and_key(tmp_path, key, value, msg):
    p = tmp_path / "h.npz"
    _rewrite(DEFAULT_FILE, p, replace={key: value})
    with pytest.raises(HydroDataError, match=r"h\.npz: .*" + msg):
        HydroDatabase.load(p)


def test_corrupt_bytes_name_the_file(tmp_path):
    p = tmp_path / "h.npz"
    p.write_bytes(b"PK\x03\x04 this is not a zip archive" + bytes(range(256)))
    with pytest.raises(HydroDataError, match=r"h\.npz: not a readable \.npz"):
        HydroDatabase.load(p)
    q = tmp_path / "t.npz"
    shutil.copy(DEFAULT_FILE, q)
    q.write_bytes(q.read_bytes()[: q.stat().st_size // 2])     # truncated download
    with pytest.raises(HydroDataError, match=r"t\.npz"):
        HydroDatabase.load(q)
    assert zipfile.is_zipfile(DEFAULT_FILE)


# ---------------------------------------------------------------------------------------------
# Capytaine (slow: the hydro extra)

@pytest.mark.slow
def test_regenerated_coarse_subset_matches_the_stored_file():
    """Regenerate the coarse-mesh subset (3 ω × 4 β, 240 + 144 panels, a few seconds) with the
    generator's own code and compare (a) with the coarse reference the generator stored in the
    metadata: same mesh, same solver — only round-off and BLAS summation order differ, 1e-6 of
    each row's scale; (b) with the stored fine-mesh database at the same ω, β: the mesh
    convergence spread, measured ≤ 1.9 %; 5 % (the memory fit's own bar) bounds it, while a
    wrong convention (conjugate, sign, frame, heading mirror) differs by O(100 %)."""
    pytest.importorskip("capytaine")
    from revolt_model import hydro_generate as hg
    db = HydroDatabase.load()
    ref = db.metadata["coarse_reference"]
    new = hg.coarse_reference()
    for key in ("added_mass", "radiation_damping", "excitation_re", "excitation_im"):
        a, b = np.array(new[key]), np.array(ref[key])
        scale = np.abs(b).max(axis=tuple(range(b.ndim - 1)), keepdims=True) + 1e-300
        print(f"\n{key}: max |new - stored coarse| / scale {np.abs(a - b).max() / scale.max():.1e}")
        np.testing.assert_allclose(a / scale, b / scale, rtol=0, atol=1e-6)
    X = np.array(new["excitation_re"]) + 1j * np.array(new["excitation_im"])
    for k, w in enumerate(new["omega"]):
        i = int(np.argmin(np.abs(db.omega - w)))
        for name, coarse, fine in (("A", np.array(new["added_mass"][k]), db.added_mass[i]),
                                   ("B", np.array(new["radiation_damping"][k]), db.radiation_damping[i])):
            all_fine = db.added_mass if name == "A" else db.radiation_damping
            d = np.sqrt(np.abs(np.einsum("wii,wjj->wij", all_fine, all_fine))).max(axis=0)
            err = np.abs(coarse - fine) / d
            print(f"ω = {w}: {name} coarse vs fine max {err.max():.2%}")
            assert err.max() < 0.05
        for m, bdeg in enumerate(new["heading_deg"]):
            j = int(np.argmin(np.abs(np.degrees(db.heading) - bdeg)))
            sx = np.abs(db.excitation[i]).max(axis=0)
            err = np.abs(X[k, m] - db.excitation[i, j]) / sx
            print(f"ω = {w}, β = {bdeg}: X coarse vs fine per DOF {np.round(err, 3)}")
            assert err.max() < 0.05


@pytest.mark.slow
def test_results_about_another_point_transform_to_the_body_origin():
    """Solve the coarse mesh about the waterline point (0, 0, 0) and about the body origin; the
    rigid-body transform A_O = Jᵀ A_P J, X_O = Jᵀ X_P (J from v_P = v_O + ω × (P − O)) maps one
    onto the other — the check that moments are about the deck origin. Same mesh and matrices:
    1e-6 of each entry's scale (round-off)."""
    pytest.importorskip("capytaine")
    from revolt_model import hydro_generate as hg
    w, betas = np.array([0.6, 1.4]), np.radians([30.0, 150.0])
    O = np.array([0.0, 0.0, hull.ORIGIN_ABOVE_WATER])
    P = np.array([1.0, 0.0, 0.0])
    rO = hg.solve(hg.build_body("coarse", rotation_center=O), w, betas, infinite=False, zero=False)
    rP = hg.solve(hg.build_body("coarse", rotation_center=P), w, betas, infinite=False, zero=False)
    for key in ("A", "B"):
        moved = hg.transform_to_point(A_P=rP[key], r_PO=P - O)
        scale = np.sqrt(np.abs(np.einsum("wii,wjj->wij", rO[key], rO[key]))) + 1e-6 * np.abs(rO[key]).max()
        print(f"\n{key}: max |moved - direct| / scale {np.abs(moved - rO[key]).max() / scale.min():.1e}")
        assert np.all(np.abs(moved - rO[key]) <= 1e-6 * scale)
    for key in ("F_diff", "F_FK"):
        moved = hg.transform_to_point(X_P=rP[key], r_PO=P - O)
        scale = np.abs(rO[key]).max(axis=(0, 1))
        assert np.all(np.abs(moved - rO[key]) <= 1e-6 * scale), key
    # and the stored moments are not about the waterline: the pitch moment would differ by
    # z × surge force, far above the tolerance
    assert np.abs(rP["F_FK"][..., 4] - rO["F_FK"][..., 4]).max() > 1e-2 * np.abs(rO["F_FK"][..., 4]).max()


@pytest.mark.slow      # a child process loading the database (~4-11 s)
def test_the_generator_is_not_on_the_simulation_path():
    """The database and the fit import no capytaine (the simulation needs only the file)."""
    import subprocess
    import sys
    code = ("import sys; import revolt_model.hydro as h, revolt_model.hull; "
            "h.HydroDatabase.load(); assert 'capytaine' not in sys.modules, 'capytaine imported'")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(str(np.load(DEFAULT_FILE)["metadata"]))["generator_command"].startswith(
        "python -m revolt_model.hydro_generate")
    assert OMEGA.shape == (30,) and HEADING.shape == (24,)


@pytest.mark.slow          # ~2-3 s: make test-fast stays under 90 s
def test_the_stored_fluid_memory_is_the_fit_of_the_stored_data(db):
    """Runs load the fit stored in the file (no 2.5-20 s fit per process); it must be the fit of
    that very data, so a regenerated database cannot run with a stale memory: a fresh fit's
    K(t) equals the stored one's to 1e-6 of its peak (the fit is deterministic; the margin is
    for BLAS round-off across machines)."""
    from revolt_model.hydro import stored_memory
    stored = stored_memory(DEFAULT_FILE)
    assert stored is not None, f"{DEFAULT_FILE} has no {MEMORY_KEYS}: run python -m revolt_model.hydro_generate"
    fresh = FluidMemory.fit(db, orders=stored.orders)
    t = np.linspace(0.0, 30.0, 301)
    Ks, Kf = stored.retardation(t), fresh.retardation(t)
    peak = np.abs(Kf).max(axis=0) + 1e-30
    worst = float(np.max(np.abs(Ks - Kf) / peak))
    print(f"stored vs fresh fit: max |dK| / peak = {worst:.2e}")
    assert worst < 1e-6
