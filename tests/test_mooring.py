"""Mooring at the quay: the line and fender rules, the pretension at the start, the
berth's stiffness, energy conservation without damping, the ship in ``integrated_waves`` with
and without its mooring, the free ship's first-order sway at the fenders' height in that sea in the
frequency domain (RAO × spectrum, :mod:`revolt_model.seakeeping`) with its time-domain
cross-check, and the scenario key ``mooring``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from revolt_model import Simulation
from revolt_model import kernel as K
from revolt_model.mooring import (MAX_FENDERS, MAX_LINES, RECORD, mooring_state,
                                           mooring_wrench)
from revolt_model.rotations import rot_zyx
from loading_runs.scenario import SCENARIO_DIR, ScenarioError, load_scenario


@pytest.fixture(scope="module")
def moored(params):
    """The thesis ship at its static equilibrium at the quay."""
    return Simulation(params, mooring="quay")


def _one_line(fairlead, bollard, k, L0, c):
    lines = np.zeros(MAX_LINES * RECORD)
    lines[:RECORD] = [*fairlead, *bollard, k, L0, c]
    return lines


def _one_fender(face, k, c, h=7.25):
    fenders = np.zeros(MAX_FENDERS * RECORD)
    fenders[:RECORD] = [*face, 0.0, 1.0, 0.0, h, k, c]
    return fenders


NO_FENDERS = np.zeros(MAX_FENDERS * RECORD)
NO_LINES = np.zeros(MAX_LINES * RECORD)


def test_a_line_pulls_k_times_its_stretch_towards_the_bollard_and_nothing_when_slack():
    """At rest a taut line's force is k (d − L0) along the fairlead→bollard direction, its moment
    r_f × f (to 1e-12 relative: a handful of roundings); slack (d ≤ L0) it carries nothing."""
    eta = np.array([0.3, -0.2, 7.4, 0.01, -0.02, 0.05])
    R = rot_zyx(*eta[3:6])
    r_f = np.array([26.0, 4.5, 0.0])
    b = np.array([38.0, 9.0, 5.4])
    d = float(np.linalg.norm(b - (eta[0:3] + R @ r_f)))
    k, c = 1.1e5, 5e4
    for L0 in (0.9 * d, 0.999 * d):
        F, M = mooring_wrench(eta, np.zeros(6), _one_line(r_f, b, k, L0, c), 1, NO_FENDERS, 0)
        u_b = R.T @ (b - (eta[0:3] + R @ r_f)) / d
        want = k * (d - L0) * u_b
        assert np.allclose(F, want, rtol=1e-12, atol=0.0)
        assert np.allclose(M, np.cross(r_f, want), rtol=1e-12, atol=1e-9)
    for L0 in (d, 1.2 * d):
        F, M = mooring_wrench(eta, np.ones(6) * 0.1, _one_line(r_f, b, k, L0, c), 1, NO_FENDERS, 0)
        assert not F.any() and not M.any()


def test_a_line_never_pushes():
    """The damping term may not make a tension negative: a fairlead closing on its bollard fast
    gives zero force, not a push; over 2000 random poses and twists no line force points away
    from its bollard (each tension ≥ 0 exactly: the clip is a comparison, no tolerance)."""
    r_f = np.array([12.0, 7.0, 0.0])
    b = np.array([-2.0, 9.0, 5.4])
    eta = np.array([0.0, 0.0, 7.36, 0.0, 0.0, 0.0])
    d = float(np.linalg.norm(b - eta[0:3] - r_f))
    lines = _one_line(r_f, b, 1e5, 0.99 * d, 5e4)
    # the fairlead moving at 1 m/s towards the bollard: k·stretch ≈ 1.4e4 N, c·ḋ = −5e4 N
    toward = (b - eta[0:3] - r_f) / d
    F, _ = mooring_wrench(eta, np.concatenate([toward, np.zeros(3)]), lines, 1, NO_FENDERS, 0)
    assert not F.any()
    rng = np.random.default_rng(5)
    for _ in range(2000):
        e = eta + rng.normal(0, [0.5, 0.5, 0.2, 0.02, 0.02, 0.02, ], 6)
        nu = rng.normal(0, [0.5, 0.5, 0.3, 0.02, 0.02, 0.02])
        F, _ = mooring_wrench(e, nu, lines, 1, NO_FENDERS, 0)
        R = rot_zyx(*e[3:6])
        g = R.T @ (b - (e[0:3] + R @ r_f))
        assert F @ g >= 0.0                   # along the line towards the bollard, or zero
        assert np.linalg.norm(np.cross(F, g)) <= 1e-9 * np.linalg.norm(F) * np.linalg.norm(g)


def test_a_fender_pushes_k_times_its_compression_and_never_pulls():
    """A fender face point 2 cm inside the hull's side pushes k_f·0.02 m along −n (body −y) at
    rest (1e-12 relative); outside the hull (a gap) nothing; over 2000 random states its force
    never has a component towards the quay (+y body: it never pulls)."""
    k, c = 2.25e6, 4.6e5
    eta = np.array([0.0, 0.0, 7.36, 0.0, 0.0, 0.0])
    face = np.array([4.5, 7.25 - 0.02, 3.6])
    F, M = mooring_wrench(eta, np.zeros(6), NO_LINES, 0, _one_fender(face, k, c), 1)
    want = np.array([0.0, -k * 0.02, 0.0])
    assert np.allclose(F, want, rtol=1e-12, atol=1e-6)
    r = face - eta[0:3]
    assert np.allclose(M, np.cross(r, want), rtol=1e-12, atol=1e-6)
    F, M = mooring_wrench(eta, np.zeros(6), NO_LINES, 0, _one_fender(face + [0, 0.05, 0], k, c), 1)
    assert not F.any() and not M.any()
    # compressed but the hull leaving at 0.5 m/s: k δ = 4.5e4 N, c δ̇ = −2.3e5 N → nothing
    F, _ = mooring_wrench(eta, np.array([0.0, -0.5, 0, 0, 0, 0]), NO_LINES, 0, _one_fender(face, k, c), 1)
    assert not F.any()
    rng = np.random.default_rng(6)
    for _ in range(2000):
        e = eta + rng.normal(0, [0.3, 0.05, 0.2, 0.02, 0.02, 0.01])
        nu = rng.normal(0, [0.3, 0.3, 0.3, 0.02, 0.02, 0.02])
        F, _ = mooring_wrench(e, nu, NO_LINES, 0, _one_fender(face, k, c), 1)
        assert F[1] <= 0.0 and abs(F[0]) == 0.0 and abs(F[2]) == 0.0


def test_the_compiled_wrench_is_the_sum_of_the_reported_tensions_and_fender_forces(moored):
    """``mooring_state`` (telemetry, the scene) and ``mooring_wrench`` (the kernel) are two
    implementations of the same rules: the sum of T u over the lines and −f n over the fenders,
    and their moments, agree to 1e-9 relative (rounding of sums of ~1e4–1e5 N terms) in 200
    random moving states near the berth."""
    m = moored.mooring
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(200):
        eta = m.pose + rng.normal(0, [0.1, 0.01, 0.05, 0.005, 0.002, 0.002])
        nu = rng.normal(0, [0.05, 0.05, 0.05, 0.005, 0.005, 0.005])
        F, M = m.wrench(eta, nu)
        s = mooring_state(eta, nu, m)
        R = rot_zyx(*eta[3:6])
        Fw = np.zeros(3)
        Mw = np.zeros(3)
        for t, pf, b in zip(s.tensions, s.fairleads, s.bollards):
            u = (b - pf) / np.linalg.norm(b - pf)
            Fw += t * u
            Mw += np.cross(pf - eta[0:3], t * u)
        for f, q, rec in zip(s.fender_forces, s.fender_faces, m.fender_records):
            n_w = R @ rec[3:6]
            Fw += -f * n_w
            Mw += np.cross(q - eta[0:3], -f * n_w)
        scale = max(np.abs(Fw).max(), 1.0)
        worst = max(worst, np.abs(R @ F - Fw).max() / scale, np.abs(R @ M - Mw).max() / (30 * scale))
    assert worst < 1e-9, worst


@pytest.mark.parametrize("hydrodynamics", ["thesis", "cummins"])
def test_every_line_carries_its_pretension_at_the_start(params, hydrodynamics):
    """At the initial pose (the static equilibrium at the quay) each line's tension is the
    documented pretension, 10 % of MBL (to 1e-9 relative: T = k (d − L0) is a difference of two
    ~13 m lengths ~9 cm apart, rounding ~1e-14 relative), the fenders carry the lines' net pull
    towards the quay (same tolerance) with a compression well inside their working range, and
    the heave, roll and pitch loads balance."""
    sim = Simulation(params, hydrodynamics=hydrodynamics, mooring="quay")
    mp = params.mooring
    s = sim.mooring_state
    T0 = mp.pretension_fraction * mp.line_mbl
    print(f"\n{hydrodynamics}: pose {np.round(sim.ship_pose, 5)}, roll {math.degrees(sim.ship_pose[3]):.3f} deg; "
          f"tensions {np.round(s.tensions, 6)} N (documented {T0:.1f} N); fender compression "
          f"{np.round(s.fender_compression * 1e3, 4)} mm, forces {np.round(s.fender_forces, 1)} N; "
          f"quay face y = {sim.mooring.quay_face_y:.4f} m; L0 {np.round(sim.mooring.line_records[:, 7], 4)} m")
    assert np.allclose(s.tensions, T0, rtol=1e-9, atol=0.0)
    R = sim.ship_rotation
    pull = sum(t * (b - f) / np.linalg.norm(b - f) for t, f, b in zip(s.tensions, s.fairleads, s.bollards))
    push = sum(-f * (R @ rec[3:6]) for f, rec in zip(s.fender_forces, sim.mooring.fender_records))
    assert pull[1] > 0.0
    assert abs(pull[1] + push[1]) <= 1e-9 * pull[1]
    assert np.all(s.fender_compression > 0.0)
    assert np.all(s.fender_compression < 0.05 * mp.fender_rated_deflection)


def test_the_moored_ship_starts_at_rest(moored):
    """Calm water, thesis hydrodynamics, 10 s of nothing: the moored ship stays where it started
    within 1e-5 m and 1e-6 rad (its static equilibrium at the quay; a start-up transient of the
    lines' ~40 kN pull against the fenders would move it by millimetres)."""
    sim = Simulation(moored.params, mooring=moored.mooring, ship_pose=moored.ship_pose)
    eta0 = sim.ship_pose
    worst = np.zeros(6)
    for _ in range(500):
        sim.step()
        worst = np.maximum(worst, np.abs(sim.ship_pose - eta0))
    print(f"\nlargest drift over 10 s: {worst}")
    assert np.all(worst[0:3] < 1e-5) and np.all(worst[3:6] < 1e-6)


def test_the_berth_restores_surge_sway_and_yaw(moored):
    """Stiffness of the mooring at the berth, K = −∂τ/∂η (central differences, steps 1 mm and
    1e-5 rad: inside the fenders' 1 mm pre-compression and far from any line going slack, so the
    wrench is smooth there): positive in surge, sway and yaw (restoring); in sway the fenders
    (towards the quay, 4 × 2.25 MN/m) dominate the lines."""
    m = moored.mooring
    eta0 = m.pose
    zero = np.zeros(6)

    def tau(eta):            # world-frame force and the yaw moment (ψ small: body z ≈ world z)
        F, M = m.wrench(eta, zero)
        R = rot_zyx(*eta[3:6])
        return np.concatenate([R @ F, R @ M])

    K_diag = {}
    for i, name, h in ((0, "surge", 1e-3), (1, "sway", 1e-3), (5, "yaw", 1e-5)):
        e = np.zeros(6)
        e[i] = h
        K_diag[name] = -(tau(eta0 + e)[i] - tau(eta0 - e)[i]) / (2 * h)
    # sway away from the quay only (fenders unloaded): the lines alone
    e = np.zeros(6)
    e[1] = -0.05
    k_lines = -(tau(eta0 + e)[1] - tau(eta0 + 2 * e)[1]) / 0.05
    print(f"\nberth stiffness: surge {K_diag['surge']:.4g} N/m, sway {K_diag['sway']:.4g} N/m "
          f"(lines alone, off the fenders: {k_lines:.4g} N/m), yaw {K_diag['yaw']:.4g} N m/rad")
    assert K_diag["surge"] > 0 and K_diag["sway"] > 0 and K_diag["yaw"] > 0 and k_lines > 0
    kf = moored.params.mooring.fender_stiffness
    assert K_diag["sway"] > 4 * kf
    assert k_lines < 0.1 * kf


def _conservative(p):
    return p.replace(ship__D11=0.0, ship__D22=0.0, ship__D33=0.0, ship__D44=0.0, ship__D55=0.0, ship__D66=0.0,
                     wire__damping_ratio=0.0, spreader__drag_coefficient=0.0,
                     mooring__line_damping_ratio=0.0, mooring__fender_damping_ratio=0.0)


@pytest.mark.slow
def test_the_undamped_moored_ship_conserves_energy(params):
    """Every damping off (hull, wire, lines, fenders), thesis hydrodynamics: the ship pushed off
    its berth (sway 0.1 m/s away from the quay, surge 0.1 m/s, yaw 0.001 rad/s) swings on its
    lines, comes back onto its fenders and bounces: the total energy (with the lines' and
    fenders' elastic energy) drifts < 0.1 % of the energy put in over 120 s (RK4 at 10 ms; each
    fender contact is a kink in the force, which costs RK4 accuracy: the same limit as the
    unmoored conservation test)."""
    p = _conservative(params)
    rest = Simulation(p, mooring="quay")
    e_rest = rest.energy()
    sim = Simulation(p, ship_pose=rest.ship_pose, ship_twist=[0.1, -0.1, 0.0, 0.0, 0.0, 0.001],
                     mooring=rest.mooring)
    e0 = sim.energy()
    injected = e0 - e_rest
    worst, touched, slack = 0.0, 0, 0
    for _ in range(int(120.0 / sim.control_period)):
        sim.step()
        s = sim.mooring_state
        touched += bool((s.fender_forces > 0).any())
        slack += bool((s.tensions == 0).any())
        if sim.tick % 25 == 0:
            worst = max(worst, abs(sim.energy() - e0))
    print(f"\nenergy: injected {injected / 1e3:.2f} kJ, worst drift {worst:.3g} J = {worst / injected:.2e} of it; "
          f"ticks with a fender touching {touched}, with a slack line {slack}")
    assert injected > 0 and touched > 0
    assert worst < 1e-3 * injected


def _run(mooring: str):
    """``integrated_waves`` headless to its duration (the job lands at ~40 s; ``settle`` keeps the
    run going, every controller off, to the end): the body-origin poses, the horizontal track of
    the ship's centreline at the fenders' height (the ship rolls up to 14° as the crane slews
    its load over to port: its deck-level origin swings ~1 m with it while its hull at the
    fenders moves little), and the mooring's tensions and fender compressions."""
    from loading_runs.closed_loop import ClosedLoop

    sc = load_scenario("integrated_waves", overrides={"mooring": mooring})
    loop = ClosedLoop(sc, settle=sc.duration, summary=False, trace=False)
    sim = loop.sim
    eta0 = sim.ship_pose
    # the body point on the centreline at the fenders' (world) height at the start
    r_f = np.array([0.0, 0.0, sim.params.mooring.fender_z - eta0[2]])
    poses, track, tensions, compression = [], [], [], []
    while loop.step():
        eta = sim.ship_pose
        poses.append(eta)
        track.append(eta[0:3] + rot_zyx(*eta[3:6]) @ r_f)
        s = sim.mooring_state
        if s is not None:
            tensions.append(s.tensions)
            compression.append(s.fender_compression)
    return sc, sim, np.array(poses), np.array(track), np.array(tensions), np.array(compression)


@pytest.fixture(scope="module")
def wave_runs():
    """Both runs of ``integrated_waves``, moored and free: (sim, body-origin offsets, hull track
    offsets at the fenders' height, its horizontal distance, tensions, fender compressions)."""
    out = {}
    for moor in ("quay", "none"):
        sc, sim, poses, track, T, D = _run(moor)
        d = track - track[0]
        out[moor] = (sim, poses - poses[0], d, np.hypot(d[:, 0], d[:, 1]), T, D)
        assert np.isfinite(poses).all()
        assert sim.time >= 120.0 - 1e-9
    sim, de, d, horiz, T, D = out["quay"]
    mp = sim.params.mooring
    print(f"\nmooring: quay, {sim.time:.1f} s: hull at the fenders' height: max horizontal excursion "
          f"{horiz.max():.3f} m (surge {np.abs(d[:, 0]).max():.3f} m, sway {d[:, 1].min():+.3f}/{d[:, 1].max():+.3f} m); "
          f"deck-level origin sway {de[:, 1].min():+.3f}/{de[:, 1].max():+.3f} m, yaw "
          f"{math.degrees(np.abs(de[:, 5]).max()):.3f} deg; tensions min {T.min() / 1e3:.2f} kN, max "
          f"{T.max() / 1e3:.2f} kN (per line {np.round(T.max(axis=0) / 1e3, 1)} kN; MBL {mp.line_mbl / 1e3:.1f} kN, "
          f"MEG4 WLL {0.5 * mp.line_mbl / 1e3:.1f} kN); slack {100 * np.mean(T == 0):.0f} % of line-ticks; "
          f"max fender deflection {D.max():.3f} m (rated {mp.fender_rated_deflection:.2f} m)")
    sim_n, de_n, d_n, horiz_n, _, _ = out["none"]
    # the slow drift: sway at the fenders' height averaged over 21 s (3 Tp), the wave-frequency
    # motion (which no mooring line restrains) filtered out
    n = int(round(3 * 7.0 / sim.control_period))
    for label, dd in (("quay", d), ("none", d_n)):
        slow = np.convolve(dd[:, 1], np.ones(n) / n, mode="valid")
        print(f"mooring: {label}: slow-drift sway (21 s mean) {slow.min():+.3f}/{slow.max():+.3f} m")
    print(f"mooring: none: hull at the fenders' height: max horizontal excursion {horiz_n.max():.3f} m "
          f"(surge {np.abs(d_n[:, 0]).max():.3f} m, sway {d_n[:, 1].min():+.3f}/{d_n[:, 1].max():+.3f} m); deck-level "
          f"origin sway {de_n[:, 1].min():+.3f}/{de_n[:, 1].max():+.3f} m, yaw {math.degrees(np.abs(de_n[:, 5]).max()):.3f} deg")
    return out


@pytest.mark.slow
def test_integrated_waves_on_the_mooring_and_free(wave_runs):
    """``integrated_waves`` (JONSWAP Hs 1 m, Tp 7 s, beam seas, 8 m/s wind and a 0.3 m/s current
    towards the quay, the loading job from 60 s) headless for its whole duration, moored and free
    (figures printed): on the mooring every line tension stays ≥ 0 and finite and no fender
    compresses beyond its rated deflection (0.40 m, its working range); the free ship drifts with
    the wind and the current far further than the moored one moves."""
    sim, _, _, horiz, T, D = wave_runs["quay"]
    mp = sim.params.mooring
    assert np.isfinite(T).all() and np.isfinite(D).all()
    assert T.min() >= 0.0
    assert D.max() < mp.fender_rated_deflection
    _, _, d_n, horiz_n, _, _ = wave_runs["none"]
    faces_y = sim.mooring.fender_records[:, 1]
    assert 0.5 * sim.params.ship.beam + d_n[:, 1].max() > faces_y.min()    # through the quay's fenders
    assert horiz_n.max() > 10.0 * horiz.max()


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured, the fenders' working range not kept: in integrated_waves (with its wind and "
                   "current) the hull at the fenders' height moves up to 2.2 m off the quay (the fenders' working range "
                   "is 0.40 m) and the stern line snatches to 149 kN (MBL 98 kN). Causes, both in the model as it is: "
                   "(1) the one-sided fenders rectify the first-order (zero-mean) wave-frequency sway, which no line "
                   "restrains, into kicks off the quay (waves alone, crane parked: 2.4 m, 125 kN); (2) the crane's heel "
                   "towards the quay during the job (~14 deg, GM 0.27 m) rolls the hull into the fenders (Hs 0.3 m, no "
                   "wind: still 1.1 m). Not modelled: mean wave drift, the quay wall's reflection, the hull-wall gap")
def test_the_moored_hulls_excursion_stays_within_the_fenders_working_range(wave_runs):
    """The berth's requirement: the moored hull's horizontal excursion within the
    fenders' working range (0.40 m) and every tension below the MBL.  Strict xfail: it fails the
    suite the day it passes."""
    sim, _, _, horiz, T, D = wave_runs["quay"]
    mp = sim.params.mooring
    assert horiz.max() < mp.fender_rated_deflection
    assert T.max() < mp.line_mbl


def _fender_height_sway(params):
    """The frequency-domain figures of integrated_waves' sea: the free ship's first-order sway at the
    fenders' height (crane parked as ``integrated_waves`` starts, and the hull alone), and the
    stiffest-needed linear restraint (:mod:`revolt_model.seakeeping`)."""
    from revolt_model import seakeeping as sk
    from revolt_model.cummins import load_cummins

    sc = load_scenario("integrated_waves")
    h = load_cummins(params)
    mp = params.mooring
    y_side = 0.5 * params.ship.beam                       # m, the hull side the fenders bear on
    xs = np.array([0.0, *mp.fender_x])                    # m: midship and the four fenders' stations
    ships = {"crane": sk.linear_ship(params, h, sc.joints, sc.wire_length), "hull": sk.linear_ship(params, h)}
    free = {k: sk.hull_point_sway(h, s, sc.sea_state, sc.duration, xs, y_side, mp.fender_z) for k, s in ships.items()}
    return sc, h, ships, free, xs, y_side


def test_the_free_ships_first_order_sway_at_the_fenders_already_fills_their_working_range(params, moored):
    """The fenders' working range in the frequency domain (RAO × JONSWAP, no mooring): the
    first-order sway of the hull at the fenders' height (world z = fender_z, midship and the four
    fenders' stations, roll and yaw lever arms included) in ``integrated_waves``' sea (Hs 1 m,
    Tp 7 s, γ 3.3, beam, long-crested) has σ ≈ 0.15 m, 4σ ≈ 0.6 m and an expected largest single
    amplitude σ √(2 ln N) (the mode of the largest) over the scenario's 180 s (N ≈ 27 zero up-crossings) of ≈ 0.40 m: the
    fenders' whole working range, with the crane parked (ship + crane + spreader 2444 t) or for
    the hull alone (2400 t).  Asserted: that ratio within [0.8, 1.25] (the RAO's BEM and the
    0.1 rad/s grid are good to a few %, the time domain reproduces it to ~1 %, see the next
    test; the statistic itself is the mode of the maximum).

    And what a mooring can do about it (linear springs along y, N/m):
    * the quay's lines (36 kN/m in sway off the fenders), even were every one a breast line
      (Σ EA/L0 = 436 kN/m athwartships at deck, an upper bound on their sway stiffness): natural
      periods ≫ 7 s: the stiffness far below (m + A22) ω², so at the wave frequency they can only add to the
      sway (asserted: no stiffness up to that bound lowers the expected maximum; at the bound
      the deck-level spring's sway–roll coupling raises it by ~30 %);
    * a restraint at the fenders stiff enough (k above (m + A22) ω²: T_n below the waves') to bring the expected maximum
      down to 0.40 m needs ≈ 10 MN/m (T_n ≈ 4 s) and carries an expected maximum force ≥ the
      first-order wave force itself (quasi-statically it must: ≈ 1.5 MN), asserted ≥ 3 × the
      four lines' combined MBL (4 × 98.1 kN)."""
    from revolt_model import seakeeping as sk

    sc, h, ships, free, xs, y_side = _fender_height_sway(params)
    mp = params.mooring
    db = h.database
    beta = math.radians(sc.sea_state.heading)              # ship at ψ = 0: the database's β
    w7 = 2 * math.pi / sc.sea_state.tp
    limit = mp.fender_rated_deflection
    for key, ship in ships.items():
        x7 = sk.rao(h, ship, w7, beta)
        print(f"\n{ship.label}: RAO at 2π/{sc.sea_state.tp:g} s, per m of wave amplitude: |surge, sway, heave| "
              f"{np.round(np.abs(x7[0:3]), 4)} m, |roll, pitch, yaw| {np.round(np.degrees(np.abs(x7[3:6])), 3)} deg; "
              f"phase {np.round(np.degrees(np.angle(x7)), 1)} deg")
        for x, sy, sx in zip(xs, free[key].sway, free[key].surge):
            print(f"  x = {x:+5.1f} m, fender height: sway σ {sy.sigma:.4f} m, 4σ {4 * sy.sigma:.3f} m, T_z "
                  f"{sy.zero_crossing_period:.2f} s, N {sy.crossings:.1f} in {sc.duration:.0f} s, expected max "
                  f"{sy.expected_max:.3f} m (mean of the max {sy.mean_max:.3f} m); surge σ {sx.sigma:.4f} m")
        ratio = free[key].worst.expected_max / limit
        print(f"  worst station: expected max / working range {ratio:.3f}")
        assert 0.8 <= ratio <= 1.25, (key, ratio)

    ship = ships["crane"]
    z_deck = 0.0                                   # m, body: the fairleads are on deck
    m = moored.mooring
    eta0 = m.pose
    # the berth's lines alone in sway (off the fenders), as in test_the_berth_restores_surge_sway_and_yaw
    e = np.array([0.0, -0.05, 0.0, 0.0, 0.0, 0.0])
    f_y = [(rot_zyx(*eta[3:6]) @ m.wrench(eta, np.zeros(6))[0])[1] for eta in (eta0 + e, eta0 + 2 * e)]
    k_berth = -(f_y[0] - f_y[1]) / 0.05                         # N/m
    k_breast = float(m.line_records[:, 6].sum())                # N/m, Σ EA/L0: every line athwartships
    m22 = ship.M[1, 1] + db.A(w7)[1, 1]                         # kg, m + A22(ω_p)
    free_max = free["crane"].worst.expected_max
    for label, k in (("the berth's lines", k_berth), ("every line a breast line", k_breast)):
        soft = sk.hull_point_sway(h, ship, sc.sea_state, sc.duration, xs, y_side, mp.fender_z,
                                  restraint=[(k, (0.0, y_side, z_deck))])
        print(f"{label}: k = {k / 1e3:.0f} kN/m at deck, T_n = 2π √((m + A22(ω_p))/k) = "
              f"{2 * math.pi * math.sqrt(m22 / k):.1f} s; expected max {soft.worst.expected_max:.3f} m "
              f"(free {free_max:.3f} m), their force's expected max {soft.restraint_force.expected_max / 1e3:.1f} kN")
    assert 2 * math.pi * math.sqrt(m22 / k_breast) > 2 * sc.sea_state.tp
    # a spring with k < (m + A22) ω² can only add to the wave-frequency sway: no line stiffness up
    # to the breast-line bound brings the expected max down (more than the 1e-3 of the grid)
    worst = [sk.hull_point_sway(h, ship, sc.sea_state, sc.duration, xs, y_side, mp.fender_z,
                                restraint=[(k, (0.0, y_side, z_deck))]).worst.expected_max
             for k in np.linspace(0.0, k_breast, 9)]
    assert min(worst) >= (1.0 - 1e-3) * free_max, worst

    # the stiff branch: the smallest k (total, split over the four fenders' stations) above the
    # resonant stiffness with the expected max ≤ the working range
    def restrained(k):
        return sk.hull_point_sway(h, ship, sc.sea_state, sc.duration, xs[1:], y_side, mp.fender_z,
                                  restraint=[(k / 4, (x, y_side, mp.fender_z - ship.pose[2])) for x in xs[1:]])

    ks = np.geomspace(1e5, 1e9, 41)
    above = [restrained(k).worst.expected_max > limit for k in ks]
    i = max(j for j, a in enumerate(above) if a)
    lo, hi = ks[i], ks[i + 1]
    while hi / lo > 1.001:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if restrained(mid).worst.expected_max > limit else (lo, mid)
    need = restrained(hi)
    w, S = sk.sea_grid(sc.sea_state)
    wave_force = sk.response_statistics(db.X(w, beta)[:, 1], w, S, sc.duration)
    lines_mbl = mp.line_mbl * m.n_lines
    print(f"restraint at the fenders for an expected max of {limit:.2f} m: k = {hi / 1e6:.2f} MN/m (T_n "
          f"{2 * math.pi * math.sqrt(m22 / hi):.2f} s); its force σ {need.restraint_force.sigma / 1e3:.0f} kN, "
          f"expected max {need.restraint_force.expected_max / 1e3:.0f} kN; the first-order wave sway force "
          f"σ {wave_force.sigma / 1e3:.0f} kN, expected max {wave_force.expected_max / 1e3:.0f} kN; "
          f"the lines' combined MBL {lines_mbl / 1e3:.1f} kN")
    assert need.restraint_force.expected_max >= 0.9 * wave_force.expected_max
    assert need.restraint_force.expected_max >= 3.0 * lines_mbl


@pytest.mark.slow      # a 180 s free-ship run in waves (~2-6 s)
def test_the_time_domain_free_ship_reproduces_the_frequency_domain_sway_at_the_fenders(params):
    """Cross-check: the kernel (Cummins, fluid memory) with ``integrated_waves``' sea (seed 1,
    200 components), the crane parked, no wind, no current, no mooring, 180 s: the sway of the
    hull at the fenders' height, high-passed at 0.3 rad/s (the slow drift of a ship with no
    restoring, and the roll's 27 s transient, out), equals the phase-resolved frequency-domain
    series of the same components Re Σ A_j H_y(ω_j) e^{iω_j t} (same filter) within 3 % RMS of σ
    over 50-160 s (past the 30 s fade-in; measured 1.1 %: the fluid memory's fit and the
    nonlinear kinematics); and both σ equal the spectrum's within 6 % (one 150 s record's
    scatter against the spectrum's σ)."""
    from revolt_model import seakeeping as sk
    from revolt_model.waves import WaveField

    sc, h, ships, free, _, y_side = _fender_height_sway(params)
    ship = ships["crane"]
    field = WaveField.realise(sc.sea_state, g=params.environment.gravity)
    sim = Simulation(params, joints=sc.joints, wire_length=sc.wire_length, hydrodynamics="cummins", hydro=h,
                     waves=field)
    eta0 = sim.ship_pose
    r = np.array([0.0, y_side, params.mooring.fender_z - eta0[2]])
    n = int(round(sc.duration / sim.control_period))
    t, y = np.empty(n), np.empty(n)
    for i in range(n):
        sim.step()
        e = sim.ship_pose
        t[i], y[i] = sim.time, (e[0:3] + rot_zyx(*e[3:6]) @ r)[1]
    x6 = sk.rao(h, ship, field.omega, math.radians(sc.sea_state.heading))
    c = field.complex_amplitudes(0.0, 0.0) * sk.point_rao(x6, ship.pose, r)[:, 1]
    sel = t >= 30.0
    y_fd = np.real(np.exp(1j * np.outer(t[sel], field.omega)) @ c)

    def high_pass(v):                       # FFT, 0.3 rad/s
        V = np.fft.rfft(v - v.mean())
        V[np.fft.rfftfreq(v.size, sim.control_period) * 2 * math.pi < 0.3] = 0.0
        return np.fft.irfft(V, v.size)

    a, b = high_pass(y[sel]), high_pass(y_fd)
    core = (t[sel] >= 50.0) & (t[sel] <= 160.0)
    err = math.sqrt(np.mean((a[core] - b[core]) ** 2)) / b[core].std()
    spec = free["crane"].sway[0]
    print(f"\nfree ship, crane parked, 180 s: sway at the fenders' height (midship), wave-frequency σ: time domain "
          f"{a[core].std():.4f} m, frequency domain (these components) {b[core].std():.4f} m, spectrum {spec.sigma:.4f} m; "
          f"RMS difference {err * 100:.2f} % of σ; largest |y| in the record {np.abs(a[core]).max():.3f} m "
          f"(spectrum's expected max {spec.expected_max:.3f} m); raw y − y0 {y.min() - y[0]:+.3f}/{y.max() - y[0]:+.3f} m")
    assert err <= 0.03
    assert abs(a[core].std() / spec.sigma - 1.0) <= 0.06


def _scenario_file(tmp_path: Path, extra: str) -> Path:
    base = (SCENARIO_DIR / "integrated_waves.yaml").read_text()
    path = tmp_path / "moored.yaml"
    path.write_text(base + extra)
    return path


@pytest.mark.parametrize("extra, want", [("", "quay"), ("mooring: none\n", "none"), ("mooring: quay\n", "quay")])
def test_the_mooring_key_defaults_to_quay_in_a_sea(tmp_path, extra, want):
    """``mooring`` is ``quay`` by default with a sea state, ``none`` without one (DESIGN §9)."""
    assert load_scenario(str(_scenario_file(tmp_path, extra))).mooring == want
    assert load_scenario("integrated").mooring == "none"
    assert load_scenario("integrated", overrides={"mooring": "quay"}).mooring == "quay"


@pytest.mark.parametrize("extra", ["mooring: dock\n", "mooring: yes\n", "mooring: [quay]\n", "mooring:\n"])
def test_a_bad_mooring_is_one_error_naming_the_key_and_the_file(tmp_path, extra):
    path = _scenario_file(tmp_path, extra)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(str(path))
    assert "mooring: must be one of" in str(exc.value) and str(path) in str(exc.value) and "quay" in str(exc.value)


def test_a_bad_mooring_argument_is_refused_by_the_simulation(params):
    with pytest.raises(ValueError, match="mooring must be one of quay, none"):
        Simulation(params, mooring="dock")


def test_without_a_mooring_the_kernel_has_none(params):
    """The calm / thesis path: no mooring, the switch and the tables zero (the bag digests check
    that these runs are bit-identical)."""
    sim = Simulation(params)
    assert sim.mooring is None and sim.mooring_state is None
    assert sim._P[K.P_MOORING_ON] == 0.0 and not sim._P[K.P_LINES:K.P_FENDERS + MAX_FENDERS * RECORD].any()


def test_the_lines_fenders_and_quay_are_in_the_3d_scene(moored):
    """A moored run's markers: one line per mooring line from its fairlead to its bollard (the
    telemetry's points exactly), one box per fender reaching from the quay face to the hull
    side (its length the uncompressed height less the compression, to 1e-12 m), the quay box
    with its seaward face on the quay face; and they encode as a MarkerArray."""
    from msgs_py.codecs import encode_marker_array
    from revolt_sim_node.visualization import scene

    prims = scene(moored)
    by_ns = {}
    for prim in prims:
        by_ns.setdefault(prim.ns, []).append(prim)
    s = moored.mooring_state
    assert len(by_ns["mooring_lines"]) == moored.mooring.n_lines
    for line, f, b in zip(by_ns["mooring_lines"], s.fairleads, s.bollards):
        assert line.points == (tuple(f), tuple(b))
    H = moored.params.mooring.fender_height
    assert len(by_ns["fenders"]) == moored.mooring.n_fenders
    for box, dl in zip(by_ns["fenders"], s.fender_compression):
        assert abs(box.size[1] - (H - dl)) < 1e-12
    (quay,) = by_ns["quay"]
    assert abs(quay.centre[1] - 0.5 * quay.size[1] - moored.mooring.quay_face_y) < 1e-12
    assert len(encode_marker_array(0.0, prims)) > 0
