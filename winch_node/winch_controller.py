"""Wire-length control with heave compensation (thesis §6.4, Fig. 21, §7.8.1, app. N.3–N.4).

Reference (all lengths are the unstretched wire length L, m; payout L̇ > 0 lowers):

    L_ref(t) = x_d(t) + Δz_tip(t),   Δz_tip = z_tip(t) − z_tip(t_0)

x_d is the reference filter's output from the length at t_0 (wire control switched on)
towards the target length; Δz_tip is the heave compensation: when the crane tip rises by Δz
the winch pays out Δz more, so the spreader stays put in the world.  (Strictly it pays out
Δz / (1 + m g / EA) of *unstretched* wire, since the paid-out wire stretches too; pass
``static_stretch`` = m g / EA to include that 2 % correction.)  The target length must be
computed from the tip height *measured* at :meth:`start` (that is the height Δz_tip is
measured from), e.g. :func:`wire_length_for_landing` of that height.  The thesis fed the
ship's heave here and blamed the residual on pitch (§8.4.2); the measured tip height (world,
``/crane/tip``) already contains heave, roll and pitch at the tip.  The payout rate command
is the app. N.4 PID on e = L_ref − L.
"""
from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass
from pathlib import Path

from control_common.pid import PID, PIDGains
from revolt_model.parameters import load_dataclasses

from .reference_filter import ReferenceFilter, ReferenceFilterParams

DEFAULT_WINCH_FILE = Path(__file__).resolve().parent / "params" / "winch.yaml"

HEAVE_MODES = ("tip", "none")


@dataclass(frozen=True)
class HeaveCompensationParams:
    mode: str  # "tip" (compensate the measured tip height) or "none"

    def __post_init__(self):
        if self.mode not in HEAVE_MODES:
            raise ValueError(f"heave_compensation.mode must be one of {', '.join(HEAVE_MODES)}, got {self.mode!r}")


@dataclass(frozen=True)
class LandingParams:
    slack: float  # m, wire paid out beyond the unloaded length at touchdown (0 = stop at first contact)

    def __post_init__(self):
        if not (math.isfinite(self.slack) and self.slack >= 0.0):
            raise ValueError(f"landing.slack must be >= 0 m, got {self.slack!r}")


@dataclass(frozen=True)
class FeedforwardParams:
    rate: str  # "off" (thesis: the PID alone) or "on": add the reference's own rate to the command

    def __post_init__(self):
        if self.rate not in ("off", "on"):
            raise ValueError(f"feedforward.rate must be 'off' or 'on', got {self.rate!r}")


@dataclass(frozen=True)
class WinchControlParams:
    reference_filter: ReferenceFilterParams
    winch_pid: PIDGains
    heave_compensation: HeaveCompensationParams
    landing: LandingParams
    feedforward: FeedforwardParams
    provenance: dict | None = dataclasses.field(default=None, compare=False, repr=False)


def load_winch_params(path: str | Path | None = None) -> WinchControlParams:
    """Defaults from ``winch.yaml``, optionally overlaid with the YAML file at ``path``."""
    objects, provenance = load_dataclasses(DEFAULT_WINCH_FILE, {
        "reference_filter": ReferenceFilterParams, "winch_pid": PIDGains,
        "heave_compensation": HeaveCompensationParams, "landing": LandingParams,
        "feedforward": FeedforwardParams}, path)
    return WinchControlParams(**objects, provenance=provenance)


def _finite(v, name: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {v!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return x


def wire_bounce_period(wire_length: float, mass: float, EA: float) -> float:
    """s, the hanging load's vertical bounce on the elastic wire: 2π √(m L / EA) (a mass ``mass``
    kg on ``wire_length`` m of wire of axial stiffness ``EA`` N)."""
    L, m, EA = _finite(wire_length, "wire length"), _finite(mass, "hook mass"), _finite(EA, "wire axial stiffness EA")
    if not (L > 0.0 and m > 0.0 and EA > 0.0):
        raise ValueError(f"need wire length > 0 m ({L}), hook mass > 0 kg ({m}), EA > 0 N ({EA})")
    return 2.0 * math.pi * math.sqrt(m * L / EA)


def wire_length_for_landing(z_tip: float, z_container_top: float, spreader_height: float,
                            spreader_mass: float, EA: float, gravity: float) -> float:
    """Unstretched wire length L (m) that puts the spreader's bottom on the container top.

    The wire runs from the tip to the spreader's CoG, at half its height (as in the plant
    model), so the stretched length must equal the distance
    D = z_tip − z_container_top − spreader_height / 2.  Hanging still, the wire carries
    m g and stretches by m g L / EA, hence L (1 + m g / EA) = D.

    Parameters: heights in m (world), mass kg, EA N (wire axial stiffness), gravity m/s².
    Raises ``ValueError`` if the tip is not above the landed spreader's attachment point.
    """
    z_tip = _finite(z_tip, "tip height")
    z_top = _finite(z_container_top, "container top height")
    h_s = _finite(spreader_height, "spreader height")
    m = _finite(spreader_mass, "spreader mass")
    EA = _finite(EA, "wire axial stiffness EA")
    g = _finite(gravity, "gravity")
    if h_s < 0.0 or m < 0.0 or not EA > 0.0 or g < 0.0:
        raise ValueError(f"need spreader height ≥ 0 m ({h_s}), mass ≥ 0 kg ({m}), EA > 0 N ({EA}), g ≥ 0 ({g})")
    D = z_tip - z_top - 0.5 * h_s
    if not D > 0.0:
        raise ValueError(f"crane tip at z = {z_tip:.3f} m is not above the landed spreader's wire "
                         f"attachment at z = {z_top + 0.5 * h_s:.3f} m (container top {z_top:.3f} m + half the "
                         f"spreader height); no wire length can land the spreader")
    return D / (1.0 + m * g / EA)


def wire_length_to_set_down(z_tip: float, z_container_top: float, spreader_height: float, slack: float) -> float:
    """Unstretched wire length (m) that sets the spreader down on the container: the distance
    D = z_tip − z_top − h/2 from the tip to the landed spreader's CoG (at that length the
    wire is unloaded) plus ``slack`` m, so that the container carries the whole weight.

    :func:`wire_length_for_landing` is the length at which the spreader *touches* with the
    wire still carrying m g; the set-down length is longer by the static stretch.
    """
    D = _finite(z_tip, "tip height") - _finite(z_container_top, "container top height") - 0.5 * _finite(spreader_height, "spreader height")
    if not D > 0.0:
        raise ValueError(f"crane tip at z = {z_tip:.3f} m is not above the landed spreader's wire attachment "
                         f"at z = {z_container_top + 0.5 * spreader_height:.3f} m")
    if not (math.isfinite(slack) and slack >= 0.0):
        raise ValueError(f"landing slack must be >= 0 m, got {slack!r}")
    return D + slack


@dataclass(frozen=True)
class WinchCommand:
    """One winch-controller sample (for the command and for the bag)."""
    payout_rate: float      # m/s, L̇ command (positive lowers)
    length_reference: float  # m, L_ref = x_d + Δz_tip
    filtered_length: float  # m, x_d from the reference filter
    heave_offset: float     # m, Δz_tip / (1 + m g/EA) added to the reference (0 without compensation)
    error: float            # m, L_ref − L
    feedforward: float      # m/s, the reference filter's rate fed forward (0 unless feedforward.rate is on)
    feedback: float         # m/s, the winch PID's output on L_ref − L (L_ref holds the heave offset)
    heave_feedforward: float  # m/s, the heave offset's rate fed forward (0 unless feedforward.rate is on)
    # payout_rate = feedforward + feedback + heave_feedforward


#: s, the constant-speed reference reaches its speed in this time (project choice: a step in payout
#: speed would jerk the elastic wire; 0.5 s is a fifth of the loaded wire's ~2.4 s bounce period)
RAMP_TIME = 0.5


class WinchController:
    """Reference filter + heave compensation + winch PID; call :meth:`start` then :meth:`update`.

    ``heave_compensation`` (bool) overrides ``params.heave_compensation.mode`` and can be
    changed between samples.  ``static_stretch`` = m g / EA (-) of the hanging load
    converts the tip rise into unstretched wire (0 neglects the stretch).
    """

    def __init__(self, params: WinchControlParams, dt: float, *, heave_compensation: bool | None = None,
                 static_stretch: float = 0.0):
        self.params = params
        self.dt = float(dt)
        self.filter = ReferenceFilter(params.reference_filter, dt)
        self.pid = PID(params.winch_pid, dt)
        self.heave_compensation = (params.heave_compensation.mode == "tip") if heave_compensation is None \
            else bool(heave_compensation)
        self.static_stretch = _finite(static_stretch, "static stretch m g / EA")
        if self.static_stretch < 0.0:
            raise ValueError(f"static stretch m g / EA must be ≥ 0, got {self.static_stretch}")
        self._z_tip0: float | None = None
        self._z_target0: float | None = None
        self.target_length: float | None = None
        self.speed: float | None = None          # m/s, the ramp's speed (None: the reference filter)
        self.stop_time = RAMP_TIME               # s, the ramp's constant-deceleration stop
        self._ramp = (0.0, 0.0)                  # (x m, v m/s) of the constant-speed reference

    @property
    def started(self) -> bool:
        return self._z_tip0 is not None

    def start(self, wire_length: float, tip_z: float, target_length: float, *, target_z: float | None = None,
              speed: float | None = None, stop_time: float | None = None) -> None:
        """Begin wire control: filter from the current length, tip height latched (m).

        ``target_z`` (m, world): the height of a target that moves (a point of the deck), latched
        too: the heave compensation then adds the tip's rise *relative to it*, so the spreader
        keeps its distance from the deck instead of its height in the world.  ``speed`` (m/s,
        > 0): instead of the reference filter, the reference moves from the present length
        towards the target length at this speed (reached within RAMP_TIME s, and stopping on it):
        a landing's final drop and a lift-off, whose speed is what matters.  ``stop_time`` (s,
        ≥ RAMP_TIME): the ramp slows to a stop on the target length at a constant deceleration
        over this long; given the loaded wire's bounce period it leaves the load no bounce (a
        velocity change spread evenly over one natural period of an undamped spring and mass
        excites no residual oscillation), where the 0.5 s start would snatch the wire when a
        hoist ends."""
        L = _finite(wire_length, "wire length")
        self._z_tip0 = _finite(tip_z, "tip height")
        self._z_target0 = None if target_z is None else _finite(target_z, "target height")
        if speed is not None and not (math.isfinite(speed) and speed > 0.0):
            raise ValueError(f"winch ramp speed must be > 0 m/s, got {speed!r}")
        self.speed = None if speed is None else float(speed)
        if stop_time is not None and not (math.isfinite(stop_time) and stop_time > 0.0):
            raise ValueError(f"winch ramp stop time must be > 0 s, got {stop_time!r}")
        self.stop_time = RAMP_TIME if stop_time is None else max(RAMP_TIME, float(stop_time))
        self._ramp = (L, 0.0)
        self.set_target(target_length)
        self.filter.reset(L)
        self.pid.reset(error=0.0)
        self._dz_prev = None

    def set_target(self, target_length: float) -> None:
        """New target wire length η_r (m, > 0)."""
        Lt = _finite(target_length, "target wire length")
        if not Lt > 0.0:
            raise ValueError(f"target wire length must be positive, got {Lt} m")
        self.target_length = Lt

    def _ramp_step(self) -> tuple[float, float]:
        """The constant-speed reference (x m, v m/s) at this sample; then advanced by dt: its speed
        ramps to ±``speed`` in RAMP_TIME s and back to zero so as to stop on the target length."""
        x, v = self._ramp
        out = (x, v)
        a_start, a_stop = self.speed / RAMP_TIME, self.speed / self.stop_time
        gap = self.target_length - x
        want = math.copysign(min(self.speed, math.sqrt(2.0 * a_stop * abs(gap))), gap)
        a_max = a_start if abs(want) > abs(v) and want * v >= 0.0 else a_stop     # speeding up or slowing down
        v = v + max(-a_max * self.dt, min(a_max * self.dt, want - v))
        x = x + v * self.dt
        if (x - self.target_length) * gap > 0.0:          # past the target: on it, stopped
            x, v = self.target_length, 0.0
        self._ramp = (x, v)
        return out

    def update(self, wire_length: float, tip_z: float, target_z: float | None = None) -> WinchCommand:
        """One sample from the measured unstretched wire length and tip height (m), and the
        moving target's height (m, world; read only if :meth:`start` latched one)."""
        if not self.started:
            raise ValueError("WinchController.update called before start(wire_length, tip_z, target_length)")
        L = _finite(wire_length, "wire length")
        z = _finite(tip_z, "tip height")
        if self.speed is None:
            x_d, v_d, _ = self.filter.update(self.target_length)
        else:
            x_d, v_d = self._ramp_step()
        rise = z - self._z_tip0
        if self._z_target0 is not None and target_z is not None:
            rise -= _finite(target_z, "target height") - self._z_target0     # relative to the deck point
        dz = rise / (1.0 + self.static_stretch) if self.heave_compensation else 0.0
        L_ref = x_d + dz
        u_fb = self.pid.update(L_ref, L)
        u, ff, dz_rate = u_fb, 0.0, 0.0
        if self.params.feedforward.rate == "on":
            # the winch is a velocity source: feed the reference's rate forward (filter rate +
            # the tip's vertical speed, backward difference: one tick of lag, 0.7° at a 10 s heave)
            ff = v_d
            dz_rate = 0.0 if self._dz_prev is None else (dz - self._dz_prev) / self.dt
            u += v_d + dz_rate
        self._dz_prev = dz
        return WinchCommand(payout_rate=u, length_reference=L_ref, filtered_length=x_d,
                            heave_offset=dz, error=self.pid.error, feedforward=ff, feedback=u_fb,
                            heave_feedforward=dz_rate)
