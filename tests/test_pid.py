"""The app. N PID against the continuous law it discretises."""
import math

import numpy as np
import pytest

from control_common.pid import PID, PIDGains

THESIS = PIDGains(K=1.0, Ti=1.0, Td=1.0, N=1.0, minI=-2.0, maxI=2.0)   # app. N.1
DT = 0.02


def _run(pid, errors):
    out = {"u": [], "uP": [], "uI": [], "uD": []}
    for e in errors:
        out["u"].append(pid.update_error(e))
        out["uP"].append(pid.uP)
        out["uI"].append(pid.uI)
        out["uD"].append(pid.uD)
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("gains", [THESIS, PIDGains(K=3.0, Ti=2.0, Td=0.5, N=4.0, minI=-2.0, maxI=2.0)])
def test_step_response_equals_continuous_solution(gains):
    # Step of size E applied at t = 0 (a sample), filter state 0 as 20-sim starts:
    # uP = K E, uI = clamp(K E t / Ti), uD = K N E exp(−N t / Td).
    E = 1.5
    t = np.arange(400) * DT
    r = _run(PID(gains, DT), np.full(t.size, E))
    g = gains
    # First-order hold is exact for a constant error, so only round-off remains (1e-12).
    np.testing.assert_allclose(r["uP"], g.K * E, atol=1e-12)
    np.testing.assert_allclose(r["uI"], np.clip(g.K * E * t / g.Ti, g.minI, g.maxI), atol=1e-12)
    np.testing.assert_allclose(r["uD"], g.K * g.N * E * np.exp(-g.N * t / g.Td), atol=1e-12)
    np.testing.assert_allclose(r["u"], r["uP"] + r["uI"] + r["uD"], atol=1e-12)


def test_ramp_response_equals_continuous_solution():
    # e = s t: uI = K s t² / (2 Ti) (below the clamp), uD = K Td s (1 − exp(−N t / Td)).
    g = PIDGains(K=2.0, Ti=5.0, Td=0.8, N=2.0, minI=-100.0, maxI=100.0)
    s = 0.3
    t = np.arange(500) * DT
    r = _run(PID(g, DT), s * t)
    # A ramp is piecewise linear, so the first-order-hold update is exact: round-off only,
    # accumulated over 500 steps (1e-11).
    np.testing.assert_allclose(r["uI"], g.K * s * t**2 / (2 * g.Ti), atol=1e-11)
    np.testing.assert_allclose(r["uD"], g.K * g.Td * s * (1 - np.exp(-g.N * t / g.Td)), atol=1e-11)


def test_smooth_error_within_discretisation_error():
    # e = sin(t): the derivative filter ẋ = λ(K N e − x), x(0) = 0 has the closed form
    # x = K N λ/(λ²+1) (λ sin t − cos t + e^{−λt}); uD = K N e − x.  The sampled PID sees
    # e only through linear interpolation, whose error is ≤ dt²/8 · max|ë| = 5e-5; the
    # filter is a contraction, so |ΔuD| ≤ K N · 5e-5 = 1e-4 for K N = 2.
    g = PIDGains(K=1.0, Ti=1.0, Td=0.5, N=2.0, minI=-10.0, maxI=10.0)
    lam = g.N / g.Td
    t = np.arange(1000) * DT
    r = _run(PID(g, DT), np.sin(t))
    x = g.K * g.N * lam / (lam**2 + 1) * (lam * np.sin(t) - np.cos(t) + np.exp(-lam * t))
    np.testing.assert_allclose(r["uD"], g.K * g.N * np.sin(t) - x, atol=1e-4)
    # integral: trapezoid error ≤ t · dt²/12 · max|ë| · K/Ti = 20 · 3.3e-5 = 7e-4
    np.testing.assert_allclose(r["uI"], g.K * (1 - np.cos(t)) / g.Ti, atol=7e-4)


def test_integral_never_leaves_clamp_and_does_not_wind_up():
    pid = PID(THESIS, DT)
    errors = np.r_[np.full(500, 3.0), np.full(300, -0.5)]  # 10 s pushing up, then down
    r = _run(pid, errors)
    assert np.all(r["uI"] >= THESIS.minI) and np.all(r["uI"] <= THESIS.maxI)
    assert r["uI"][499] == THESIS.maxI               # saturated (exactly at the clamp)
    # conditional integration: the first sample after the sign change already leaves the
    # limit, by the trapezoid of the step 3 → −0.5 (no stored windup to unwind first)
    expected = THESIS.maxI + THESIS.K * DT * 0.5 * (3.0 - 0.5) / THESIS.Ti
    np.testing.assert_allclose(r["uI"][500], min(expected, THESIS.maxI), atol=1e-12)
    np.testing.assert_allclose(r["uI"][501], THESIS.maxI - THESIS.K * DT * 0.5 / THESIS.Ti, atol=1e-12)


def test_reset_with_error_is_bumpless():
    pid = PID(THESIS, DT)
    pid.reset(error=0.7)
    u = pid.update_error(0.7)
    np.testing.assert_allclose(pid.uD, 0.0, atol=1e-15)          # no derivative kick
    np.testing.assert_allclose(u, THESIS.K * 0.7, atol=1e-15)    # uP only, uI starts at 0
    cold = PID(THESIS, DT)
    np.testing.assert_allclose(cold.update_error(0.7), THESIS.K * 0.7 * (1 + THESIS.N), atol=1e-15)  # kick K N e


def test_zero_derivative_time_switches_derivative_off():
    pid = PID(PIDGains(K=2.0, Ti=1.0, Td=0.0, N=1.0, minI=-1, maxI=1), DT)
    r = _run(pid, np.linspace(0, 5, 50))
    np.testing.assert_array_equal(r["uD"], 0.0)


@pytest.mark.parametrize("kw, name", [
    (dict(Ti=0.0), "Ti"), (dict(Ti=-1.0), "Ti"), (dict(Td=-0.1), "Td"), (dict(N=0.0), "N"),
    (dict(minI=1.0, maxI=-1.0), "minI"), (dict(K=math.nan), "K"), (dict(K=True), "K"),
])
def test_bad_gains_are_named(kw, name):
    base = dict(K=1.0, Ti=1.0, Td=1.0, N=1.0, minI=-2.0, maxI=2.0)
    base.update(kw)
    with pytest.raises(ValueError, match=name):
        PIDGains(**base)


@pytest.mark.parametrize("dt", [0.0, -0.02, math.inf, math.nan])
def test_bad_period_is_named(dt):
    with pytest.raises(ValueError, match="dt"):
        PID(THESIS, dt)


def test_non_finite_error_refused():
    with pytest.raises(ValueError, match="error must be finite"):
        PID(THESIS, DT).update(math.nan, 0.0)
