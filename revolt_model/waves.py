"""Sea state: wave spectra, a seeded realisation, the elevation and the first-order force phasors.

Plant layer (DESIGN §8, §9): numpy only, no rclpy, nothing of the controllers.

Conventions
-----------
* World frame of DESIGN §2: z up, origin on the calm-water surface.  A wave component
  travels **towards** the direction β (world, rad, from +x counter-clockwise); the
  scenario's ``heading`` is that direction in degrees.
* Elevation of the realisation (m)::

      ζ(x, y, t) = Σ_j a_j cos(ω_j t − k_j (x cos β_j + y sin β_j) + φ_j)

  i.e. the complex amplitude of component j at (x, y) is
  a_j e^{iφ_j} e^{−i k_j (x cos β_j + y sin β_j)} with time factor e^{+iω_j t}.
* Force convention of the hydrodynamic database: for an incident wave
  ζ(t) = Re{a e^{+iωt}} at the body origin's horizontal position the force is
  F(t) = Re{a X(ω, β_rel) e^{+iωt}}, β_rel = β − ψ (the wave direction relative to the
  ship's body +x).  Hence :func:`force_phasors`: F(t) = Re Σ_j c_j e^{iω_j t} with
  c_j = a_j e^{iφ_j} e^{−i k_j (x0 cos β_j + y0 sin β_j)} X(ω_j, β_j − ψ).

Realisation (:meth:`WaveField.realise`)
---------------------------------------
Every random draw comes from one ``numpy.random.SeedSequence(seed)``; its three spawned
children, in this order, give the phases, the frequencies within their bins and the
directions (so the phases of a long-crested sea do not change when spreading is turned on).

* Band: [ω_lo, ω_hi] such that 0.1 % of m0 lies below ω_lo and 0.4 % above ω_hi, i.e.
  the band holds **99.5 % of m0** (:data:`BAND_LOW_TAIL`, :data:`BAND_HIGH_TAIL`); the
  realised Hs is therefore 0.25 % below the spectrum's, on top of the record's own scatter.
  For a PM spectrum that is ω_lo = 0.652 ω_p, ω_hi = 4.20 ω_p (the ω⁻⁵ tail is long and
  carries little force on a 60 m hull; JONSWAP γ = 3.3: 0.663 ω_p, 3.78 ω_p, i.e.
  0.60–3.39 rad/s at Tp = 7 s).
* ``components`` equal bins Δω; in each bin one frequency ω_j drawn uniformly, so the
  frequencies are not commensurate and a record never repeats; amplitude
  a_j = √(2 S(ω_j) Δω) (deterministic amplitudes: the realised variance equals
  Σ a_j²/2 without the Rayleigh scatter of random amplitudes); phase φ_j uniform in
  [0, 2π).
* Directions: long-crested (every β_j = heading) when ``spreading`` = 0; otherwise one
  direction per component drawn from the cos-2s distribution
  D(θ) ∝ cos^{2s}((θ − β̄)/2), |θ − β̄| ≤ π, exactly (sin²((θ − β̄)/2) ~ Beta(½, s + ½),
  a random sign).  Its mean resultant length is s/(s + 1), the circular spread
  σ = √(2/(s + 1)) rad.
* Wave number: deep water k = ω²/g; with ``depth`` h the root of ω² = g k tanh(k h).
* Regular waves: one component, a = H/2 = hs/2, ω = 2π/tp, φ = 0 (ζ(0, 0, 0) = a),
  β = heading; the seed draws nothing.

The number of components (default 200) is justified in ``tests/test_waves.py``
(``test_components_convergence``): the seed-to-seed scatter of a lightly damped resonant
response's variance, and of a 30-minute record's Hs, against the number of components.

>>> ss = SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=90.0, seed=1)
>>> field = WaveField.realise(ss)
>>> zeta = field.elevation(0.0, 0.0, np.arange(0.0, 60.0, 0.02))
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

#: Spectrum names of the scenario's ``sea_state.spectrum``.
SPECTRA = ("jonswap", "pm", "regular", "none")
#: Fractions of m0 left out of the realised band below ω_lo and above ω_hi.
BAND_LOW_TAIL = 0.001
BAND_HIGH_TAIL = 0.004
#: Gravity (m/s²) when the caller gives none: the plant's ``environment.gravity`` (model.yaml, F.1).
GRAVITY = 9.81
#: JONSWAP spectral width σ below and above the peak (DNV-RP-C205 §3.5.5.3).
SIGMA_LOW, SIGMA_HIGH = 0.07, 0.09
#: Smallest peak period accepted (s): below 1 s the waves are ripples (λ < 1.6 m), not a sea state.
TP_MIN = 1.0
#: Longest peak period accepted (s): the hull's BEM database (``params/revolt_hydro.npz``) starts
#: at ω = 0.1 rad/s (62.8 s) and holds the wave loads at that value below it, so a sea peaking
#: beyond 60 s would be loaded by a held value, not by the hull's response (a wind sea or swell
#: peaks well inside this).
TP_MAX = 60.0
#: Most wave components accepted: each costs ~50 ns of every plant tick on this 2-core machine
#: (0.12 ms a tick at 200, 0.94 ms at 20 000, 5 ms at 10^5 measured), so 20 000, a hundred times
#: what converges (tests/test_waves.py, test_components_convergence), keeps a tick under 1 ms, a
#: twentieth of real time's 20 ms; 10^12 would need 8 TB for each of its arrays.
COMPONENTS_MAX = 20_000
#: Largest seed accepted: a seed travels to the simulator as a ROS 2 integer parameter
#: (``wave_seed``; rcl_interfaces/ParameterValue's integer_value is an int64).
SEED_MAX = 2 ** 63 - 1

_KEYS = ("spectrum", "hs", "tp", "gamma", "heading", "spreading", "components", "seed", "depth")
_REQUIRED = ("spectrum", "hs", "tp")


class SeaStateError(ValueError):
    """A ``sea_state`` block (or an override of it) is malformed; the message names the key
    and where it came from (the scenario file, the command line)."""


# --- spectra --------------------------------------------------------------------------------

def _omega(omega) -> np.ndarray:
    return np.asarray(omega, dtype=float)


def pierson_moskowitz(omega, hs: float, tp: float) -> np.ndarray:
    """Pierson–Moskowitz spectrum S(ω) (m² s/rad), DNV-RP-C205 eq. 3.5.5.2::

        S(ω) = 5/16 Hs² ω_p⁴ ω⁻⁵ exp(−5/4 (ω/ω_p)⁻⁴),  ω_p = 2π/Tp

    (0 for ω ≤ 0).  Its m0 is exactly Hs²/16.

    Parameters
    ----------
    omega : array_like
        Circular frequency (rad/s).
    hs : float
        Significant wave height (m).
    tp : float
        Peak period (s).
    """
    w = _omega(omega)
    wp = 2.0 * math.pi / tp
    out = np.zeros_like(w)
    pos = w > 0.0
    wr = w[pos] / wp
    out[pos] = 5.0 / 16.0 * hs * hs / wp * wr ** -5 * np.exp(-1.25 * wr ** -4)
    return out


def jonswap_normalisation(gamma: float) -> float:
    """A_γ = 1 − 0.287 ln γ (DNV-RP-C205 eq. 3.5.5.5): makes m0 ≈ Hs²/16, an approximation:
    m0 16/Hs² = 0.998 (γ = 2), 1.0024 (3.3), 1.0000 (5), 0.9825 (7), 0.931 (10); see tests."""
    return 1.0 - 0.287 * math.log(gamma)


def jonswap(omega, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectrum S(ω) (m² s/rad), DNV-RP-C205 eq. 3.5.5.4::

        S_J(ω) = A_γ S_PM(ω) γ^exp(−½ ((ω − ω_p)/(σ ω_p))²)

    with A_γ = 1 − 0.287 ln γ and σ = 0.07 (ω ≤ ω_p) or 0.09 (ω > ω_p).  γ = 1 is
    Pierson–Moskowitz."""
    w = _omega(omega)
    wp = 2.0 * math.pi / tp
    sigma = np.where(w <= wp, SIGMA_LOW, SIGMA_HIGH)
    peak = gamma ** np.exp(-0.5 * ((w - wp) / (sigma * wp)) ** 2)
    return jonswap_normalisation(gamma) * pierson_moskowitz(w, hs, tp) * peak


# --- the scenario's sea_state block ---------------------------------------------------------

def _number(d: Mapping, key: str, where: str, default=None) -> float:
    v = d.get(key, default)
    if v is None:
        raise SeaStateError(f"{where}: sea_state: '{key}' is missing")
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise SeaStateError(f"{where}: sea_state: '{key}' must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise SeaStateError(f"{where}: sea_state: '{key}' must be finite, got {v!r}")
    return v


def _integer(d: Mapping, key: str, where: str, default: int, minimum: int, maximum: int) -> int:
    v = d.get(key, default)
    ok = isinstance(v, (int, np.integer)) and not isinstance(v, bool)
    if isinstance(v, float) and v.is_integer():     # 200.0 from a ROS double parameter
        v, ok = int(v), True
    if not ok:
        raise SeaStateError(f"{where}: sea_state: '{key}' must be an integer, got {v!r}")
    if v < minimum:
        raise SeaStateError(f"{where}: sea_state: '{key}' must be >= {minimum}, got {v!r}")
    if v > maximum:
        raise SeaStateError(f"{where}: sea_state: '{key}' must be <= {maximum}, got {v!r}")
    return int(v)


def _validated(d: Mapping[str, Any], source: str) -> dict:
    """The checked, normalised fields of a ``sea_state`` mapping (see :meth:`SeaState.from_mapping`)."""
    if not isinstance(d, Mapping):
        raise SeaStateError(f"{source}: sea_state must be a mapping, got {d!r}")
    unknown = sorted(str(k) for k in d if k not in _KEYS)
    if unknown:
        raise SeaStateError(f"{source}: sea_state: unknown key(s) {', '.join(unknown)} (known: {', '.join(_KEYS)})")
    spectrum = d.get("spectrum")
    if spectrum is None:
        raise SeaStateError(f"{source}: sea_state: 'spectrum' is missing (one of {', '.join(SPECTRA)})")
    if spectrum not in SPECTRA:
        raise SeaStateError(f"{source}: sea_state: 'spectrum' must be one of {', '.join(SPECTRA)}, got {spectrum!r}")
    if spectrum == "none":
        return {"spectrum": "none"}
    hs = _number(d, "hs", source)
    if hs < 0.0:
        raise SeaStateError(f"{source}: sea_state: 'hs' must be >= 0 m, got {hs!r}")
    tp = _number(d, "tp", source)
    if tp < TP_MIN:
        raise SeaStateError(f"{source}: sea_state: 'tp' must be >= {TP_MIN:g} s, got {tp!r}")
    if tp > TP_MAX:
        raise SeaStateError(f"{source}: sea_state: 'tp' must be <= {TP_MAX:g} s, got {tp!r}")
    gamma = _number(d, "gamma", source, 3.3)
    if gamma < 1.0:
        raise SeaStateError(f"{source}: sea_state: 'gamma' must be >= 1, got {gamma!r}")
    heading = _number(d, "heading", source, 90.0)
    spreading = _number(d, "spreading", source, 0.0)
    if spreading < 0.0:
        raise SeaStateError(f"{source}: sea_state: 'spreading' must be >= 0, got {spreading!r}")
    if spectrum == "regular" and spreading != 0.0:
        raise SeaStateError(f"{source}: sea_state: 'spreading' must be 0 for a regular wave, got {spreading!r}")
    components = _integer(d, "components", source, 200, 1, COMPONENTS_MAX)
    seed = _integer(d, "seed", source, 1, 0, SEED_MAX)
    depth = d.get("depth")
    if depth is not None:
        depth = _number(d, "depth", source)
        if not depth > 0.0:
            raise SeaStateError(f"{source}: sea_state: 'depth' must be > 0 m (omit it for deep water), got {depth!r}")
    return dict(spectrum=str(spectrum), hs=hs, tp=tp, gamma=gamma, heading=heading, spreading=spreading,
                components=components, seed=seed, depth=depth)


@dataclass(frozen=True)
class SeaState:
    """The DESIGN §9 ``sea_state:`` block.

    Attributes
    ----------
    spectrum : str
        ``jonswap`` | ``pm`` | ``regular`` | ``none``.
    hs : float
        m, significant wave height 4√m0 (regular: the wave height H = 2a).
    tp : float
        s, peak period (regular: the period).
    gamma : float
        JONSWAP peak enhancement (−, ≥ 1; ignored by the others).
    heading : float
        deg, direction the waves travel TOWARDS, world frame, from +x counter-clockwise.
    spreading : float
        cos-2s exponent s (−); 0 = long-crested.
    components : int
        number of wave components (regular: always one).
    seed : int
        ≥ 0; every random draw of the realisation derives from it.
    depth : float or None
        m, water depth; None = deep water.
    """

    spectrum: str = "jonswap"
    hs: float = 1.0
    tp: float = 7.0
    gamma: float = 3.3
    heading: float = 90.0
    spreading: float = 0.0
    components: int = 200
    seed: int = 1
    depth: float | None = None

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any], source: str = "<sea_state>") -> "SeaState":
        """Validate a ``sea_state`` mapping (from a scenario file, ``source`` names it).

        Required: ``spectrum``, and ``hs``, ``tp`` unless the spectrum is ``none``.
        Defaults: gamma 3.3, heading 90, spreading 0, components 200, seed 1, depth deep.
        Raises :class:`SeaStateError` (a ``ValueError``) naming the key and ``source``:
        an unknown key or spectrum, a value that is not a number, Hs < 0, Tp < 1 s or
        > :data:`TP_MAX`, γ < 1, spreading < 0 (or > 0 for regular waves), components < 1 or
        > :data:`COMPONENTS_MAX`, a seed that is not an integer in [0, :data:`SEED_MAX`],
        depth ≤ 0."""
        return cls(**_validated(d, source))

    def __post_init__(self):
        """A sea state built directly (``SeaState(hs=...)``) is checked as a block is; its
        numbers become floats and ints."""
        d = dataclasses.asdict(self)
        if d["depth"] is None:
            del d["depth"]
        for key, value in _validated(d, f"SeaState({self.spectrum!r}, ...)").items():
            object.__setattr__(self, key, value)

    def as_mapping(self) -> dict:
        """The block as a plain mapping (``from_mapping`` of it is this sea state)."""
        d = dataclasses.asdict(self)
        if d["depth"] is None:
            del d["depth"]
        return d

    @property
    def omega_peak(self) -> float:
        """ω_p = 2π/Tp (rad/s)."""
        return 2.0 * math.pi / self.tp

    @property
    def direction(self) -> float:
        """Mean wave direction (rad, towards, world)."""
        return math.radians(self.heading)

    def density(self, omega) -> np.ndarray:
        """S(ω) (m² s/rad) of an irregular sea (``jonswap``, ``pm``); ValueError otherwise."""
        if self.spectrum == "jonswap":
            return jonswap(omega, self.hs, self.tp, self.gamma)
        if self.spectrum == "pm":
            return pierson_moskowitz(omega, self.hs, self.tp)
        raise ValueError(f"a '{self.spectrum}' sea has no spectral density")


# --- moments and the band --------------------------------------------------------------------

#: The numerically integrated part of the spectrum, in units of ω_p: outside it the JONSWAP
#: peak factor is 1 to double precision (γ^exp(−50) at 0.3 ω_p, γ^exp(−1540) at 6 ω_p), so
#: the tails are A_γ times the PM tails, which have closed forms.
_INNER = (0.3, 6.0)
_INNER_POINTS = 57001


def _pm_cdf_fraction(x) -> np.ndarray:
    """Fraction of a PM spectrum's m0 below ω = x ω_p: exp(−5/4 x⁻⁴)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", over="ignore"):
        return np.where(x > 0.0, np.exp(-1.25 * np.where(x > 0.0, x, 1.0) ** -4), 0.0)


def _cumulative(ss: SeaState) -> tuple[np.ndarray, np.ndarray]:
    """(ω grid over the inner band, m0 below each ω) for an irregular sea."""
    wp = ss.omega_peak
    x = np.linspace(_INNER[0], _INNER[1], _INNER_POINTS)
    w = x * wp
    s = ss.density(w)
    scale = ss.hs ** 2 / 16.0 * (jonswap_normalisation(ss.gamma) if ss.spectrum == "jonswap" else 1.0)
    below = scale * float(_pm_cdf_fraction(_INNER[0]))
    inner = np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(w))))
    return w, below + inner


def _m0_tail_above(ss: SeaState) -> float:
    scale = ss.hs ** 2 / 16.0 * (jonswap_normalisation(ss.gamma) if ss.spectrum == "jonswap" else 1.0)
    return scale * (1.0 - float(_pm_cdf_fraction(_INNER[1])))


def spectral_moment(ss: SeaState, n: int = 0) -> float:
    """m_n = ∫ ω^n S(ω) dω of the sea state's spectrum (m² (rad/s)^n).

    m0: the inner band 0.3–6 ω_p by the trapezoidal rule on 57001 points (10⁻⁴ ω_p apart,
    700 per JONSWAP σ) plus the closed-form PM tails scaled by A_γ.  Other moments: the trapezoidal rule
    over 0.2–20 ω_p.  Regular waves: m_n = a²/2 ω^n."""
    if ss.spectrum == "none":
        return 0.0
    if ss.spectrum == "regular":
        return 0.5 * (0.5 * ss.hs) ** 2 * ss.omega_peak ** n
    if n == 0:
        _, cdf = _cumulative(ss)
        return float(cdf[-1] + _m0_tail_above(ss))
    w = np.linspace(0.2, 20.0, 200001) * ss.omega_peak
    f = w ** n * ss.density(w)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(w)))


def frequency_band(ss: SeaState, low_tail: float = BAND_LOW_TAIL, high_tail: float = BAND_HIGH_TAIL) -> tuple[float, float]:
    """(ω_lo, ω_hi) (rad/s) with ``low_tail`` of m0 below ω_lo and ``high_tail`` above ω_hi
    (independent of Hs: a calm Hs = 0 sea gets the band of Hs = 1 m and zero amplitudes)."""
    unit = dataclasses.replace(ss, hs=1.0)
    w, cdf = _cumulative(unit)
    m0 = cdf[-1] + _m0_tail_above(unit)
    frac = cdf / m0
    if not (frac[0] < low_tail and frac[-1] > 1.0 - high_tail):
        raise ValueError(f"tails {low_tail}, {high_tail} outside the integrated band")
    return float(np.interp(low_tail, frac, w)), float(np.interp(1.0 - high_tail, frac, w))


# --- dispersion ------------------------------------------------------------------------------

def wave_number(omega, depth: float | None = None, g: float = GRAVITY) -> np.ndarray:
    """k (rad/m) of ω (rad/s): deep water k = ω²/g; depth h: the root of ω² = g k tanh(k h)
    (Newton from the deep/shallow blend, to 1e-14 relative)."""
    w = np.asarray(omega, dtype=float)
    k0 = w * w / g
    if depth is None:
        return k0
    h = float(depth)
    k = np.where(k0 * h > 1.0, k0, w / np.sqrt(g * h))        # deep or shallow start
    k = np.maximum(k, k0)                                      # k ≥ ω²/g always (tanh ≤ 1)
    for _ in range(50):
        t = np.tanh(k * h)
        f = g * k * t - w * w
        df = g * t + g * k * h * (1.0 - t * t)
        step = np.divide(f, df, out=np.zeros_like(k), where=df > 0)
        k = k - step
        if np.all(np.abs(step) <= 1e-14 * np.maximum(k, 1e-300)):
            break
    return k


# --- the realisation -------------------------------------------------------------------------

def _cos2s_directions(rng: np.random.Generator, n: int, mean: float, s: float) -> np.ndarray:
    """n directions (rad) from D(θ) ∝ cos^{2s}((θ − mean)/2): sin²(α) ~ Beta(½, s + ½) with
    α = (θ − mean)/2 ∈ [−π/2, π/2] (the density of sin α is ∝ (1 − t²)^{s − ½})."""
    b = rng.beta(0.5, s + 0.5, size=n)
    sign = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    return mean + 2.0 * np.arcsin(sign * np.sqrt(b))


def _contiguous(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class WaveField:
    """One realisation of a sea state: the components' arrays (each contiguous float64, shape (n,)).

    Attributes
    ----------
    sea_state : SeaState
    omega : ndarray
        rad/s, circular frequencies ω_j.
    k : ndarray
        rad/m, wave numbers k_j.
    direction : ndarray
        rad, β_j: direction each component travels towards, world frame.
    amplitude : ndarray
        m, a_j.
    phase : ndarray
        rad, φ_j.
    d_omega : float
        rad/s, the bin width Δω (0 for a regular wave).
    gravity : float
        m/s² used by the dispersion relation.
    """

    sea_state: SeaState
    omega: np.ndarray
    k: np.ndarray
    direction: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    d_omega: float = 0.0
    gravity: float = GRAVITY
    _kx: np.ndarray = field(init=False, repr=False)     # k_j cos β_j (rad/m)
    _ky: np.ndarray = field(init=False, repr=False)     # k_j sin β_j (rad/m)

    def __post_init__(self):
        arrays = {name: _contiguous(getattr(self, name)) for name in ("omega", "k", "direction", "amplitude", "phase")}
        shapes = {a.shape for a in arrays.values()}
        if len(shapes) != 1 or len(next(iter(shapes))) != 1:
            raise ValueError(f"WaveField arrays must share one shape (n,), got {sorted(shapes)}")
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "_kx", self.k * np.cos(self.direction))
        object.__setattr__(self, "_ky", self.k * np.sin(self.direction))

    @classmethod
    def realise(cls, sea_state: SeaState, *, g: float = GRAVITY) -> "WaveField":
        """The seeded realisation of ``sea_state`` (see the module docstring); ``g`` (m/s²)
        for the dispersion relation (pass the plant's ``environment.gravity``)."""
        ss = sea_state
        if ss.spectrum == "none":
            e = np.zeros(0)
            return cls(ss, e, e, e, e, e, 0.0, g)
        if ss.spectrum == "regular":
            w = np.array([ss.omega_peak])
            return cls(ss, _contiguous(w), _contiguous(wave_number(w, ss.depth, g)), _contiguous([ss.direction]),
                       _contiguous([0.5 * ss.hs]), _contiguous([0.0]), 0.0, g)
        phase_seq, freq_seq, dir_seq = np.random.SeedSequence(ss.seed).spawn(3)
        n = ss.components
        lo, hi = frequency_band(ss)
        dw = (hi - lo) / n
        w = lo + dw * (np.arange(n) + np.random.default_rng(freq_seq).random(n))
        a = np.sqrt(2.0 * ss.density(w) * dw)
        phi = 2.0 * math.pi * np.random.default_rng(phase_seq).random(n)
        if ss.spreading == 0.0:
            beta = np.full(n, ss.direction)
        else:
            beta = _cos2s_directions(np.random.default_rng(dir_seq), n, ss.direction, ss.spreading)
        return cls(ss, _contiguous(w), _contiguous(wave_number(w, ss.depth, g)), _contiguous(beta), _contiguous(a),
                   _contiguous(phi), float(dw), g)

    @property
    def n(self) -> int:
        """Number of components."""
        return int(self.omega.shape[0])

    @property
    def m0(self) -> float:
        """m², variance of the realised elevation, Σ a_j²/2 (the long-record limit)."""
        return float(0.5 * np.sum(self.amplitude ** 2))

    @property
    def hs(self) -> float:
        """m, 4√m0 of the realisation (regular: H = 2a)."""
        if self.sea_state.spectrum == "regular":
            return float(2.0 * self.amplitude[0])
        return 4.0 * math.sqrt(self.m0)

    def elevation(self, x, y, t) -> np.ndarray:
        """ζ (m) at world (x, y) (m) and time t (s), broadcast against each other::

            ζ = Σ_j a_j cos(ω_j t − k_j (x cos β_j + y sin β_j) + φ_j)

        Returns an array of the broadcast shape; a float for three scalars (the per-tick
        probe: ~10 µs for 200 components; the array path sums in another order, so the two
        can differ by round-off, ~1e-16 m)."""
        if np.ndim(x) == 0 and np.ndim(y) == 0 and np.ndim(t) == 0:
            arg = self.omega * float(t)
            arg -= self._kx * float(x)
            arg -= self._ky * float(y)
            arg += self.phase
            np.cos(arg, out=arg)
            return float(arg @ self.amplitude)
        x, y, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(t, float))
        shape = x.shape
        x, y, t = x.ravel(), y.ravel(), t.ravel()
        out = np.zeros(x.shape[0])
        if self.n == 0:
            return out.reshape(shape)
        chunk = max(1, (1 << 18) // self.n)      # rows per chunk: ≤ 2 MB of phases at a time
        for i in range(0, x.shape[0], chunk):
            s = slice(i, i + chunk)
            arg = np.outer(t[s], self.omega) - np.outer(x[s], self._kx) - np.outer(y[s], self._ky) + self.phase
            out[s] = np.cos(arg) @ self.amplitude
        return out.reshape(shape)

    def elevation_grid(self, xs, ys, t: float) -> np.ndarray:
        """ζ (m) on the world-aligned grid xs × ys (m, 1-d) at time t (s), shape
        (len(xs), len(ys)): the sum of :meth:`elevation` factored as
        Re Σ_j a_j e^{i(ω_j t + φ_j)} e^{−i k_j cos β_j x} e^{−i k_j sin β_j y} (2 n (len(xs) +
        len(ys)) complex exponentials instead of n len(xs) len(ys) cosines; equal to
        :meth:`elevation` to round-off, ~1e-15 m)."""
        xs, ys = np.asarray(xs, float), np.asarray(ys, float)
        if self.n == 0:
            return np.zeros((xs.size, ys.size))
        a = self.amplitude * np.exp(1j * (self.omega * float(t) + self.phase))
        ex = np.exp(-1j * np.multiply.outer(xs, self._kx))
        ey = np.exp(-1j * np.multiply.outer(ys, self._ky))
        return np.real((ex * a) @ ey.T)

    def complex_amplitudes(self, x0: float = 0.0, y0: float = 0.0) -> np.ndarray:
        """A_j = a_j e^{iφ_j} e^{−i k_j (x0 cos β_j + y0 sin β_j)} (m, complex, (n,)):
        ζ(x0, y0, t) = Re Σ_j A_j e^{iω_j t}."""
        return self.amplitude * np.exp(1j * (self.phase - self.k * (x0 * np.cos(self.direction)
                                                                     + y0 * np.sin(self.direction))))


def relative_direction(beta, ship_yaw: float) -> np.ndarray:
    """β − ψ wrapped to [0, 2π) (rad): the wave direction relative to the ship's body +x."""
    return np.mod(np.asarray(beta, float) - float(ship_yaw), 2.0 * math.pi)


def force_phasors(field: WaveField, excitation: Callable[[np.ndarray, np.ndarray], np.ndarray],
                  ship_yaw: float, x0: float, y0: float) -> np.ndarray:
    """First-order wave-force phasors c_j (complex, (n, 6)) of a ship at world (x0, y0) (m)
    with yaw ψ = ``ship_yaw`` (rad)::

        F(t) = Re Σ_j c_j e^{iω_j t},
        c_j = a_j e^{iφ_j} e^{−i k_j (x0 cos β_j + y0 sin β_j)} X(ω_j, β_j − ψ)

    ``excitation(omega, beta_rel)``: arrays (n,) of rad/s and rad (β_rel in [0, 2π), see
    :func:`relative_direction`) -> X, complex (n, 6), the force (N, N m, in the axes the
    database gives) per metre of wave amplitude.  See :func:`phasor_sum` for F(t)."""
    x = np.asarray(excitation(field.omega, relative_direction(field.direction, ship_yaw)))
    if x.shape != (field.n, 6):
        raise ValueError(f"excitation must return shape ({field.n}, 6), got {x.shape}")
    return np.ascontiguousarray(field.complex_amplitudes(x0, y0)[:, None] * x, dtype=np.complex128)


def phasor_sum(c: np.ndarray, omega: np.ndarray, t) -> np.ndarray:
    """Re Σ_j c_j e^{iω_j t}: (6,) for a scalar t, (len(t), 6) for an array."""
    t = np.asarray(t, float)
    e = np.exp(1j * np.multiply.outer(t, omega))
    return np.real(e @ c)
