"""``hydrodynamics: cummins``: the time-domain ship in waves against the frequency
domain of the same database, a released ship's energy, the static heel in both modes, the
irregular-sea response spectra and the speed.

The frequency-domain twin of the simulation is x = [−ω²(M + A(ω)) + iω(B(ω) + D) + C]⁻¹ X(ω, β)
with A(ω), B(ω) those of the fitted fluid memory (``HydroDatabase.frequency_response(memory=)``:
the BEM's differ from the fit's by ≤ 3.7 %, printed too), M the rigid-body mass of ship, crane
and spreader about the body origin in the seakeeping axes at the static equilibrium, C the
hull's buoyancy plus every weight at its height there, D the viscous damping.  The horizontal plane has no restoring and a free ship drifts away from its start under
the second-order mean loads of the time domain (0.07 rad of yaw within 400 s at 45°), which
changes its heading to the waves; a soft horizontal restraint (60 s natural periods in surge,
sway and yaw: the quay's mooring lines are stiffer) holds it in both models alike.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from revolt_model import ShipCraneModel, Simulation, load_params, warm_up
from revolt_model import kernel as K
from revolt_model.rotations import rot_zyx
from revolt_model.seakeeping import point_mass
from revolt_model.cummins import load_cummins
from revolt_model.waves import SeaState, WaveField

PARKED = (math.pi, 0.663, -0.995)   # the thesis' start: boom over the stern, on the centreline
WIRE = 1.0                           # m: a short wire, the spreader's pendulum (3.1 rad/s) far above the waves
RESTRAINT_PERIOD = 60.0              # s, surge/sway/yaw (see the module docstring)
SETTLE = 400.0                       # s simulated before the fit window (the roll transient decays ~e^-5)


@pytest.fixture(scope="module")
def setup():
    p = load_params()
    warm_up(p)
    h = load_cummins(p)
    model = ShipCraneModel(p)
    G, _ = K.crane_frames(np.array(PARKED), model.P)
    tip = G[2]
    # linearised about the static equilibrium (0.9° of trim): the body's rigid-body mass in the
    # seakeeping axes, M_sk = J⁻ᵀ M_b J⁻¹ (η̇ = J ν), and every weight at its height there
    eq = Simulation(p, joints=PARKED, wire_length=WIRE, hydrodynamics="cummins", hydro=h).ship_pose
    Jinv = np.linalg.inv(K.seakeeping_jacobian(eq, model.P))
    M_b = model.mass_matrix(PARKED)[0:6, 0:6] + point_mass(p.spreader.mass, tip)
    M = Jinv.T @ M_b @ Jinv
    R0 = rot_zyx(*eq[3:6])
    g = p.environment.gravity
    C = h.buoyancy_stiffness.copy()
    for m, r in [(p.ship.mass, p.ship.cog_body)] + list(zip(p.crane.link_masses, G[3:6])) + [(p.spreader.mass, tip)]:
        z = (R0 @ np.asarray(r))[2]
        C[3, 3] -= m * g * z
        C[4, 4] -= m * g * z
    # a floating body's restoring does not depend on its yaw (the kernel's Euler-angle form):
    # Capytaine's C46/C56 (−ρg∇x_B + Σ m g x) are that of a reference that is not in equilibrium
    C[3, 5] = C[4, 5] = 0.0
    k = np.zeros(6)
    for i in (0, 1, 5):
        k[i] = (M[i, i] + h.added_mass[i, i]) * (2 * math.pi / RESTRAINT_PERIOD) ** 2
    return p, h, M, C + np.diag(k), k


def _time_domain(setup, period, heading, settle=SETTLE):
    """Steady complex amplitudes per metre of wave amplitude (heave, roll, pitch...: all 6), in
    the file's e^{+iωt} convention, from a least-squares fit over the last 6 periods (a
    quadratic trend removed)."""
    p, h, M, C, k = setup
    w = 2 * math.pi / period
    field = WaveField.realise(SeaState(spectrum="regular", hs=1.0, tp=period, heading=heading, seed=1))
    sim = Simulation(p, joints=PARKED, wire_length=WIRE, hydrodynamics="cummins", hydro=h, waves=field)
    eta0 = sim.ship_pose
    n = int(round(settle / sim.control_period))
    t = np.arange(1, n + 1) * sim.control_period
    eta = np.empty((n, 6))
    for i in range(n):
        e = sim.ship_pose - eta0
        sim.step(external=(-k[0] * e[0], -k[1] * e[1], 0.0, 0.0, 0.0, -k[5] * e[5]))
        eta[i] = sim.ship_pose
    sel = t > settle - 6 * period
    tt = t[sel] - t[sel].mean()
    A = np.column_stack([np.ones(sel.sum()), tt, tt ** 2, np.cos(w * t[sel]), np.sin(w * t[sel])])
    coef = np.linalg.lstsq(A, eta[sel], rcond=None)[0]
    a, phase = field.amplitude[0], field.phase[0]
    return (coef[3] - 1j * coef[4]) / (a * np.exp(1j * phase))


CASES = [(T, beta) for beta in (180.0, 90.0, 45.0) for T in (5.0, 7.0, 10.0, 14.0, 20.0)]
DOFS = {2: "heave", 3: "roll", 4: "pitch"}


@pytest.mark.slow
def test_regular_waves_equal_the_frequency_domain(setup):
    """Heave, roll and pitch, periods 5–20 s, head (180°), beam (90°) and quartering (45°) seas:
    |x_TD − x_FD| ≤ 3 % of |x_FD| (amplitude and phase together: 3 % is also 1.7° of phase)
    for every response that matters — at least 10 % of that DOF's largest response over the
    cases (roll in head seas and pitch in beam seas are zero by symmetry and round-off here).
    The frequency domain is linearised about the simulation's own static equilibrium (0.9° of
    trim: linearised about the design attitude instead, the roll–yaw coupling of the inertia
    is off by θ0 (I_zz − I_xx), 80 % of I_xz, and quartering roll misses by 3–4 %)."""
    p, h, M, C, k = setup
    db = h.database
    rows = []
    for T, beta in CASES:
        w = 2 * math.pi / T
        td = _time_domain(setup, T, beta)
        twin = db.frequency_response(M, C, w, math.radians(beta), D=h.damping, memory=h.memory)
        bem = db.frequency_response(M, C, w, math.radians(beta), D=h.damping)
        rows.append((T, beta, td, twin, bem))
    biggest = {i: max(abs(r[3][i]) for r in rows) for i in DOFS}
    failures = []
    print("\n  T    β   dof     |x_TD|    |x_FD|  phase TD/FD [deg]  err vs twin  err vs BEM")
    for T, beta, td, twin, bem in rows:
        for i, name in DOFS.items():
            err = abs(td[i] - twin[i]) / abs(twin[i])
            err_bem = abs(td[i] - bem[i]) / abs(bem[i])
            matters = abs(twin[i]) >= 0.1 * biggest[i]
            limit = 0.03
            flag = "" if not matters else ("ok" if err <= limit else "FAIL")
            print(f"{T:4.0f} {beta:4.0f}  {name:5s} {abs(td[i]):9.4g} {abs(twin[i]):9.4g}  "
                  f"{math.degrees(np.angle(td[i])):7.1f}/{math.degrees(np.angle(twin[i])):7.1f}  "
                  f"{err * 100:9.2f} %  {err_bem * 100:8.2f} %  {flag}")
            if matters and err > limit:
                failures.append(f"T={T} β={beta} {name}: {err * 100:.2f} % > {limit * 100:.0f} %")
    assert not failures, failures


@pytest.mark.slow
@pytest.mark.parametrize("heading", [180.0, 90.0])
def test_long_waves_heave_with_the_surface(setup, heading):
    """25 s waves: the ship rides them, heave amplitude within 5 % of the wave amplitude."""
    td = _time_domain(setup, 25.0, heading)
    print(f"\n25 s, heading {heading:.0f}: heave / wave amplitude = {abs(td[2]):.4f}")
    assert abs(abs(td[2]) - 1.0) <= 0.05


@pytest.mark.slow      # 120 s of a released ship, its energy every step (~6-16 s)
def test_a_released_ship_in_calm_water_never_gains_energy():
    """Released from a heave, roll and pitch offset with a sway and roll velocity: the mechanical
    energy (kinetic with A(∞), buoyancy, weights, wire) never rises above its start (the fluid
    memory is passive, the viscous terms dissipate) and has lost most of it after 120 s.  The
    1e-9 margin is the integrator's round-off on a 3e5 J offset energy."""
    p = load_params()
    h = load_cummins(p)
    eq = Simulation(p, hydrodynamics="cummins", hydro=h).ship_pose
    eta = eq + np.array([0.0, 0.0, 0.3, 0.02, 0.005, 0.0])
    sim = Simulation(p, hydrodynamics="cummins", hydro=h, ship_pose=eta, ship_twist=(0.0, 0.2, 0.0, 0.005, 0.0, 0.0))
    rest = Simulation(p, hydrodynamics="cummins", hydro=h).energy()
    e0 = sim.energy() - rest
    worst = 0.0
    for _ in range(6000):
        sim.step()
        worst = max(worst, sim.energy() - rest - e0)
    left = (sim.energy() - rest) / e0
    print(f"\noffset energy {e0:.4g} J; largest rise {worst:.3g} J; left after 120 s {left * 100:.1f} %")
    assert worst <= 1e-9 * abs(e0) + 1e-6
    assert left < 0.5


@pytest.mark.parametrize("hydrodynamics", ["thesis", "cummins"])
def test_the_static_equilibrium_is_at_rest(hydrodynamics):
    """The start pose (static_equilibrium) of either mode is where the kernel's loads balance:
    10 s left alone, the ship moves < 0.1 mm and < 1e-6 rad (round-off of the solve)."""
    from revolt_model import THESIS_START_JOINTS
    sim = Simulation(load_params(), joints=THESIS_START_JOINTS, hydrodynamics=hydrodynamics)
    eta0 = sim.ship_pose
    for _ in range(500):
        sim.step()
    d = sim.ship_pose - eta0
    assert np.all(np.abs(d[0:3]) < 1e-4) and np.all(np.abs(d[3:6]) < 1e-6), d


@pytest.mark.slow      # a whole integrated run for its end pose (~10-29 s)
def test_the_static_heel_of_the_integrated_end_pose_in_both_modes():
    """The integrated case's end pose (crane over the container to port, wire out): Table 4's C44
    holds a GM averaged over crane poses (app. D) while the link weights also act at their
    heights, counting the crane's height twice; cummins counts every weight once at its height
    against the hull's own buoyancy.  The thesis reports 8.5° (§8.5)."""
    from loading_runs.closed_loop import ClosedLoop
    from loading_runs.scenario import load_scenario
    loop = ClosedLoop(load_scenario("integrated"), summary=False, trace=False)
    while loop.step():
        pass
    q, L = loop.sim.joint_angles, loop.sim.wire_length
    p = load_params()
    heel = {}
    for mode in ("thesis", "cummins"):
        sim = Simulation(p, joints=q, wire_length=L, hydrodynamics=mode)
        heel[mode] = math.degrees(sim.ship_pose[3])
    print(f"\nintegrated end pose q = {np.round(q, 3).tolist()} rad, wire {L:.2f} m: static heel "
          f"thesis {heel['thesis']:.2f} deg, cummins {heel['cummins']:.2f} deg (thesis §8.5: 8.5 deg)")
    assert abs(heel["cummins"]) < abs(heel["thesis"])     # the crane's height counted once


def test_sea_state_needs_cummins():
    sea = WaveField.realise(SeaState(spectrum="regular", hs=1.0, tp=8.0, heading=90.0))
    with pytest.raises(ValueError, match="cummins"):
        Simulation(load_params(), waves=sea)
    with pytest.raises(ValueError, match="hydrodynamics"):
        Simulation(load_params(), hydrodynamics="panel")


@pytest.mark.slow
def test_irregular_sea_response_spectra_follow_the_raos(setup):
    """A 30-minute JONSWAP record (Hs 1.5 m, Tp 9 s, 30° off the beam, 200 components): the
    variance of heave and roll in each frequency band holding ≥ 10 % of it equals
    Σ ½ a_j² |x(ω_j, β_j)|² of the components in the band (|RAO|² S(ω) dω, the frequency-domain
    twin as above) within 10 %; and Hs = 4√m0 of the record's elevation within 3 % of the
    spectrum's.  The bands are 0.2 rad/s wide (≥ 57 FFT bins of the record, against leakage)."""
    p, h, M, C, k = setup
    db = h.database
    sea = SeaState(spectrum="jonswap", hs=1.5, tp=9.0, heading=120.0, components=200, seed=3)
    field = WaveField.realise(sea, g=p.environment.gravity)
    sim = Simulation(p, joints=PARKED, wire_length=WIRE, hydrodynamics="cummins", hydro=h, waves=field)
    eta0 = sim.ship_pose
    skip, record = 100.0, 1800.0            # s: the fade-in and the transient, then 30 minutes
    dt = sim.control_period
    n_skip, n = int(round(skip / dt)), int(round(record / dt))
    eta = np.empty((n, 6))
    zeta = np.empty(n)
    t0 = time.perf_counter()
    for i in range(n_skip + n):
        e = sim.ship_pose - eta0
        sim.step(external=(-k[0] * e[0], -k[1] * e[1], 0.0, 0.0, 0.0, -k[5] * e[5]))
        if i >= n_skip:
            eta[i - n_skip] = sim.ship_pose
            zeta[i - n_skip] = field.elevation(eta0[0], eta0[1], sim.time)
    wall = time.perf_counter() - t0
    hs_record = 4.0 * np.std(zeta)
    print(f"\n{(skip + record) / 60:.0f} min simulated in {wall:.1f} s; Hs of the record {hs_record:.4f} m "
          f"({(hs_record / sea.hs - 1) * 100:+.2f} % of the spectrum's)")
    assert abs(hs_record / sea.hs - 1.0) <= 0.03
    # the components' response variances (frequency-domain twin)
    x = np.array([db.frequency_response(M, C, w, b, D=h.damping, memory=h.memory)
                  for w, b in zip(field.omega, field.direction)])
    comp_var = 0.5 * field.amplitude[:, None] ** 2 * np.abs(x) ** 2
    freq = np.fft.rfftfreq(n, dt) * 2 * math.pi
    edges = np.arange(0.2, 2.01, 0.2)
    failures = []
    for i, name in ((2, "heave"), (3, "roll")):
        y = eta[:, i] - eta[:, i].mean()
        spec = np.abs(np.fft.rfft(y)) ** 2 / n ** 2 * 2.0     # one-sided: Σ = variance
        total = comp_var[:, i].sum()
        for lo, hi in zip(edges[:-1], edges[1:]):
            want = comp_var[(field.omega >= lo) & (field.omega < hi), i].sum()
            if want < 0.1 * total:
                continue
            got = spec[(freq >= lo) & (freq < hi)].sum()
            print(f"  {name:5s} {lo:.1f}-{hi:.1f} rad/s: record {got:.4g}, |RAO|^2 S dw {want:.4g} "
                  f"({(got / want - 1) * 100:+.1f} %)")
            if abs(got / want - 1.0) > 0.10:
                failures.append(f"{name} {lo:.1f}-{hi:.1f} rad/s: {(got / want - 1) * 100:+.1f} %")
    assert not failures, failures


@pytest.mark.parametrize("damage", ["missing", "corrupt", "no key"])
def test_a_missing_or_corrupt_database_stops_a_sea_scenario_before_it_runs(tmp_path, monkeypatch, damage):
    """``loading_run`` / ``closed_loop`` load the scenario first: a cummins scenario reads its
    database then, so a bad file is one ScenarioError naming the scenario, the file and the key."""
    import revolt_model.hydro as hydro
    from loading_runs.scenario import ScenarioError, load_scenario
    bad = tmp_path / "revolt_hydro.npz"
    if damage == "corrupt":
        bad.write_bytes(hydro.DEFAULT_FILE.read_bytes()[:5000])
    elif damage == "no key":
        with np.load(hydro.DEFAULT_FILE) as z:
            np.savez(bad, **{k: z[k] for k in z.files if k != "excitation"})
    monkeypatch.setattr(hydro, "DEFAULT_FILE", bad)
    with pytest.raises(ScenarioError) as err:
        load_scenario("integrated_waves")
    text = str(err.value)
    print("\n" + text)
    assert "integrated_waves.yaml" in text and str(bad) in text
    assert {"missing": "not found", "corrupt": "not a readable", "no key": "'excitation'"}[damage] in text


def test_a_sea_with_thesis_hydrodynamics_is_refused_by_name(tmp_path):
    from loading_runs.scenario import ScenarioError, load_scenario
    f = tmp_path / "s.yaml"
    f.write_text((Path(__file__).resolve().parent.parent / "loading_runs/scenarios/integrated_waves.yaml")
                 .read_text() + "\nhydrodynamics: thesis\n")
    with pytest.raises(ScenarioError, match=r"s\.yaml: hydrodynamics: thesis with a sea_state"):
        load_scenario(str(f))
