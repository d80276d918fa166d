"""Wire-length reference filter (eq. 101–105, app. N.3), exact ZOH discretisation."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from winch_node.reference_filter import ReferenceFilter, ReferenceFilterParams
from winch_node.winch_controller import load_winch_params

THESIS = load_winch_params().reference_filter   # ζ = 1, ω = 2π/10
DT = 0.02


def _run(params, x0, eta, n):
    f = ReferenceFilter(params, DT, x0=x0)
    out = np.array([f.update(eta) for _ in range(n)])
    return np.arange(n) * DT, out


def test_thesis_values():
    np.testing.assert_allclose([THESIS.zeta, THESIS.omega], [1.0, 2 * math.pi / 10], rtol=1e-15)
    np.testing.assert_allclose([THESIS.A_f, THESIS.Omega, THESIS.Gamma],
                               [THESIS.omega, 2 * THESIS.omega, THESIS.omega**2], rtol=1e-15)


def test_critically_damped_step_matches_triple_pole_solution():
    # ζ = 1, A_f = ω: triple pole at −ω, x_d = x0 + Δ (1 − e^{−ωt}(1 + ωt + (ωt)²/2)),
    # v_d = Δ ω (ωt)² e^{−ωt} / 2.  ZOH is exact for a constant set point; the only error is
    # round-off of expm and 3000 matrix products (1e-10 m on a 10 m step).
    x0, eta, w = 5.0, 15.0, THESIS.omega
    t, out = _run(THESIS, x0, eta, 3000)
    wt = w * t
    np.testing.assert_allclose(out[:, 0], x0 + (eta - x0) * (1 - np.exp(-wt) * (1 + wt + wt**2 / 2)), atol=1e-10)
    np.testing.assert_allclose(out[:, 1], (eta - x0) * w * wt**2 * np.exp(-wt) / 2, atol=1e-10)


@pytest.mark.parametrize("delta", [10.0, -4.0])
def test_critically_damped_step_is_monotone_without_overshoot(delta):
    x0 = 5.0
    t, out = _run(THESIS, x0, x0 + delta, 3000)   # 60 s = 38 time constants 1/ω
    x = out[:, 0] * np.sign(delta)
    assert np.all(np.diff(x) >= -1e-12)                              # monotone (round-off slack)
    assert np.all(x <= (x0 + delta) * np.sign(delta) + 1e-12)        # never past the set point
    # residual e^{−ωt}(1+ωt+(ωt)²/2)·|Δ| at ωt = 37.7: ~3e-14 · 10 m; 1e-9 m is round-off level
    np.testing.assert_allclose(out[-1, 0], x0 + delta, atol=1e-9)


def test_underdamped_case_matches_the_ode():
    # ζ = 0.5 (overshoots), checked against a tight ODE solution of eq. 105 as coded in N.3
    p = ReferenceFilterParams(zeta=0.5, omega=1.3)
    x0, eta = 2.0, 7.0
    t, out = _run(p, x0, eta, 1000)

    def rhs(_, z):
        x_ref, x_d, v_d = z
        return [p.A_f * (eta - x_ref), v_d, p.Gamma * x_ref - p.Omega * v_d - p.Gamma * x_d]

    sol = solve_ivp(rhs, (0, t[-1]), [x0, x0, 0.0], t_eval=t, rtol=1e-11, atol=1e-12, method="DOP853")
    # both are exact up to their own error: the ODE solver's ~1e-10; 1e-8 m leaves margin
    np.testing.assert_allclose(out[:, 0], sol.y[1], atol=1e-8)
    np.testing.assert_allclose(out[:, 1], sol.y[2], atol=1e-8)
    assert out[:, 0].max() > eta + 0.1        # ζ < 1 really overshoots: the test is not vacuous


def test_acceleration_is_the_rate_of_the_velocity():
    # a_d (eq. 105) vs a central difference of v_d: error dt²/6 · max|ä_d| with
    # |ä_d| ≲ 3 ω⁴ |Δ| = 4.7 m/s⁴ for the 10 m step → 3.1e-4 m/s²; 5e-4 bounds it
    t, out = _run(THESIS, 0.0, 10.0, 1000)
    np.testing.assert_allclose(out[1:-1, 2], (out[2:, 1] - out[:-2, 1]) / (2 * DT), atol=5e-4)


@pytest.mark.parametrize("kw, name", [(dict(zeta=0.0, omega=1.0), "zeta"), (dict(zeta=1.0, omega=-1.0), "omega"),
                                      (dict(zeta=math.nan, omega=1.0), "zeta")])
def test_bad_parameters_named(kw, name):
    with pytest.raises(ValueError, match=name):
        ReferenceFilterParams(**kw)


def test_bad_inputs_refused():
    with pytest.raises(ValueError, match="dt"):
        ReferenceFilter(THESIS, 0.0)
    with pytest.raises(ValueError, match="set point"):
        ReferenceFilter(THESIS, DT).update(math.inf)
