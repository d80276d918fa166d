"""The thesis' PID controller (§6.1 eq. 81, app. N.1–N.4, the 20-sim standard PID with anti-windup).

Continuous law (app. N code), error e = SP − MV:

    uP = K e
    uI = limint(K e / Ti, minI, maxI)      integral of K e / Ti, clamped to [minI, maxI]
    uD = K N e − x,   ẋ = uD N / Td        i.e.  uD = K Td s / (1 + s Td / N) · e
    u  = uP + uI + uD

``limint`` is a limited integrator: its state never leaves [minI, maxI]; at a limit it
stops integrating while the input pushes outwards and leaves the limit as soon as the
input changes sign (conditional integration, no windup).

Discretisation (control period dt).  The error is taken as **piecewise linear between
samples** (first-order hold).  For that input both states are integrated exactly:

* derivative filter, ẋ = λ (K N e − x) with λ = N / Td:
  x_k = a x_{k−1} + K N [(1 − a) e_{k−1} + β (e_k − e_{k−1})],  a = e^{−λ dt},
  β = 1 − (1 − a) / (λ dt);
* integral: trapezoid K dt (e_{k−1} + e_k) / (2 Ti), then clamped.

Why first-order hold rather than ZOH: the errors are samples of continuous signals (tip and
spreader positions); a linear reconstruction is second-order accurate where a ZOH is first
order and lags half a sample, and it makes the sampled PID *equal* to the continuous one at
the sample instants for steps applied at a sample and for ramps, which the tests check to
round-off.  The only approximations left are (i) an error that is not linear between two
samples (e.g. a step between samples, smeared over one period) and (ii) an interval in which
the integral both touches a clamp and its input changes sign.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PIDGains:
    """Gains of one app. N PID; units depend on the loop (e.g. tip PIDs: e in m, u in m/s)."""
    K: float      # proportional gain, [u]/[e]
    Ti: float     # s, integral time (> 0)
    Td: float     # s, derivative time (≥ 0; 0 switches the derivative off)
    N: float      # -, derivative gain limitation (> 0), filter time constant Td / N
    minI: float   # [u], lower clamp of the integral action
    maxI: float   # [u], upper clamp of the integral action

    def __post_init__(self):
        for name in ("K", "Ti", "Td", "N", "minI", "maxI"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"PID gain {name} must be a finite number, got {v!r}")
        if not self.Ti > 0.0:
            raise ValueError(f"PID integral time Ti must be > 0 s, got {self.Ti!r}")
        if not self.Td >= 0.0:
            raise ValueError(f"PID derivative time Td must be ≥ 0 s, got {self.Td!r}")
        if not self.N > 0.0:
            raise ValueError(f"PID derivative gain limitation N must be > 0, got {self.N!r}")
        if not self.minI <= self.maxI:
            raise ValueError(f"PID integral clamp needs minI ≤ maxI, got minI = {self.minI!r}, maxI = {self.maxI!r}")


class PID:
    """Sampled app. N PID; call :meth:`update` once per control period ``dt``.

    >>> pid = PID(PIDGains(K=1, Ti=1, Td=1, N=1, minI=-2, maxI=2), dt=0.02)
    >>> u = pid.update(SP=1.0, MV=0.0)
    """

    def __init__(self, gains: PIDGains, dt: float):
        if not isinstance(gains, PIDGains):
            raise ValueError(f"gains must be a PIDGains, got {type(gains).__name__}")
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"PID control period dt must be a positive finite number of seconds, got {dt!r}")
        self.gains = gains
        self.dt = float(dt)
        if gains.Td > 0.0:
            lam_dt = gains.N / gains.Td * self.dt           # λ dt, -
            self._a = math.exp(-lam_dt)
            self._beta = 1.0 - (-math.expm1(-lam_dt)) / lam_dt
        else:
            self._a = self._beta = 0.0
        self.reset()

    def reset(self, uI: float = 0.0, error: float | None = None) -> None:
        """Restart the controller.

        ``uI`` is the initial integral action (clamped).  With ``error=None`` the
        derivative-filter state is 0, as a 20-sim run starting at t = 0: a nonzero first
        error then gives a derivative kick uD = K N e.  Passing the current ``error``
        instead initialises the filter at its steady state (x = K N e, uD = 0): a
        bumpless start for a controller switched on mid-run.  Either way the next
        :meth:`update` is the first sample (t = 0 of the continuous law: nothing integrated yet).
        """
        g = self.gains
        self._uI = min(g.maxI, max(g.minI, float(uI)))
        self._x = 0.0 if error is None or g.Td == 0.0 else g.K * g.N * float(error)
        self._e_prev: float | None = None   # the next update is the first sample
        self.error = 0.0 if error is None else float(error)
        self.uP = self.uD = self.output = 0.0
        self.uI = self._uI

    def update(self, SP: float, MV: float) -> float:
        """One sample: error e = SP − MV, returns u = uP + uI + uD at this sample."""
        return self.update_error(float(SP) - float(MV))

    def update_error(self, error: float) -> float:
        """As :meth:`update` for a given error e = SP − MV."""
        e = float(error)
        if not math.isfinite(e):
            raise ValueError(f"PID error must be finite, got {error!r}")
        g = self.gains
        e_prev = self._e_prev
        if e_prev is not None:
            # integral: exact for linear e, then the limint clamp
            self._uI = min(g.maxI, max(g.minI, self._uI + g.K * self.dt * 0.5 * (e_prev + e) / g.Ti))
            if g.Td > 0.0:
                kn = g.K * g.N
                self._x = self._a * self._x + kn * ((1.0 - self._a) * e_prev + self._beta * (e - e_prev))
        self._e_prev = e
        self.error = e
        self.uP = g.K * e
        self.uI = self._uI
        self.uD = g.K * g.N * e - self._x if g.Td > 0.0 else 0.0
        self.output = self.uP + self.uI + self.uD
        return self.output
