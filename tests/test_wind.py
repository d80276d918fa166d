"""Wind and current (DESIGN §9): the NORSOK profile and gust record, Fossen's wind load on
the hull, the current in the damping and its quadratic drag, the spreader's quadratic air drag,
the scenario blocks and ``/environment/wind``.

Every figure is printed (``pytest -s``); each tolerance says why it is what it is.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from revolt_model import Simulation, load_params
from revolt_model import kernel as K
from revolt_model.wind import (GUST_COMPONENTS, GUST_F_HIGH, GUST_F_LOW, CurrentSpec, WindError, WindField,
                                        WindSpec, band_variance, gust_bins, mean_speed, norsok_spectrum,
                                        profile_coefficient)
from loading_runs.scenario import SCENARIO_DIR, ScenarioError, load_scenario

P = load_params()
WL, CL = P.wind_loads, P.current_loads
RHO_A = WL.air_density
RHO_W = P.environment.water_density
FREEBOARD = P.ship.depth - P.ship.draught            # m, 7.455
A_FW = P.ship.beam * FREEBOARD                       # m², 108.1
A_LW = WL.length_overall * FREEBOARD                 # m², 447.3
Z_W = -0.5 * FREEBOARD                               # m, body z of the windage centroid
A_FC = P.ship.beam * P.ship.draught                  # m², 73.2
A_LC = P.ship.length * P.ship.draught                # m², 286.7
Z_C = -FREEBOARD - 0.5 * P.ship.draught              # m, body z of the underwater centroid


# --- the NORSOK formulas ------------------------------------------------------------------------

def test_norsok_profile_and_spectrum_against_hand_values():
    """Hand values of NORSOK N-003's formulas (module docstring) at U0 = 10 m/s: C = 0.0573 √2.48
    = 0.09024; U(20 m) = 10 (1 + C ln 2) = 10.6255 m/s; S(0.01 Hz, 10 m): f̃ = 1.72,
    320 / (1 + 1.72^0.468)^(5/1.404) = 320 / 2.2889^3.5613 = 320 / 19.087 = 16.77 m²/s.  The hand figures are
    rounded to 4 digits: 1e-3 relative."""
    assert profile_coefficient(10.0) == pytest.approx(0.0573 * math.sqrt(2.48), rel=1e-12)
    assert float(mean_speed(20.0, 10.0)) == pytest.approx(10.6255, rel=1e-3)
    assert float(mean_speed(10.0, 8.0)) == 8.0
    s = float(norsok_spectrum(0.01, 10.0))
    hand = 320.0 / (1.0 + 1.72 ** 0.468) ** (5.0 / (3.0 * 0.468))
    print(f"\nS(0.01 Hz, U0 10 m/s) = {s:.4f} m²/s (hand {hand:.4f})")
    assert s == pytest.approx(hand, rel=1e-9)
    assert s == pytest.approx(16.77, rel=1e-3)


# --- the gust record ------------------------------------------------------------------------

SPEC = WindSpec(speed=8.0, direction=90.0, gusts="norsok", seed=2)


def _record(spec: WindSpec, seconds: float = 1800.0, dt: float = 0.1) -> np.ndarray:
    return WindField.realise(spec).speed(np.arange(0.0, seconds, dt))


def test_the_realised_variance_is_the_bands():
    """Σ a_j²/2 against ∫ S df over the band (an independent 200001-point quadrature): the bins'
    quadrature (65 points each) agrees to 1e-4, far below any statistical figure here."""
    field = WindField.realise(SPEC)
    band = band_variance(SPEC.speed)
    whole = band_variance(SPEC.speed, 1e-6, 50.0, 400001)
    print(f"\nU0 {SPEC.speed} m/s: band {GUST_F_LOW:.3g}-{GUST_F_HIGH} Hz σ = {math.sqrt(band):.4f} m/s "
          f"({band / whole:.1%} of the variance from 1e-6 to 50 Hz); realised σ = {math.sqrt(field.gust_variance):.4f}")
    assert field.n == GUST_COMPONENTS
    assert field.gust_variance == pytest.approx(band, rel=1e-4)
    edges = gust_bins()
    assert np.all((field.frequency > edges[:-1]) & (field.frequency < edges[1:]))


@pytest.mark.slow      # 30-minute records (~3-8 s)
def test_30_minute_records_match_the_spectrum():
    """A 30-minute record's mean and σ against U0 and √(∫S df) over the band.

    One record's σ scatters by ~±10 % from seed to seed: the spectrum's integral time scale
    S(0)/(4σ²) is ~100 s at 8 m/s, so 30 minutes hold only ~9 of them (a real property of the
    Frøya spectrum, not of the realisation).  So the 5 % test is on the mean over 20 seeds
    (its standard error is ~1.3 %: 5 % is ~4 of them), each record's mean within 5 % of U0
    (the record mean of the slow components scatters by ~1 %), and seed 2's own figures printed."""
    sigma = math.sqrt(band_variance(SPEC.speed))
    means, sigmas = [], []
    for seed in range(20):
        u = _record(WindSpec(speed=8.0, direction=90.0, gusts="norsok", seed=seed))
        means.append(u.mean())
        sigmas.append(u.std())
    means, sigmas = np.array(means), np.array(sigmas)
    print(f"\n30 min records, U0 = 8 m/s, spectrum σ = {sigma:.4f} m/s over the band")
    print(f"seed 2: mean {means[2]:.4f} m/s, σ {sigmas[2]:.4f} m/s ({sigmas[2] / sigma - 1:+.1%})")
    print(f"20 seeds: record means {means.min():.3f}-{means.max():.3f} m/s; σ {sigmas.min():.3f}-{sigmas.max():.3f} "
          f"m/s, mean σ {sigmas.mean():.4f} ({sigmas.mean() / sigma - 1:+.2%})")
    assert np.all(np.abs(means / SPEC.speed - 1.0) < 0.05)
    assert abs(sigmas.mean() / sigma - 1.0) < 0.05


def test_seeds_differ_and_a_seed_repeats_itself():
    a = _record(SPEC, 600.0)
    b = _record(SPEC, 600.0)
    c = _record(WindSpec(speed=8.0, direction=90.0, gusts="norsok", seed=3), 600.0)
    assert np.array_equal(a, b)
    print(f"\nseed 2 vs 3 over 10 min: rms difference {np.sqrt(np.mean((a - c) ** 2)):.3f} m/s")
    assert np.sqrt(np.mean((a - c) ** 2)) > 0.3 * a.std()     # independent records: ~√2 σ apart


@pytest.mark.slow      # an hour's record (~3-8 s)
def test_the_record_does_not_repeat_within_an_hour():
    """The record's time-average autocorrelation R(τ) = Σ (a_j²/2) cos(2π f_j τ) / Σ a_j²/2 (exact
    for the harmonic sum) stays far from 1 (a repeat) for lags 300 s – 1 h: ≤ 0.25, and within
    0.2 of the spectrum's own ρ(τ) (the discretisation's error with 200 components, ~0.12 here).
    The same spectrum on an equally spaced grid of Δf = 1/600 Hz repeats after 600 s (R = 1):
    the test can fail."""
    field = WindField.realise(SPEC)
    tau = np.arange(300.0, 3600.0, 1.0)
    w = field.amplitude ** 2 / 2.0
    R = np.cos(np.outer(tau, 2.0 * math.pi * field.frequency)) @ w / w.sum()
    f = np.geomspace(GUST_F_LOW, GUST_F_HIGH, 200001)
    s = norsok_spectrum(f, SPEC.speed)
    df = np.diff(f)
    sm = 0.5 * (s[1:] + s[:-1]) * df
    fm = 0.5 * (f[1:] + f[:-1])
    rho = np.cos(np.outer(tau[::25], 2.0 * math.pi * fm)) @ sm / sm.sum()
    print(f"\nlags 300-3600 s: max R = {R.max():.3f}, max |R - ρ| = {np.abs(R[::25] - rho).max():.3f}, "
          f"max ρ = {rho.max():.3f}")
    assert R.max() < 0.25
    assert np.abs(R[::25] - rho).max() < 0.2
    grid = np.arange(1, 301) / 600.0
    Rg = np.cos(2.0 * math.pi * grid * 600.0) @ norsok_spectrum(grid, 8.0) / norsok_spectrum(grid, 8.0).sum()
    assert Rg == pytest.approx(1.0)


def test_steady_wind_and_its_direction():
    field = WindField.realise(WindSpec(speed=8.0, direction=30.0))
    vx, vy = field.velocity(123.0)
    assert field.n == 0
    assert (vx, vy) == pytest.approx((8.0 * math.cos(math.radians(30.0)), 8.0 * math.sin(math.radians(30.0))), rel=1e-15)


# --- the hull's wind load --------------------------------------------------------------------

def _held(wind=None, current=None, **kw) -> Simulation:
    """A ship held still (fixed_ship) at the design pose, heading ψ = 0 (body x = world x)."""
    return Simulation(P, fixed_ship=True, wind=None if wind is None else WindField.realise(wind), current=current, **kw)


V = 12.0        # m/s, the test wind


@pytest.mark.parametrize("case", ["head", "beam", "bow45"])
def test_mean_wind_load_on_a_ship_held_still(case):
    """½ ρ_a V² C A of model.yaml's coefficients and the windage of the ship's dimensions, head
    (wind towards −x), beam (towards +y) and from 45° off the port bow (towards 225°); the roll and
    pitch moments of the forces at the windage centroid (body z = −3.73 m), the yaw moment
    c_n sin 2γ.  1 %: the kernel's arithmetic is the same formula, so it
    agrees to round-off; the tolerance would take a wrong area, coefficient or density."""
    c_x, c_y, c_n = WL.coefficients
    q = 0.5 * RHO_A * V ** 2
    direction = {"head": 180.0, "beam": 90.0, "bow45": 225.0}[case]
    sim = _held(WindSpec(speed=V, direction=direction))
    load = sim.environment_load
    g = {"head": 0.0, "beam": -math.pi / 2, "bow45": math.pi / 4}[case]    # relative flow from the bow, + to port
    X = -c_x * math.cos(g) * q * A_FW
    Y = -c_y * math.sin(g) * q * A_LW
    N = -c_n * math.sin(2 * g) * q * A_LW * WL.length_overall
    want = np.array([X, Y, 0.0, -Z_W * Y, Z_W * X, N])
    print(f"\n{case}: wind load {np.array2string(load, precision=1)} (hand {np.array2string(want, precision=1)}) N, N m")
    scale = np.array([abs(X), abs(Y), 1.0, abs(Z_W * Y), abs(Z_W * X), abs(N)])
    for k in range(6):
        if scale[k] > 1.0:
            assert load[k] == pytest.approx(want[k], rel=0.01), k
        else:
            assert abs(load[k]) < 1e-9 * q * A_LW, k
    if case == "head":
        assert X < 0          # pushed aft: where the wind blows
    if case == "beam":
        assert Y > 0 and load[3] > 0     # pushed to port; the force below the deck heels it starboard side down
    if case == "bow45":
        assert N < 0          # the bow turns downwind (to starboard), broadside on


def test_the_kernel_applies_the_wind_load_to_a_free_ship():
    """A free ship at rest: the momentum rate with wind minus without is the wind's wrench
    (body frame), to round-off (1e-9 of the load), and the spreader's rows see its air drag."""
    wind = WindField.realise(WindSpec(speed=V, direction=135.0))
    sim = Simulation(P, wind=wind)
    x = sim.state
    u = np.zeros(K.NU)
    u[K.U_WIND:K.U_WIND + 2] = wind.velocity(0.0)
    d_wind = K.derivative(x, u, sim._P)
    d_still = K.derivative(x, np.zeros(K.NU), sim._P)
    load = K.environment_wrench(x[K.X_ETA:K.X_ETA + 6], np.zeros(6), u, sim._P)
    dp = d_wind[K.X_P:K.X_P + 6] - d_still[K.X_P:K.X_P + 6]
    print(f"\nfree ship at rest, wind 12 m/s towards 135°: dp/dt difference {np.array2string(dp, precision=1)}")
    assert np.abs(dp - load).max() < 1e-9 * np.abs(load).max()
    drag = K.spreader_air_drag(x[K.X_RS:K.X_RS + 3], x[K.X_VS:K.X_VS + 3], u, sim._P)
    ms = P.spreader.mass
    dv = d_wind[K.X_VS:K.X_VS + 3] - d_still[K.X_VS:K.X_VS + 3]
    assert np.abs(dv - drag / ms).max() < 1e-12
    assert np.abs(drag[0:2]).min() > 0.0


# --- the spreader's air drag ------------------------------------------------------------------

def test_spreader_quadratic_drag_against_a_hand_computation():
    """½ ρ_a C_d A |v_r| v_r per axis with the box's projected areas and the wind at its height.
    Spreader at z = 25 m moving (0.5, −0.3, 0.2) m/s, wind at 10 m (3, 4) m/s: the profile
    factor 1 + C ln 2.5 (C of U0 = 5 m/s); hand arithmetic to 1e-12 relative (the same formula)."""
    spec = WindSpec(speed=5.0, direction=math.degrees(math.atan2(4.0, 3.0)))
    sim = _held(spec)
    rs = np.array([1.0, 2.0, 25.0])
    vs = np.array([0.5, -0.3, 0.2])
    u = np.zeros(K.NU)
    u[K.U_WIND:K.U_WIND + 2] = (3.0, 4.0)
    got = K.spreader_air_drag(rs, vs, u, sim._P)
    f = 1.0 + 0.0573 * math.sqrt(1.0 + 0.148 * 5.0) * math.log(2.5)
    sp = P.spreader
    areas = (sp.width * sp.height, sp.length * sp.height, sp.length * sp.width)
    vr = (3.0 * f - 0.5, 4.0 * f + 0.3, -0.2)
    want = [0.5 * RHO_A * WL.spreader_drag_coefficients[k] * areas[k] * abs(vr[k]) * vr[k] for k in range(3)]
    print(f"\nspreader drag {np.array2string(got, precision=4)} N (hand {np.array2string(np.array(want), precision=4)})")
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert want[2] < 0       # moving up through still air: pushed down


def test_without_wind_the_spreader_keeps_the_linear_drag():
    """No wind: the wind's kernel entries are all 0 and the spreader rows keep the linear
    R-element −P_DRAG v (here 5 N s/m, L.2's value) to round-off."""
    p = P.replace(spreader__drag_coefficient=5.0)
    calm = Simulation(p)
    P_calm = calm._P
    assert P_calm[K.P_WIND_ON] == 0.0 and not P_calm[K.P_WIND_ON:K.P_ACUR + 3].any()
    x = calm.state
    x[K.X_VS:K.X_VS + 3] = (0.4, -0.2, 0.1)
    d = K.derivative(x, np.zeros(K.NU), P_calm)
    P_nodrag = P_calm.copy()
    P_nodrag[K.P_DRAG] = 0.0
    d0 = K.derivative(x, np.zeros(K.NU), P_nodrag)
    np.testing.assert_allclose((d - d0)[K.X_VS:K.X_VS + 3] * p.spreader.mass, -5.0 * np.array([0.4, -0.2, 0.1]), rtol=1e-9)


# --- the current ------------------------------------------------------------------------------

@pytest.mark.parametrize("direction", [90.0, 180.0])
def test_current_load_on_a_ship_held_still(direction):
    """The quadratic current drag ½ ρ_w V² C A on the underwater areas at their centroid (body
    z −9.98 m), beam (towards +y) and head (towards −x) at 0.5 m/s; 1 % as the wind's."""
    Vc = 0.5
    c_x, c_y, _ = CL.coefficients
    q = 0.5 * RHO_W * Vc ** 2
    sim = _held(current=CurrentSpec(speed=Vc, direction=direction))
    load = sim.environment_load
    X = -c_x * q * A_FC if direction == 180.0 else 0.0
    Y = c_y * q * A_LC if direction == 90.0 else 0.0
    want = np.array([X, Y, 0.0, -Z_C * Y, Z_C * X, 0.0])
    print(f"\ncurrent 0.5 m/s towards {direction:g}°: {np.array2string(load, precision=1)} (hand "
          f"{np.array2string(want, precision=1)}) N, N m")
    for k in range(6):
        if abs(want[k]) > 1.0:
            assert load[k] == pytest.approx(want[k], rel=0.01), k
        else:
            assert abs(load[k]) < 1e-9 * q * A_LC, k


@pytest.mark.parametrize("hydrodynamics", ["thesis", "cummins"])
def test_the_current_enters_the_damping_through_the_relative_velocity(hydrodynamics):
    """A free ship at rest (ν = 0) in a current: its momentum rate gains the quadratic drag,
    D ν_c (−D (ν − ν_c) with ν = 0) and, with Table 4's body-frame added mass, the relative
    flow's Munk moment (A ν_c)_v × v_c (the Kirchhoff term p_A × v_r of p_A = A ν_r; the
    seakeeping frame of cummins has none); to round-off (1e-9 of the largest)."""
    cur = CurrentSpec(speed=0.3, direction=60.0)
    sim = Simulation(P, current=cur, hydrodynamics=hydrodynamics, ship_twist=np.zeros(6))
    calm = Simulation(P, hydrodynamics=hydrodynamics)
    u = np.zeros(K.NU)
    np.testing.assert_allclose(sim.ship_twist, 0.0, atol=1e-12)     # the state's p holds −A ν_c: at rest
    dp = K.derivative(sim.state, u, sim._P)[K.X_P:K.X_P + 6] - K.derivative(calm.state, u, calm._P)[K.X_P:K.X_P + 6]
    R = sim.ship_rotation
    nu_c = np.zeros(6)
    nu_c[0:3] = R.T @ np.array([*cur.velocity, 0.0])
    D = sim._P[K.P_D:K.P_D + 36].reshape(6, 6)
    want = K.environment_wrench(sim.ship_pose, np.zeros(6), u, sim._P) + D @ nu_c
    if hydrodynamics == "thesis":
        want[3:6] += np.cross(P.ship.added_mass[0:3, 0:3] @ nu_c[0:3], nu_c[0:3])
    print(f"\n{hydrodynamics}: dp/dt in the current {np.array2string(dp, precision=1)}")
    assert np.abs(dp - want).max() < 1e-9 * np.abs(want).max()


@pytest.mark.parametrize("direction", [90.0, 45.0])
@pytest.mark.parametrize("hydrodynamics, seconds, tol", [
    ("thesis", 300.0, 1e-3), pytest.param("cummins", 600.0, 0.01, marks=pytest.mark.slow)])   # 600 s of cummins: ~2 s each
@pytest.mark.slow      # 300 s free-ship runs (~3-8 s each)
def test_a_free_ship_drifts_with_the_current(hydrodynamics, seconds, tol, direction):
    """A free ship in a uniform current (no waves, no wind), started at rest (``ship_twist`` 0;
    by default it starts drifting with the water), takes up the current's velocity, beam (towards
    +y) and oblique (towards 45°).
    thesis: Table 4's D22 gives a sway decay time (m + A22)/D22 = 0.34 s, but the start jolts the
    roll (period 43 s, damping ratio 0.44): after 300 s its velocity is the current's to 0.1 %
    (1e-3 of 0.3 m/s).  And it does not yaw (< 0.5°): the added mass's momentum is A (ν − ν_c),
    so a ship drifting with the water feels no Munk moment (with A ν it turned 20° in 300 s in the
    oblique current).  cummins: the viscous decay time is 100 s (model.yaml
    hydrodynamics.sway_decay_time) plus the quadratic drag; after 600 s, 6 decay times,
    e⁻⁶ = 0.25 % is left: 1 %.  (Its yaw, printed, comes from the database's sway–yaw added mass
    A26 = 3.4e6 kg m while the ship accelerates; there is no yaw restoring.)"""
    Vc = 0.3
    cur = CurrentSpec(speed=Vc, direction=direction)
    sim = Simulation(P, current=cur, hydrodynamics=hydrodynamics, ship_twist=np.zeros(6))
    for _ in range(int(round(seconds / sim.control_period))):
        sim.step()
    v_world = sim.ship_rotation @ sim.ship_twist[0:3]
    yaw = math.degrees(sim.ship_pose[5])
    print(f"\n{hydrodynamics}: after {seconds:g} s the ship moves at {np.array2string(v_world, precision=5)} m/s "
          f"(current {np.array2string(np.array(cur.velocity), precision=5)}); yaw {yaw:.3f} deg")
    assert np.abs(v_world[0:2] - cur.velocity).max() < tol * Vc
    if hydrodynamics == "thesis":
        assert abs(yaw) < 0.5


# --- the scenario blocks and the topic ----------------------------------------------------------

def _scenario_file(tmp_path: Path, **blocks) -> Path:
    d = yaml.safe_load((SCENARIO_DIR / "sway_y.yaml").read_text())
    d.update(blocks)
    path = tmp_path / "windy.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


@pytest.mark.parametrize("blocks, key", [
    ({"wind": {"speed": -1.0}}, "wind.speed: must be >= 0 m/s"),
    ({"wind": {"speed": "fast"}}, "wind.speed: must be a number"),
    ({"wind": {"speed": 5.0, "gusts": "davenport"}}, "wind.gusts: must be one of none, norsok"),
    ({"wind": {"speed": 5.0, "seed": -2}}, "wind.seed: must be >= 0"),
    ({"wind": {"speed": 5.0, "seed": 1.5}}, "wind.seed: must be an integer"),
    ({"wind": {"speed": 5.0, "direction": [1, 2]}}, "wind.direction: must be a number"),
    ({"wind": {"speed": 5.0, "gust": "norsok"}}, "wind.gust: unknown key"),
    ({"wind": 7.0}, "wind: must be a mapping"),
    ({"current": {"speed": -0.1}}, "current.speed: must be >= 0 m/s"),
    ({"current": {"speed": 0.2, "direction": "north"}}, "current.direction: must be a number"),
    ({"current": {"speed": 0.2, "seed": 1}}, "current.seed: unknown key"),
])
def test_bad_wind_or_current_blocks_name_the_key_and_the_file(tmp_path, blocks, key):
    path = _scenario_file(tmp_path, **blocks)
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(path))
    msg = str(err.value)
    block = next(iter(blocks))
    print(f"\n{msg}")
    assert str(path) in msg and block in msg and key in msg


def test_the_scenario_blocks_reach_the_simulation(tmp_path):
    from msgs_py import topics as T
    from msgs_py.codecs import decode_point_stamped
    from loading_runs.closed_loop import ClosedLoop

    path = _scenario_file(tmp_path, wind={"speed": 8.0, "direction": 90.0, "gusts": "norsok", "seed": 2},
                          current={"speed": 0.3, "direction": 45.0}, duration=1.0)
    sc = load_scenario(str(path))
    assert sc.wind == WindSpec(8.0, 90.0, "norsok", 2) and sc.current == CurrentSpec(0.3, 45.0)
    assert load_scenario(str(_scenario_file(tmp_path, wind={"speed": 0.0}))).wind is None
    assert load_scenario("sway_y").wind is None and load_scenario("sway_y").current is None
    seen = []
    loop = ClosedLoop(sc, record=lambda spec, data: seen.append((spec, data)))
    assert loop.sim.wind is not None and loop.sim.current == sc.current
    assert T.WIND in loop.sim_tick.publishes
    for _ in range(5):
        loop.step()
    winds = [decode_point_stamped(d) for s, d in seen if s is T.WIND]
    assert len(winds) == 5
    field = WindField.realise(sc.wind)
    for w in winds:
        assert w.xyz == pytest.approx((*field.velocity(w.t), 0.0), abs=1e-12)
    np.testing.assert_allclose(loop.sim.wind_velocity, field.velocity(4 * loop.sim.control_period), rtol=1e-15)


def test_a_calm_run_does_not_publish_the_wind():
    from msgs_py import topics as T
    from revolt_sim_node.sim_tick import SimTick

    tick = SimTick(Simulation(P), load_scenario("sway_y"))
    assert T.WIND not in tick.publishes
    assert T.WIND not in {s for s, _ in tick.state_messages()}


def test_spec_objects_check_themselves():
    with pytest.raises(WindError, match="'speed'"):
        WindSpec(speed=-3.0)
    with pytest.raises(WindError, match="'gusts'"):
        WindSpec(speed=3.0, gusts="kaimal")
    with pytest.raises(WindError, match="'speed'"):
        CurrentSpec(speed=float("nan"))


@pytest.mark.slow
@pytest.mark.graph
def test_the_graph_runs_the_wind_and_records_what_the_headless_loop_does(tmp_path):
    """``loading_run --in-process`` of a scenario with wind and a current: the simulator node
    builds its Simulation from the blocks as the headless loop does; its bag has the headless
    bag's messages, byte for byte, ``/environment/wind`` among them."""
    import subprocess
    import sys

    from bags.compare import compare_bags, topic_messages
    from msgs_py import topics as T
    from msgs_py.codecs import decode_point_stamped
    from loading_runs import closed_loop

    path = _scenario_file(tmp_path, wind={"speed": 10.0, "direction": 45.0, "gusts": "norsok", "seed": 4},
                          current={"speed": 0.3, "direction": 90.0})
    graph = tmp_path / "graph.mcap"
    r = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(tmp_path), "--scenario", str(path),
                        "--in-process", "--quiet", "--duration", "2", "--bag", str(graph)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 1), r.stdout + r.stderr            # 1: no touchdown in 2 s
    headless = tmp_path / "headless.mcap"
    closed_loop.main(["--scenario", str(path), "--duration", "2", "--bag", str(headless)])
    diffs = compare_bags(graph, headless)
    assert T.WIND.name in {d.topic for d in diffs}
    different = [d.line() for d in diffs if not d.same_data]
    assert not different, "\n".join(different)
    first = decode_point_stamped(topic_messages(graph)[T.WIND.name][0][1])
    field = WindField.realise(WindSpec(10.0, 45.0, "norsok", 4))
    assert first.xyz == pytest.approx((*field.velocity(0.0), 0.0), abs=1e-12) and first.xyz[0] != 0.0


def test_by_default_a_free_ship_starts_drifting_with_the_water():
    """No ``ship_twist``: the ship starts at ν = ν_c, and stays there (no load in a current alone:
    the linear and quadratic drag see ν − ν_c = 0); 1e-9 m/s after 10 s is round-off."""
    cur = CurrentSpec(speed=0.3, direction=60.0)
    sim = Simulation(P, current=cur)
    v0 = sim.ship_rotation @ sim.ship_twist[0:3]
    for _ in range(500):
        sim.step()
    v = sim.ship_rotation @ sim.ship_twist[0:3]
    print(f"\nstart {np.array2string(v0, precision=6)}, after 10 s {np.array2string(v, precision=6)} m/s")
    assert np.abs(v0[0:2] - cur.velocity).max() < 1e-12
    assert np.abs(v[0:2] - cur.velocity).max() < 1e-9


@pytest.mark.slow      # 300 s moored in cummins, twice: ~8 s
@pytest.mark.parametrize("direction", [90.0, 270.0])
def test_a_moored_ship_in_wind_and_current_starts_at_rest_and_stays_on_its_lines(direction):
    """``mooring: quay`` with an 8 m/s NORSOK wind and a 0.3 m/s current, both towards the quay
    (+y, 90°) or off it (270°), cummins, no waves: the ship starts at rest on its lines (not
    drifting with the water), and over 300 s the lines hold it: every tension finite, ≥ 0 and
    below the lines' MBL (98.1 kN; the peak is 59 kN off the quay), the sway excursion within 2 m (1.16 m off
    the quay, where only the lines' stretch holds it), the fenders' compression within their
    rated 0.4 m (towards the quay), and the ship nearly still at the end (|v| < 1 cm/s)."""
    from revolt_model.simulation import Simulation as Sim

    sim = Sim(P, hydrodynamics="cummins", mooring="quay", current=CurrentSpec(0.3, direction),
              wind=WindField.realise(WindSpec(8.0, direction, "norsok", 2)))
    assert np.abs(sim.ship_twist).max() < 1e-12
    y0 = sim.ship_pose[1]
    ys, tmax, cmax = [], 0.0, -np.inf
    for _ in range(int(round(300.0 / sim.control_period))):
        sim.step()
        ys.append(sim.ship_pose[1] - y0)
        st = sim.mooring_state
        assert np.all(np.isfinite(st.tensions)) and np.all(st.tensions >= 0.0)
        tmax = max(tmax, float(st.tensions.max()))
        cmax = max(cmax, float(st.fender_compression.max()))
    ys = np.array(ys)
    print(f"\ntowards {direction:g}°: sway excursion {ys.min():+.3f} … {ys.max():+.3f} m, peak tension {tmax / 1e3:.1f} kN, "
          f"peak fender compression {cmax:.3f} m, final sway velocity {sim.ship_twist[1]:+.5f} m/s")
    assert np.abs(ys).max() < 2.0
    assert tmax < P.mooring.line_mbl
    assert cmax < P.mooring.fender_rated_deflection
    assert abs(sim.ship_twist[1]) < 0.01
