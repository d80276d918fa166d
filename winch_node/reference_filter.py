"""Third-order reference filter for the wire length (thesis §6.4 eq. 101–105, app. N.3; Fossen).

As coded in app. N.3 (scalar, 1 DOF):

    ẋ_ref = A_f (η_r − x_ref)              first-order set-point prefilter, A_f = 1/t, t = 1/ω
    a_d   = Γ x_ref − Ω v_d − Γ x_d        Ω = 2 ζ ω, Γ = ω²
    ẋ_d = v_d,  v̇_d = a_d

The text's eq. 103 prints Γ = diag{ω_i}; the code (and Fossen's filter it cites) uses ω²,
which is what makes the second-order part have natural frequency ω.  We follow the code.
For ζ = 1 the filter has a triple pole at −ω, so a set-point step gives the monotone
x_d(t) = η_r (1 − e^{−ωt}(1 + ωt + (ωt)²/2)) with no overshoot.

Discretisation: exact for a set point held constant over each control period (ZOH input),
[Φ Γ_d; 0 1] = expm([A B; 0 0] dt).  The set point *is* piecewise constant (a target wire
length chosen by the FSM), so the sampled filter equals the continuous one at the samples.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm


@dataclass(frozen=True)
class ReferenceFilterParams:
    zeta: float   # -, relative damping ζ (app. N.3 zeta = 1)
    omega: float  # rad/s, natural frequency ω (app. N.3 omega = 2π/10)

    def __post_init__(self):
        if not (math.isfinite(self.zeta) and self.zeta > 0.0):
            raise ValueError(f"reference filter zeta must be > 0, got {self.zeta!r}")
        if not (math.isfinite(self.omega) and self.omega > 0.0):
            raise ValueError(f"reference filter omega must be > 0 rad/s, got {self.omega!r}")

    @property
    def A_f(self) -> float:
        """Prefilter gain 1/t with t = 1/ω (app. N.3), 1/s."""
        return 1.0 / (1.0 / self.omega)

    @property
    def Omega(self) -> float:
        """Ω = 2 ζ ω, 1/s (eq. 102)."""
        return 2.0 * self.zeta * self.omega

    @property
    def Gamma(self) -> float:
        """Γ = ω², 1/s² (app. N.3 code; eq. 103 prints ω)."""
        return self.omega**2


class ReferenceFilter:
    """Sampled eq. 105 filter; state [x_ref, x_d, v_d] (m, m, m/s).

    :meth:`update` returns the reference at the current sample t_k and then advances the
    state to t_{k+1} with the set point held, so the k-th call (k = 0, 1, …) after
    :meth:`reset` returns the continuous solution at t = k·dt.
    """

    def __init__(self, params: ReferenceFilterParams, dt: float, x0: float = 0.0):
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"reference filter period dt must be positive, got {dt!r} s")
        self.params = params
        self.dt = float(dt)
        p = params
        A = np.array([[-p.A_f, 0.0, 0.0],
                      [0.0, 0.0, 1.0],
                      [p.Gamma, -p.Gamma, -p.Omega]])
        B = np.array([p.A_f, 0.0, 0.0])
        M = np.zeros((4, 4))
        M[0:3, 0:3] = A
        M[0:3, 3] = B
        E = expm(M * self.dt)
        self._A = A
        self._B = B
        self.Phi = E[0:3, 0:3]        # state transition over dt
        self.Gamma_d = E[0:3, 3]      # ZOH input matrix
        self.reset(x0)

    def reset(self, x0: float) -> None:
        """Start at rest at ``x0`` (m): x_ref = x_d = x0, v_d = 0 (app. N.3 starts at rest)."""
        x0 = float(x0)
        if not math.isfinite(x0):
            raise ValueError(f"reference filter start value must be finite, got {x0!r}")
        self._z = np.array([x0, x0, 0.0])

    @property
    def x_d(self) -> float:
        """Desired position at the current sample, m."""
        return float(self._z[1])

    @property
    def v_d(self) -> float:
        """Desired velocity at the current sample, m/s."""
        return float(self._z[2])

    @property
    def a_d(self) -> float:
        """a_d = Γ x_ref − Ω v_d − Γ x_d at the current sample, m/s² (eq. 105)."""
        p = self.params
        return float(p.Gamma * self._z[0] - p.Omega * self._z[2] - p.Gamma * self._z[1])

    def update(self, eta_r: float) -> tuple[float, float, float]:
        """(x_d, v_d, a_d) at this sample for set point η_r (m); then advance one period."""
        eta = float(eta_r)
        if not math.isfinite(eta):
            raise ValueError(f"reference filter set point must be finite, got {eta_r!r}")
        out = (self.x_d, self.v_d, self.a_d)
        self._z = self.Phi @ self._z + self.Gamma_d * eta
        return out
