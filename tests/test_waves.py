"""The sea state (DESIGN §9): spectra, the seeded realisation, the elevation, the
first-order force phasors and the ``sea_state`` block's validation
(:mod:`revolt_model.waves`)."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from revolt_model.waves import (BAND_HIGH_TAIL, BAND_LOW_TAIL, SeaState, SeaStateError, WaveField,
                                         force_phasors, frequency_band, jonswap, phasor_sum, pierson_moskowitz,
                                         relative_direction, spectral_moment, wave_number)

G = 9.81
DT = 0.02                   # s, the control period: /environment/wave_elevation is sampled at it
RECORD = 1800.0             # s, the 30-minute record of a short-term sea state
JONSWAP_1M = SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=90.0, seed=1)    # integrated_waves


def _brute_m0(ss: SeaState) -> float:
    """m0 by the trapezoidal rule on 4·10⁶ points over 0.001–80 rad/s (independent of the
    module's split integration)."""
    w = np.linspace(1e-3, 80.0, 4_000_001)
    return float(np.trapezoid(ss.density(w), w))


# --- spectra ----------------------------------------------------------------------------

@pytest.mark.parametrize("hs, tp", [(1.0, 7.0), (2.5, 10.0), (0.5, 4.0), (4.0, 14.0)])
def test_pierson_moskowitz_m0_is_hs_squared_over_16(hs, tp):
    """PM's m0 is Hs²/16 exactly (closed form); the module's integral to 1e-9: its trapezoidal
    part has 700 points per JONSWAP σ, error ~1e-8 relative."""
    ss = SeaState(spectrum="pm", hs=hs, tp=tp)
    np.testing.assert_allclose(spectral_moment(ss), hs * hs / 16.0, rtol=1e-9)
    np.testing.assert_allclose(_brute_m0(ss), hs * hs / 16.0, rtol=1e-6)   # brute grid: ω⁻⁵ tail cut at 80 rad/s


@pytest.mark.parametrize("gamma, ratio, tol", [
    # A_γ = 1 - 0.287 ln γ is DNV's approximation of the normalisation: its own error, not ours, sets
    # these; the tolerance is the next digit of the computed ratio
    (1.0, 1.0, 1e-9), (2.0, 0.99783, 2e-5), (3.3, 1.00242, 2e-5), (5.0, 1.00000, 2e-5), (7.0, 0.98247, 2e-5)])
def test_jonswap_m0_with_dnv_normalisation(gamma, ratio, tol):
    """JONSWAP m0 16/Hs² = the DNV normalisation's ratio (0.24 % high at γ = 3.3, 1.8 % low at
    γ = 7); the module's integral agrees with an independent brute-force integral to 1e-7."""
    ss = SeaState(spectrum="jonswap", hs=2.0, tp=8.0, gamma=gamma)
    m0 = spectral_moment(ss)
    np.testing.assert_allclose(m0 * 16.0 / 4.0, ratio, atol=tol)
    np.testing.assert_allclose(m0, _brute_m0(ss), rtol=1e-7)


def test_jonswap_with_gamma_one_is_pierson_moskowitz_and_peaks_at_tp():
    w = np.linspace(0.2, 4.0, 20001)
    np.testing.assert_allclose(jonswap(w, 1.5, 9.0, 1.0), pierson_moskowitz(w, 1.5, 9.0), rtol=1e-15)
    for gamma in (1.0, 3.3, 7.0):
        s = jonswap(w, 1.5, 9.0, gamma)
        assert abs(w[np.argmax(s)] - 2 * math.pi / 9.0) <= w[1] - w[0]   # the grid step
    assert pierson_moskowitz(np.array([-1.0, 0.0]), 1.0, 7.0).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("spectrum, gamma", [("pm", 1.0), ("jonswap", 3.3), ("jonswap", 7.0)])
def test_the_band_holds_99_5_percent_of_m0(spectrum, gamma):
    ss = SeaState(spectrum=spectrum, hs=1.0, tp=7.0, gamma=gamma)
    lo, hi = frequency_band(ss)
    w = np.linspace(lo, hi, 400001)
    inside = np.trapezoid(ss.density(w), w) / spectral_moment(ss)
    np.testing.assert_allclose(inside, 1.0 - BAND_LOW_TAIL - BAND_HIGH_TAIL, atol=1e-6)   # the quantiles' interpolation
    if spectrum == "pm":      # closed form of the PM cumulative, exp(-5/4 (ω_p/ω)⁴)
        wp = ss.omega_peak
        np.testing.assert_allclose([lo / wp, hi / wp], [(1.25 / -math.log(BAND_LOW_TAIL)) ** 0.25,
                                                        (1.25 / -math.log(1 - BAND_HIGH_TAIL)) ** 0.25], rtol=1e-6)


# --- the realisation --------------------------------------------------------------------

def _hs_of_record(field: WaveField, x: float = 0.0, y: float = 0.0, duration: float = RECORD) -> float:
    z = field.elevation(x, y, np.arange(0.0, duration, DT))
    return 4.0 * float(np.std(z))


@pytest.mark.slow
def test_realised_hs_of_a_30_minute_record_is_within_3_percent():
    """Hs = 4√m0 of a 30-min record at 20 ms at a point within 3 % of the spectrum's.

    Why 3 % is reachable with 200 components: the amplitudes are deterministic (no Rayleigh
    scatter), so a record's variance differs from Σ a_j²/2 only by the cross terms
    a_i a_j cos((ω_i − ω_j) t + ...) that 30 minutes do not average out.  With 200 components
    the frequencies are Δω ≈ 0.014 rad/s apart, 4x the record's resolution 2π/1800 s, so the
    seed-to-seed scatter of the 30-min Hs is ~1.4 % (1σ, 40 seeds: worst 4.3 %, seed 34); a
    Gaussian sea (random amplitudes, Δω → 0) would scatter 3.8 % (1σ = ½ √(2π ∫S² dω / T) / m0).
    So 3 % is ~2σ: about one seed in 30 exceeds it.  Asserted: the run's seed (1, the
    ``integrated_waves`` scenario) and seeds 0–9 each within 3 %, their RMS below 1.5 %, and
    the band's 0.5 % of m0 left out (Hs −0.25 %) inside it."""
    hs_spec = 4.0 * math.sqrt(spectral_moment(JONSWAP_1M))
    errors = {}
    for seed in range(10):
        f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=seed))
        errors[seed] = _hs_of_record(f, 3.0, -7.0) / hs_spec - 1.0
    print("30-min Hs error by seed (%):", {k: round(100 * v, 2) for k, v in errors.items()})
    assert max(abs(e) for e in errors.values()) < 0.03
    assert math.sqrt(np.mean(np.square(list(errors.values())))) < 0.015
    # the realisations' own m0 (the long-record limit Σ a_j²/2) is, on average, the band's share of
    # the spectrum's (no bias: one uniform ω per bin is a stratified Monte-Carlo quadrature); seed to
    # seed it scatters 0.47 % (1σ; 0.23 % of Hs), part of the record's scatter above
    r = np.array([WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=s)).m0
                  for s in range(200)]) / spectral_moment(JONSWAP_1M)
    assert abs(r.mean() - (1 - BAND_LOW_TAIL - BAND_HIGH_TAIL)) < 4 * r.std() / math.sqrt(r.size)
    assert r.std() < 0.006


@pytest.mark.slow      # three long records and their spectra (~5-12 s)
def test_tp_of_the_realised_record():
    """The peak of the record's Welch spectrum (8192-sample segments, 20 averaged: Δω =
    0.038 rad/s) is within 2 bins of ω_p = 2π/7: the JONSWAP peak is σ ω_p ≈ 0.06 rad/s wide
    (1.6 bins) and a 20-segment estimate scatters ±25 %, which moves the arg-max by a bin."""
    from scipy.signal import welch      # here, not at import: scipy.signal alone is ~1 s of every collection
    wp = 2 * math.pi / 7.0
    for seed in (1, 2, 3):
        f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=seed))
        z = f.elevation(0.0, 0.0, np.arange(0.0, RECORD, DT))
        fr, p = welch(z, fs=1.0 / DT, nperseg=8192)
        w = 2 * math.pi * fr
        assert abs(w[np.argmax(p)] - wp) <= 2 * (w[1] - w[0]), (seed, 2 * math.pi / w[np.argmax(p)])
    # the mean period T_m01 = 2π m0/m1 of the realisation is that of the spectrum over the band within
    # 0.4 % (seed-to-seed scatter 0.09 %, 1σ: 4σ); the band's cut high tail (0.4 % of m0 but ω⁻⁴ in m1)
    # makes it 1.2 % longer than the whole spectrum's
    f = WaveField.realise(JONSWAP_1M)
    lo, hi = frequency_band(JONSWAP_1M)
    w = np.linspace(lo, hi, 200001)
    s = JONSWAP_1M.density(w)
    band_m1_m0 = np.trapezoid(w * s, w) / np.trapezoid(s, w)
    np.testing.assert_allclose(np.sum(f.amplitude ** 2 * f.omega) / np.sum(f.amplitude ** 2), band_m1_m0, rtol=4e-3)
    full = spectral_moment(JONSWAP_1M, 1) / spectral_moment(JONSWAP_1M, 0)
    assert 0.005 < full / band_m1_m0 - 1 < 0.02


@pytest.mark.slow      # two 10-minute records of the sea (~2-5 s)
def test_the_frequencies_are_randomised_within_their_bins_so_the_record_does_not_repeat():
    f = WaveField.realise(JONSWAP_1M)
    lo, hi = frequency_band(JONSWAP_1M)
    edges = np.linspace(lo, hi, f.n + 1)
    assert np.all((f.omega >= edges[:-1]) & (f.omega < edges[1:]))          # one per bin
    u = (f.omega - edges[:-1]) / f.d_omega                                   # where in its bin
    assert 0.35 < u.mean() < 0.65 and u.std() > 0.2                          # uniform(0,1): 0.5 ± 0.02, std 0.29
    # equally spaced frequencies would repeat after 2π/Δω; these do not: correlation of the record
    # with itself shifted by that period (~450 s) is that of two unrelated records
    period = 2 * math.pi / f.d_omega
    t = np.arange(0.0, 600.0, DT)
    a, b = f.elevation(0.0, 0.0, t), f.elevation(0.0, 0.0, t + period)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.3
    # what the randomisation avoids: frequencies on a grid jΔω give a record that repeats after 2π/Δω
    regular_grid = WaveField(JONSWAP_1M, f.d_omega * np.round(f.omega / f.d_omega), f.k, f.direction,
                             f.amplitude, f.phase)
    np.testing.assert_allclose(regular_grid.elevation(0.0, 0.0, t + period), regular_grid.elevation(0.0, 0.0, t),
                               atol=1e-9)   # round-off of ω t at t ~ 10³ s


def test_same_seed_gives_identical_arrays_another_seed_differs():
    a, b = WaveField.realise(JONSWAP_1M), WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=1))
    other = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=2))
    for name in ("omega", "k", "direction", "amplitude", "phase"):
        x, y, z = getattr(a, name), getattr(b, name), getattr(other, name)
        np.testing.assert_array_equal(x, y)
        assert x.dtype == np.float64 and x.flags.c_contiguous and x.shape == (200,)
        if name not in ("direction",):      # long-crested: every direction is the heading
            assert not np.array_equal(x, z), name


def test_phases_do_not_change_when_spreading_is_turned_on():
    """One SeedSequence, children in a fixed order (phases, frequencies, directions): the
    spreading draws only directions."""
    a = WaveField.realise(JONSWAP_1M)
    b = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, seed=1, spreading=4.0))
    np.testing.assert_array_equal(a.phase, b.phase)
    np.testing.assert_array_equal(a.omega, b.omega)
    assert not np.array_equal(a.direction, b.direction)


def test_regular_wave_amplitude_and_period_are_exact():
    ss = SeaState(spectrum="regular", hs=2.0, tp=8.0, heading=30.0)
    f = WaveField.realise(ss)
    assert f.n == 1 and f.amplitude[0] == 1.0 and f.omega[0] == 2 * math.pi / 8.0 and f.hs == 2.0
    t = np.arange(0.0, 80.0, 0.01)
    z = f.elevation(0.0, 0.0, t)
    np.testing.assert_allclose(z, np.cos(2 * math.pi * t / 8.0), atol=1e-12)   # a cos(ωt), φ = 0
    np.testing.assert_allclose(f.elevation(0.0, 0.0, t + 8.0), z, atol=1e-12)  # period T exactly
    # the crest travels towards 30°: deep-water wavelength g T²/(2π) along the heading
    lam = G * 64.0 / (2 * math.pi)
    d = np.array([math.cos(math.radians(30.0)), math.sin(math.radians(30.0))])
    np.testing.assert_allclose(f.elevation(*(0.25 * lam * d), 2.0), 1.0, atol=1e-12)   # crest at x = c t: c = λ/T
    np.testing.assert_allclose(f.elevation(*(lam * d), t), z, atol=1e-9)


@pytest.mark.parametrize("depth", [5.0, 20.0, 200.0])
def test_finite_depth_wave_numbers_solve_the_dispersion_relation(depth):
    w = np.linspace(0.1, 3.0, 50)
    k = wave_number(w, depth)
    np.testing.assert_allclose(G * k * np.tanh(k * depth), w * w, rtol=1e-12)
    assert np.all(k >= w * w / G * (1 - 1e-12))            # shallower water, shorter waves (deep: equal)
    f = WaveField.realise(SeaState(spectrum="pm", hs=1.0, tp=7.0, depth=depth))
    np.testing.assert_allclose(G * f.k * np.tanh(f.k * depth), f.omega ** 2, rtol=1e-12)
    np.testing.assert_array_equal(WaveField.realise(SeaState(spectrum="pm", hs=1.0, tp=7.0)).k,
                                  f.omega ** 2 / G)        # deep water by default


@pytest.mark.parametrize("s", [1.0, 4.0, 15.0, 75.0])
def test_cos_2s_spreading_mean_direction_and_spread(s):
    """Directions drawn from cos^{2s}((θ − β̄)/2): circular mean β̄, mean resultant length
    E cos(θ − β̄) = s/(s+1) (spread σ = √(2/(s+1))), E cos 2(θ − β̄) = s(s−1)/((s+1)(s+2)).
    20000 components; tolerance 4 standard errors of each sample mean."""
    n, heading = 20000, 120.0
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=heading, spreading=s,
                                   components=n, seed=5))
    d = f.direction - math.radians(heading)
    c1, c2 = np.cos(d), np.cos(2 * d)
    r1, r2 = s / (s + 1), s * (s - 1) / ((s + 1) * (s + 2))
    se1 = math.sqrt((0.5 * (1 + r2) - r1 ** 2) / n)
    assert abs(c1.mean() - r1) < 4 * se1
    assert abs(np.sin(d).mean()) < 4 * math.sqrt(0.5 * (1 - r2) / n)     # symmetric about the heading
    assert abs(c2.mean() - r2) < 4 * math.sqrt((0.5 + 0.5 * s * (s - 1) * (s - 2) * (s - 3)
                                                / ((s + 1) * (s + 2) * (s + 3) * (s + 4)) - r2 ** 2) / n)
    assert np.all(np.abs(d) <= math.pi)
    circ_std = math.sqrt(-2 * math.log(math.hypot(c1.mean(), np.sin(d).mean())))
    print(f"s = {s}: mean direction {math.degrees(math.atan2(np.sin(d).mean(), c1.mean())) + heading:.2f} deg, "
          f"R = {c1.mean():.4f} (s/(s+1) = {r1:.4f}), circular std {math.degrees(circ_std):.1f} deg")


def test_long_crested_sea_has_one_direction():
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=-45.0))
    assert np.all(f.direction == math.radians(-45.0))


def test_elevation_broadcasts_and_matches_a_plain_sum():
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.5, tp=8.0, spreading=3.0, components=40, seed=9,
                                   depth=30.0))
    x, y, t = np.array([[0.0], [10.0], [-25.0]]), np.array([1.0, -3.0]), 12.3
    z = f.elevation(x, y, t)
    assert z.shape == (3, 2)
    want = np.zeros((3, 2))
    for i in range(3):
        for j in range(2):
            want[i, j] = sum(a * math.cos(w * t - k * (x[i, 0] * math.cos(b) + y[j] * math.sin(b)) + p)
                             for a, w, k, b, p in zip(f.amplitude, f.omega, f.k, f.direction, f.phase))
    np.testing.assert_allclose(z, want, atol=1e-12)           # same sum, another order of additions
    assert isinstance(f.elevation(10.0, 1.0, t), float)            # the per-tick probe's path
    np.testing.assert_allclose(f.elevation(10.0, 1.0, t), want[1, 0], atol=1e-12)
    np.testing.assert_allclose(np.real(f.complex_amplitudes(10.0, 1.0) @ np.exp(1j * f.omega * t)), want[1, 0],
                               atol=1e-12)


def test_elevation_grid_is_the_elevation_on_a_grid():
    """The factored sum of the sea-surface marker equals the plain one (round-off: 1e-12 m)."""
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=2.0, tp=8.0, spreading=5.0, seed=11))
    xs, ys = np.linspace(-48.0, 48.0, 9) + 3.0, np.linspace(-48.0, 48.0, 7) - 20.0
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    for t in (0.0, 17.3, 1234.5):
        np.testing.assert_allclose(f.elevation_grid(xs, ys, t), f.elevation(X, Y, t), atol=1e-12)
    assert WaveField.realise(SeaState(spectrum="none")).elevation_grid(xs, ys, 1.0).shape == (9, 7)


def test_a_zero_hs_sea_is_flat():
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=0.0, tp=7.0))
    assert f.n == 200 and np.all(f.amplitude == 0.0) and f.elevation(0.0, 0.0, 3.0) == 0.0
    np.testing.assert_array_equal(f.omega, WaveField.realise(SeaState(spectrum="jonswap", hs=2.0, tp=7.0)).omega)


def test_calm_sea_has_no_components():
    f = WaveField.realise(SeaState(spectrum="none"))
    assert f.n == 0 and f.elevation(np.zeros(4), 0.0, 1.0).tolist() == [0.0] * 4


# --- the force phasors ----------------------------------------------------------------------

#: A synthetic "hull": per DOF, a few pressure points (body x, y in m) with weights; its force is
#: Σ w ζ(point) e^{−k T} (a depth decay so that X depends on ω, not only through the phase).
_POINTS = np.array([[25.0, 0.0], [-25.0, 0.0], [0.0, 7.0], [0.0, -7.0], [12.0, 5.0], [-8.0, -6.0]])
_WEIGHTS = np.array([[1.0, 1.0, 1.0, 1.0, 1.0, 1.0],       # surge-ish
                     [0.5, -0.5, 1.0, -1.0, 0.2, 0.1],
                     [2.0, 2.0, 2.0, 2.0, 2.0, 2.0],
                     [0.0, 0.0, 7.0, -7.0, 5.0, -6.0],     # roll: moment arm y
                     [25.0, -25.0, 0.0, 0.0, 12.0, -8.0],  # pitch: moment arm x
                     [1.0, -2.0, 3.0, -1.0, 0.5, 4.0]]) * 1e6
_DRAUGHT = 5.0


def _synthetic_excitation(omega, beta_rel, g=G):
    """X(ω, β_rel) of the point hull (N per m of wave amplitude): the incident wave's phase at
    each body point for a wave travelling towards β_rel in the body frame."""
    k = np.asarray(omega) ** 2 / g
    phase = np.exp(-1j * k[:, None] * (_POINTS[None, :, 0] * np.cos(beta_rel)[:, None]
                                       + _POINTS[None, :, 1] * np.sin(beta_rel)[:, None]))
    return (phase @ _WEIGHTS.T) * np.exp(-k * _DRAUGHT)[:, None]


@pytest.mark.parametrize("yaw, x0, y0", [(0.0, 0.0, 0.0), (0.7, 30.0, -12.0), (-2.5, -100.0, 45.0)])
def test_force_phasors_equal_the_time_domain_sum(yaw, x0, y0):
    """F(t) = Re Σ c_j e^{iω_j t} equals the time-domain sum over the hull's points of
    w ζ(point in world, t) e^{−k T} with the points rotated by the ship's yaw and shifted to
    (x0, y0): the phase convention and β_rel = β − ψ together.  Tolerance: 1e-9 of the force
    scale (round-off of two orders of summation over 200 components)."""
    ss = SeaState(spectrum="jonswap", hs=2.0, tp=8.0, heading=60.0, spreading=6.0, seed=3)
    f = WaveField.realise(ss)
    c = force_phasors(f, _synthetic_excitation, yaw, x0, y0)
    assert c.shape == (200, 6) and c.dtype == np.complex128 and c.flags.c_contiguous
    t = np.arange(0.0, 60.0, 0.5)
    got = phasor_sum(c, f.omega, t)
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    world = _POINTS @ R.T + np.array([x0, y0])
    want = np.zeros((t.size, 6))
    decay = np.exp(-f.k * _DRAUGHT)
    for p in range(len(_POINTS)):
        xw, yw = world[p]
        arg = np.outer(t, f.omega) - f.k * (xw * np.cos(f.direction) + yw * np.sin(f.direction)) + f.phase
        zeta_decayed = np.cos(arg) @ (f.amplitude * decay)
        want += np.outer(zeta_decayed, _WEIGHTS[:, p])
    np.testing.assert_allclose(got, want, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(phasor_sum(c, f.omega, 3.0), want[6], atol=1e-9 * np.abs(want).max())


def test_force_phasors_pass_relative_directions_in_0_2pi_and_check_the_shape():
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=10.0, spreading=2.0, seed=4))
    seen = {}

    def record(omega, beta):
        seen["omega"], seen["beta"] = omega, beta
        return np.ones((omega.size, 6), complex)

    force_phasors(f, record, math.radians(30.0), 0.0, 0.0)
    np.testing.assert_array_equal(seen["omega"], f.omega)
    assert np.all((seen["beta"] >= 0) & (seen["beta"] < 2 * math.pi))
    np.testing.assert_allclose(np.exp(1j * seen["beta"]), np.exp(1j * (f.direction - math.radians(30.0))), atol=1e-12)
    assert relative_direction(math.radians(10.0), math.radians(30.0)) == pytest.approx(math.radians(340.0))
    with pytest.raises(ValueError, match=r"shape \(200, 6\)"):
        force_phasors(f, lambda w, b: np.ones((w.size, 3)), 0.0, 0.0, 0.0)


def test_timings_of_elevation_and_force_phasors_for_200_components():
    """Printed for the report (not asserted: the machine is shared)."""
    f = WaveField.realise(JONSWAP_1M)
    n = 2000
    t0 = time.perf_counter()
    for i in range(n):
        f.elevation(0.0, 0.0, i * DT)
    t_point = (time.perf_counter() - t0) / n
    grid = np.meshgrid(np.linspace(-48, 48, 9), np.linspace(-48, 48, 9))
    t0 = time.perf_counter()
    for i in range(200):
        f.elevation(grid[0], grid[1], i * DT)
    t_grid = (time.perf_counter() - t0) / 200
    axis = np.linspace(-48, 48, 9)
    t0 = time.perf_counter()
    for i in range(200):
        f.elevation_grid(axis, axis, i * DT)
    t_factored = (time.perf_counter() - t0) / 200
    x = _synthetic_excitation(f.omega, relative_direction(f.direction, 0.0))
    t0 = time.perf_counter()
    for _ in range(200):
        force_phasors(f, lambda w, b: x, 0.1, 1.0, 2.0)
    t_phasors = (time.perf_counter() - t0) / 200
    c = force_phasors(f, lambda w, b: x, 0.1, 1.0, 2.0)
    t0 = time.perf_counter()
    for i in range(n):
        phasor_sum(c, f.omega, i * DT)
    t_sum = (time.perf_counter() - t0) / n
    print(f"200 components: elevation at a point {t_point * 1e6:.1f} us, on the 9x9 sea-surface grid "
          f"{t_grid * 1e6:.1f} us (elevation_grid {t_factored * 1e6:.1f} us), force_phasors (excitation given) "
          f"{t_phasors * 1e6:.1f} us, "
          f"phasor_sum at one t {t_sum * 1e6:.1f} us")


# --- the number of components ---------------------------------------------------------------

@pytest.mark.slow      # records of growing component counts (~4-10 s)
def test_components_convergence():
    """Why 200 components: the variance of a lightly damped resonant response converges.

    The crane tip follows the ship's wave-frequency motions; the hardest of them for a sum of
    discrete components is a lightly damped resonance at the spectral peak: an oscillator
    |H|² = 1/((1 − r²)² + (2ζr)²), r = ω/ω_n, ζ = 5 %, ω_n = ω_p, whose half-power band
    (2ζω_n = 0.09 rad/s) holds ~6 of 200 components.  The realised response variance
    Σ a_j²/2 |H(ω_j)|² scatters from seed to seed about ∫|H|² S dω; its 1σ (of the response's
    standard deviation, 40 seeds) is ~21 % with 25 components, 8 % (50), 3.2 % (100),
    1.1 % (200), 0.4 % (400).  200 is where it is ~1 % while the 30-min Hs scatter stays below
    half the 3 % criterion (it grows with the number of components towards the Gaussian sea's
    3.8 %: 1.0 % at 100, 1.4 % at 200, 2.1 % at 400, see test_realised_hs_...) and the
    kernel's per-step cost (∝ components) stays small."""
    wp = JONSWAP_1M.omega_peak
    wg = np.linspace(0.05, 20.0, 400001)

    def h2(w, zeta=0.05):
        r = w / wp
        return 1.0 / ((1 - r * r) ** 2 + (2 * zeta * r) ** 2)

    exact = np.trapezoid(h2(wg) * JONSWAP_1M.density(wg), wg)
    scatter = {}
    for n in (25, 50, 100, 200, 400):
        ratios = []
        for seed in range(40):
            f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.0, tp=7.0, components=n, seed=seed))
            ratios.append(math.sqrt(np.sum(0.5 * f.amplitude ** 2 * h2(f.omega)) / exact))
        scatter[n] = float(np.std(ratios))
        # no bias beyond the band's 0.25 % and the scatter's standard error
        assert abs(np.mean(ratios) - 1) < 0.003 + 3 * scatter[n] / math.sqrt(40)
    print("resonant response std scatter (1 sigma) by components:", {k: f"{100 * v:.2f} %" for k, v in scatter.items()})
    values = list(scatter.values())
    assert all(b < a for a, b in zip(values, values[1:]))      # converges
    assert scatter[200] < 0.02 and scatter[100] > 1.8 * scatter[200]


# --- the sea_state block --------------------------------------------------------------------

def test_from_mapping_defaults_and_round_trip():
    ss = SeaState.from_mapping({"spectrum": "jonswap", "hs": 1, "tp": 7}, source="x.yaml")
    assert ss == SeaState(spectrum="jonswap", hs=1.0, tp=7.0, gamma=3.3, heading=90.0, spreading=0.0,
                          components=200, seed=1, depth=None)
    assert SeaState.from_mapping(ss.as_mapping()) == ss
    assert SeaState.from_mapping({"spectrum": "none", "hs": 3.0}).spectrum == "none"
    assert SeaState.from_mapping({"spectrum": "pm", "hs": 0.0, "tp": 1.0, "components": 200.0, "depth": 40}).depth == 40.0


@pytest.mark.parametrize("block, key, fragment", [
    ({"spectrum": "jonswap", "hs": -1.0, "tp": 7.0}, "hs", ">= 0"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 0.5}, "tp", ">= 1 s"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "heading": "east"}, "heading", "must be a number"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "heading": None}, "heading", "missing"),
    ({"spectrum": "jonswap", "hs": "big", "tp": 7.0}, "hs", "must be a number"),
    ({"spectrum": "jonswap", "hs": True, "tp": 7.0}, "hs", "must be a number"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": [7.0]}, "tp", "must be a number"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": float("nan")}, "tp", "finite"),
    ({"spectrum": "jonswap", "tp": 7.0}, "hs", "missing"),
    ({"spectrum": "bretschneider", "hs": 1.0, "tp": 7.0}, "spectrum", "one of jonswap, pm, regular, none"),
    ({"hs": 1.0, "tp": 7.0}, "spectrum", "missing"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "direction": 90.0}, "direction", "unknown key"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "gamma": 0.9}, "gamma", ">= 1"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "components": 0}, "components", ">= 1"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "components": 20.5}, "components", "integer"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "components": 10 ** 12}, "components", "<= 20000"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 1e308}, "tp", "<= 60 s"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "seed": 2 ** 64}, "seed", "<= 9223372036854775807"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "seed": -1}, "seed", ">= 0"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "seed": "one"}, "seed", "integer"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "spreading": -2}, "spreading", ">= 0"),
    ({"spectrum": "regular", "hs": 1.0, "tp": 7.0, "spreading": 2}, "spreading", "regular"),
    ({"spectrum": "jonswap", "hs": 1.0, "tp": 7.0, "depth": 0.0}, "depth", "> 0"),
])
def test_bad_sea_state_names_the_key_and_the_file(block, key, fragment):
    with pytest.raises(SeaStateError) as err:
        SeaState.from_mapping(block, source="scenarios/bad.yaml")
    msg = str(err.value)
    assert "scenarios/bad.yaml" in msg and key in msg and fragment in msg, msg
    assert isinstance(err.value, ValueError)


def test_a_sea_state_built_directly_is_checked_too():
    with pytest.raises(SeaStateError, match="'hs' must be >= 0"):
        SeaState(spectrum="pm", hs=-1.0, tp=7.0)
    with pytest.raises(SeaStateError, match="'seed' must be an integer"):
        SeaState(seed=1.5)
    ss = SeaState(spectrum="pm", hs=2, tp=8, seed=np.int64(3))
    assert type(ss.hs) is float and type(ss.seed) is int


def test_a_sea_state_that_is_not_a_mapping():
    with pytest.raises(SeaStateError, match="f.yaml: sea_state must be a mapping"):
        SeaState.from_mapping([1, 2], source="f.yaml")
