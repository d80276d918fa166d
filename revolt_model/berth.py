"""The berth's limits: a moored ship's lines, fenders and motions against what the berth allows.

Plant layer (numpy only).  A run at the quay (``mooring: quay``, :mod:`.mooring`) is only a
valid (un)loading if the berth itself stays within its limits, whatever the crane does:

* **lines**: no line's tension T above ``line_utilisation`` × MBL (default 1.0: the line
  breaks there; OCIMF MEG4's working load limit, 0.5 MBL for synthetic lines, is the
  stricter design figure a user may give instead);
* **fenders**: no fender compressed beyond its rated deflection δ_rated (the end of its
  working range, model.yaml ``mooring.fender_rated_deflection``), and the hull not off a
  fender by more than ``fender_gap`` (m, a gap −δ: the ship bounces off its fenders and comes
  back with an impact they were not sized for);
* **motions** (PIANC (1995) *Criteria for movements of moored ships in harbours: a practical
  guide*, Report of WG 24, table of recommended motion criteria for safe working conditions,
  container ships, lift-on/lift-off at 100 % efficiency; MarCom WG 115 (2012) keeps that
  table's form): of the ship's centre of gravity over the operation (from the scenario's
  ``start_time``, when the FSM leaves STANDBY, to the run's end) peak-to-peak surge 1.0 m,
  heave 0.8 m, roll 3°, pitch 1°, yaw 1°, and zero-to-peak sway 0.6 m from the berthed
  position (the ship's CoG at the mooring's pose).  PIANC gives its figures as "peak-peak"
  without saying which statistic (Moes & Terblanche, *Motion criteria for the efficient
  (un)loading of container vessels*, CSIR): here the largest over the window.  The figures
  are PIANC's as commonly quoted; the guide's table itself was not read here (see
  docs/operability.md).

:class:`BerthMonitor` checks one tick at a time (the simulator's per-tick code,
``revolt_sim_node.sim_tick``), reports each limit the first time it is exceeded
(:class:`Exceedance`) and keeps the run's peaks (:meth:`BerthMonitor.values`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from .jit import jit
from .rotations import rot_zyx

#: The motion criteria: (name, η index, kind) with kind "pp" (peak-to-peak over the window) or
#: "zp" (zero-to-peak from the berthed position).
MOTIONS = (("surge", 0, "pp"), ("sway", 1, "zp"), ("heave", 2, "pp"), ("roll", 3, "pp"), ("pitch", 4, "pp"),
           ("yaw", 5, "pp"))
#: Units of the limits as they are given (angles in degrees).
UNITS = {"line_utilisation": "-", "fender_gap": "m", "surge": "m", "sway": "m", "heave": "m", "roll": "deg",
         "pitch": "deg", "yaw": "deg"}


@jit
def _motion(eta, cog_body, x):
    """x = (x, y, z of the CoG (m, world), φ, θ, ψ (deg)) at pose η: p + R(Θ) r_cog (R r_cog by
    BLAS, as numpy's ``@`` has it), in place."""
    g = np.dot(rot_zyx(eta[3], eta[4], eta[5]), cog_body)
    for k in range(3):
        x[k] = eta[k] + g[k]
        x[3 + k] = math.degrees(eta[3 + k])
    return x


@jit
def _tick(eta, cog_body, tensions, peak_tension, cap, delta, x, lo, hi, window, first):
    """The per-tick numbers of :meth:`BerthMonitor.update`, in place and without allocating:
    ``peak_tension`` raised to ``tensions`` (N); in the motions' ``window``, ``x`` = the
    motions at pose ``eta`` (:func:`_motion`) and ``lo``/``hi`` set to ``x`` (``first``) or
    widened to it.
    Returns (a tension above ``cap``, argmax and argmin of ``delta`` (0 if empty), a motion's
    range grew).  NaN as numpy's ``maximum``/``max``/``argmax``/``minimum`` have it."""
    top, nan = -math.inf, False
    for k in range(tensions.size):
        T = tensions[k]
        if T > peak_tension[k] or T != T:
            peak_tension[k] = T
        if T != T:
            nan = True
        elif T > top:
            top = T
    over = tensions.size > 0 and not nan and top > cap
    i = j = 0
    for k in range(1, delta.size):
        if delta[i] == delta[i] and (delta[k] > delta[i] or delta[k] != delta[k]):
            i = k
        if delta[j] == delta[j] and (delta[k] < delta[j] or delta[k] != delta[k]):
            j = k
    if not window:
        return over, i, j, False
    _motion(eta, cog_body, x)
    grew = False
    for k in range(6):
        if first:
            lo[k] = hi[k] = x[k]
        elif x[k] < lo[k] or x[k] > hi[k]:
            grew = True
    if grew:
        for k in range(6):
            if x[k] < lo[k] or x[k] != x[k]:
                lo[k] = x[k]
            if x[k] > hi[k] or x[k] != x[k]:
                hi[k] = x[k]
    return over, i, j, grew


class BerthLimitsError(ValueError):
    """A bad ``berth_limits`` value (names the key)."""


@dataclass(frozen=True)
class BerthLimits:
    """What the berth allows (see the module docstring for the sources)."""
    line_utilisation: float = 1.0    # -, T / MBL at most
    fender_gap: float = 0.30         # m, the hull off a fender at most (project choice: ~ the fenders' rated deflection)
    surge: float = 1.0               # m, peak-to-peak (PIANC 1995, container ships, 100 % efficiency)
    sway: float = 0.6                # m, zero-to-peak (PIANC 1995)
    heave: float = 0.8               # m, peak-to-peak (PIANC 1995)
    roll: float = 3.0                # deg, peak-to-peak (PIANC 1995)
    pitch: float = 1.0               # deg, peak-to-peak (PIANC 1995)
    yaw: float = 1.0                 # deg, peak-to-peak (PIANC 1995)

    @classmethod
    def from_mapping(cls, d, where: str = "berth_limits") -> "BerthLimits":
        """The defaults with the keys of ``d`` replaced; each a positive finite number (``inf``:
        no limit), unknown keys refused, the error naming ``where`` and the key."""
        if d is None:
            return cls()
        if not isinstance(d, dict):
            raise BerthLimitsError(f"{where} must be a mapping of limits (known: {', '.join(UNITS)})")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(map(str, d)) - known)
        if unknown:
            raise BerthLimitsError(f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(UNITS)})")
        out = {}
        for k, v in d.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or math.isnan(v):
                raise BerthLimitsError(f"{where}: '{k}' must be a positive number ({UNITS[k]}; .inf for no limit), "
                                       f"got {v!r}")
            out[k] = float(v)
        return cls(**out)


@dataclass(frozen=True)
class Exceedance:
    """A limit exceeded for the first time: its key (``line:<name>``, ``fender_compression``,
    ``fender_gap``, or a motion's name), the value and the limit (SI, angles in degrees), the
    sim time (s) and a sentence for the diagnostic."""
    key: str
    value: float
    limit: float
    t: float
    text: str


@dataclass
class BerthMonitor:
    """Checks a moored run tick by tick against :class:`BerthLimits`.

    ``mooring``: the run's :class:`~.mooring.QuayMooring` (its MBL, rated deflection, names and
    the berthed pose); ``cog_body`` (m): the ship's CoG in the body frame; ``window_start`` (s):
    when the motion criteria start to count (the operation's start)."""
    limits: BerthLimits
    mooring: object
    cog_body: np.ndarray
    window_start: float = 0.0
    exceeded: list = field(default_factory=list)      # Exceedance, first per key, in time order
    peak_tension: np.ndarray | None = None            # N, per line
    peak_compression: float = 0.0                     # m, any fender
    peak_gap: float = 0.0                             # m, any fender
    _lo: np.ndarray | None = None                     # the motions' min / max over the window
    _hi: np.ndarray | None = None
    _ref: np.ndarray | None = None                    # the berthed CoG position and attitude
    _seen: set = field(default_factory=set)
    _x: np.ndarray = field(default_factory=lambda: np.empty(6))   # this tick's motions (a buffer)

    def __post_init__(self):
        self.cog_body = np.ascontiguousarray(self.cog_body, float)
        self._ref = self.motion(self.mooring.pose)
        self.peak_tension = np.zeros(self.mooring.n_lines)

    def motion(self, eta) -> np.ndarray:
        """(x, y, z of the CoG (m, world), φ, θ, ψ (deg)) at pose η."""
        return _motion(np.ascontiguousarray(eta, float), self.cog_body, np.empty(6))

    def _exceed(self, key: str, value: float, limit: float, t: float, what: str) -> list:
        if key in self._seen:
            return []
        self._seen.add(key)
        e = Exceedance(key, float(value), float(limit), float(t), f"berth limit exceeded at t = {t:.2f} s: {what}")
        self.exceeded.append(e)
        return [e]

    def update(self, t: float, eta, tensions, compression) -> list:
        """One tick: pose η, the lines' tensions (N) and the fenders' compressions (m, negative:
        a gap; :meth:`~.mooring.QuayMooring.loads`, or a :class:`~.mooring.MooringState`'s);
        returns the limits exceeded for the first time at this tick."""
        lim, m = self.limits, self.mooring
        out = []
        eta = np.ascontiguousarray(eta, float)
        tensions = np.asarray(tensions, float)
        delta = np.asarray(compression, float)
        cap = lim.line_utilisation * m.line_mbl
        window = t + 1e-9 >= self.window_start
        first = window and self._lo is None
        if first:
            self._lo, self._hi = np.empty(6), np.empty(6)
        lo, hi = (self._lo, self._hi) if window else (self._x, self._x)      # (not touched outside the window)
        over, i, j, grew = _tick(eta, self.cog_body, tensions, self.peak_tension, cap, delta, self._x, lo, hi, window, first)
        if over:
            for name, T in zip(m.line_names, tensions):
                if T > cap:
                    out += self._exceed(f"line:{name}", T, cap, t,
                                        f"{name} tension {T / 1e3:.1f} kN above {cap / 1e3:.1f} kN "
                                        f"({lim.line_utilisation:g} x its MBL {m.line_mbl / 1e3:.1f} kN)")
        if delta.size:
            di, dj = float(delta[i]), float(delta[j])
            self.peak_compression = max(self.peak_compression, di)
            self.peak_gap = max(self.peak_gap, -dj)
            if di > m.fender_rated_deflection:
                out += self._exceed("fender_compression", di, m.fender_rated_deflection, t,
                                    f"fender {i} compressed {di:.3f} m beyond its rated deflection "
                                    f"{m.fender_rated_deflection:.3f} m")
            if -dj > lim.fender_gap:
                out += self._exceed("fender_gap", -dj, lim.fender_gap, t,
                                    f"the hull {-dj:.3f} m off fender {j} (tolerance {lim.fender_gap:.3f} m)")
        if grew:                       # a motion's range grew: check them
            for name, value, limit in self.motions():
                if value > limit:
                    unit = UNITS[name]
                    kind = "zero-to-peak" if name == "sway" else "peak-to-peak"
                    out += self._exceed(name, value, limit, t, f"{name} {value:.3f} {unit} {kind} above its "
                                                               f"limit {limit:g} {unit}")
        return out

    def motions(self) -> list[tuple[str, float, float]]:
        """(name, value, limit) of each motion criterion over the window so far (nan before it)."""
        out = []
        for name, i, kind in MOTIONS:
            if self._lo is None:
                v = math.nan
            elif kind == "pp":
                v = float(self._hi[i] - self._lo[i])
            else:
                v = float(max(self._hi[i] - self._ref[i], self._ref[i] - self._lo[i]))
            out.append((name, v, getattr(self.limits, name)))
        return out

    @property
    def ok(self) -> bool:
        return not self.exceeded

    def values(self) -> dict[str, str]:
        """The run's berth figures as diagnostic values (text): peaks, limits and what was exceeded."""
        m, lim = self.mooring, self.limits
        v = {"berth_ok": "true" if self.ok else "false",
             "berth_exceeded": ",".join(e.key for e in self.exceeded),
             "berth_peak_line_utilisation": f"{float(self.peak_tension.max()) / m.line_mbl:.4f}",
             "berth_line_utilisation_limit": f"{lim.line_utilisation:g}",
             "berth_peak_fender_compression": f"{self.peak_compression:.4f}",
             "berth_fender_rated_deflection": f"{m.fender_rated_deflection:g}",
             "berth_peak_fender_gap": f"{self.peak_gap:.4f}",
             "berth_fender_gap_limit": f"{lim.fender_gap:g}"}
        for name, value, limit in self.motions():
            v[f"berth_{name}"] = f"{value:.4f}"
            v[f"berth_{name}_limit"] = f"{limit:g}"
        return v
