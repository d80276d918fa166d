"""Landing on and lifting off a moving deck (pure; docs/landing.md, DESIGN §10).

A deck slot or a box on deck is a point of the ship's body: it heaves, rolls and pitches with
the moored ship.  The controllers make the load follow that point (crane_control_node.tick,
winch_node.tick: the target's frame travels in ``/fsm/status``); this module decides *when*
the load goes down onto it and comes up off it:

    APPROACH ──hover height reached──▶ HOVER ──predicted quiet window, load aligned──▶ DROP
        ▲                                ▲  │ no window within max_wait: HOLD              │
        │                                │  └──────────── load off the target ───────────┤
        │                                └──── a bounce, contact lost, the locks refuse ──┘ (LOCK)

* APPROACH / HOVER: the winch holds the spreader's bottom ``standoff`` above the target (the
  hover), relative to the deck; the crane and the sway loop follow the point horizontally.
* The final drop starts only inside a *predicted* window (:func:`drop_window`): the
  supervisor's :class:`~control_common.ship_motion_prediction.ShipMotionPredictor` (measured
  ``/revolt/odom`` only) forecasts the target point over the drop's duration plus a margin, and
  the point's vertical and horizontal speed and displacement must stay within the limits for
  all of it (Riola et al. 2011's quiescent period), while the measured relative error and its
  rate are within the landing tolerances now.  Before the predictor is warm, only a deck whose
  measured motion over ``min_history`` s stayed within half the speed limits counts (a still
  deck predicts itself); otherwise the landing waits.
* DROP: the winch pays out at ``drop_speed`` relative to the target to the set-down length
  (the touchdown speed, DNV-ST-N001 / Noble Denton 0027's 0.5 m/s cap at most).
* The job's LOCK / UNLOCK after a deck touchdown lift back to the hover when the contact is lost
  (:meth:`DeckLanding.contact_lost`) or the locks do not engage in ``relock_time``; after
  ``max_attempts`` drops: HOLD.
* Lift-off (:func:`liftoff_speed`): EN 13852-1's minimum hoisting speed from the deck's
  significant vertical motion, timed by the same window search.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

from control_common.ship_motion_prediction import ShipMotionPredictor, find_quiet_window

APPROACH, HOVER, DROP = "approach", "hover", "drop"


@dataclass(frozen=True)
class LandingParams:
    """The landing's and lift-off's limits (``params/fsm.yaml`` section ``landing``, with units
    and reasons)."""
    standoff: float             # m, the hover: spreader bottom above the target
    hover_tolerance: float      # m, |height above the target − standoff| at which the hover is reached
    drop_speed: float           # m/s, the final drop relative to the target (the touchdown speed)
    land_offset: float          # m, measured horizontal relative error at which the drop may start
    land_offset_rate: float     # m/s, ... and the largest rate of that error
    abort_offset: float         # m, during the drop: beyond it the load lifts back to the hover
    guided_abort_offset: float  # m, ... over a target whose corners carry guides (flippers, cones): their lead-in aligns the rest
    window_heave_rate: float    # m/s, the target's predicted |vertical speed| limit over the window
    window_heave: float         # m, ... and its vertical displacement from the window's start
    window_sway_rate: float     # m/s, the target's predicted horizontal speed limit
    window_sway: float          # m, ... and its horizontal displacement from the window's start
    window_margin: float        # s, the window must last the drop's duration plus this
    max_wait: float             # s, hovering this long without a window: HOLD
    bounce_clearance: float     # m, after touchdown the spreader's bottom this far above the target: contact lost
    bounce_time: float          # s, contact lost this long before the locks engage: lift back to the hover
    relock_time: float          # s, the twistlocks not engaging this long after touchdown: lift back
    lock_offset: float          # m, the pins are asked only with the load this close to the target along each axis
    max_attempts: int           # drops of one leg before HOLD
    forecast_interval: float    # s, between two forecasts while hovering (and published)
    min_history: float          # s, before the predictor is warm: the measured motion this long
    liftoff_factor: float       # -, K_h of EN 13852-1's minimum hoisting speed v_h = K_h (v_d + v_c)
    liftoff_speed_min: float    # m/s, the hoist off a deck never slower than this
    liftoff_duration: float     # s, the window a lift-off waits for (the load clear of the deck)
    seaway_heave: float         # m, the ship's measured significant heave from which every target is landed so
    hold_clearance: float       # m, the landing's HOLD over a deck target hoists the load's bottom this far above it

    def __post_init__(self):
        for name in ("standoff", "hover_tolerance", "drop_speed", "land_offset", "land_offset_rate", "abort_offset",
                     "guided_abort_offset",
                     "window_heave_rate", "window_heave", "window_sway_rate", "window_sway", "max_wait",
                     "bounce_clearance", "bounce_time", "relock_time", "lock_offset", "forecast_interval", "min_history",
                     "liftoff_factor", "liftoff_speed_min", "liftoff_duration", "seaway_heave", "hold_clearance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"landing.{name} must be a finite number > 0, got {v!r}")
        if not self.window_margin >= 0.0:
            raise ValueError(f"landing.window_margin must be >= 0 s, got {self.window_margin!r}")
        if self.drop_speed > 0.5:
            raise ValueError(f"landing.drop_speed must not exceed DNV-ST-N001's 0.5 m/s landing cap, "
                             f"got {self.drop_speed!r} m/s")
        if not self.abort_offset > self.land_offset:
            raise ValueError(f"landing.abort_offset ({self.abort_offset!r} m) must exceed land_offset "
                             f"({self.land_offset!r} m)")
        if not self.guided_abort_offset >= self.abort_offset:
            raise ValueError(f"landing.guided_abort_offset ({self.guided_abort_offset!r} m) must be at least "
                             f"abort_offset ({self.abort_offset!r} m): guides only widen what a drop can take")
        n = self.max_attempts
        if isinstance(n, bool) or not isinstance(n, (int, float)) or n != int(n) or n < 1:
            raise ValueError(f"landing.max_attempts must be an integer >= 1, got {n!r}")
        object.__setattr__(self, "max_attempts", int(n))

    @property
    def drop_duration(self) -> float:
        """s, the final drop's length in time: the standoff at ``drop_speed``."""
        return self.standoff / self.drop_speed


def deck_significant_heave(z) -> float:
    """m, 4σ of a deck point's measured vertical motion (its significant heave, H_s's analogue)."""
    z = np.asarray(z, dtype=float)
    return 4.0 * float(np.std(z)) if z.size > 1 else 0.0


def liftoff_speed(p: LandingParams, significant_heave: float) -> float:
    """m/s, the hoisting speed off a moving deck: EN 13852-1's minimum v_h = K_h (v_d + v_c)
    with the deck's velocity v_d = 6 H / (H + 8) (H in m; the standard's supply-vessel deck, with
    the significant wave height; here the deck point's own significant heave, which a ship's
    sensors measure), v_c = 0 (the crane stands on the same hull: its tip follows the deck, the
    winch's heave compensation is relative to it), never below ``liftoff_speed_min``."""
    h = max(0.0, float(significant_heave))
    return max(p.liftoff_speed_min, p.liftoff_factor * 6.0 * h / (h + 8.0))


def drop_window(p: LandingParams, t, position, velocity, duration: float):
    """The predicted window for a drop (or lift-off) of ``duration`` s that starts now, or None.

    ``t``: forecast horizons (s, 0 = now), ``position`` / ``velocity``: the target point's
    forecast world position (m) and velocity (m/s), (n, 3).  Componentwise over [0, duration +
    window_margin]: the vertical speed within ``window_heave_rate`` and the vertical displacement
    from now within ``window_heave``, the horizontal speed within ``window_sway_rate`` and the
    horizontal displacement within ``window_sway``."""
    pos = np.asarray(position, dtype=float)
    vel = np.asarray(velocity, dtype=float)
    disp = np.column_stack([pos[:, 2], np.hypot(pos[:, 0] - pos[0, 0], pos[:, 1] - pos[0, 1])])
    speed = np.column_stack([vel[:, 2], np.hypot(vel[:, 0], vel[:, 1])])
    w = find_quiet_window(t, disp, speed, duration + p.window_margin, (p.window_heave, p.window_sway),
                          (p.window_heave_rate, p.window_sway_rate), reference="now")
    return w if w is not None and w.start == float(np.asarray(t, float)[0]) else None


class _Recent:
    """The last ``n`` floats in the order they came, readable as one array without a copy (a
    minute of the ship's heave, read every tick: a deque's copy cost more than its 4σ)."""

    def __init__(self, n: int):
        self.n = n
        self._buf = np.empty(2 * n)
        self._end = 0            # one past the newest
        self._len = 0

    def append(self, v: float) -> None:
        if self._end == self._buf.size:                  # full: the newest n - 1 move to the front
            self._buf[:self.n - 1] = self._buf[self._end - self.n + 1:self._end]
            self._end = self.n - 1
        self._buf[self._end] = v
        self._end += 1
        self._len = min(self._len + 1, self.n)

    def __len__(self) -> int:
        return self._len

    def values(self) -> np.ndarray:
        """The values, oldest first (a view: valid until the next append)."""
        return self._buf[self._end - self._len:self._end]


class DeckMotion:
    """The target point's motion as the supervisor measures and forecasts it: a
    :class:`ShipMotionPredictor` on ``/revolt/odom``'s pose and a short record of the point's
    measured position (for the warm-up and the significant heave)."""

    def __init__(self, dt: float, p: LandingParams):
        self.p = p
        self.dt = float(dt)
        self.predictor = ShipMotionPredictor(self.dt)
        self._record = collections.deque(maxlen=max(2, int(round(max(p.min_history, 60.0) / self.dt))))
        self._heave = _Recent(max(2, int(round(60.0 / self.dt))))     # the ship's z, m

    def update(self, t: float, eta, point_world=None) -> None:
        """One tick: the measured ship pose η (m, rad) and, with a deck target, its world position (m)."""
        if self.predictor.time is None or t > self.predictor.time:
            self.predictor.update(t, eta)
            self._heave.append(float(eta[2]))
        if point_world is None:
            self._record.clear()
        else:
            self._record.append((float(t), *np.asarray(point_world, float)))

    def history(self, seconds: float) -> np.ndarray:
        """(n, 4): t, x, y, z of the point over the last ``seconds`` (may be shorter)."""
        if not self._record:
            return np.zeros((0, 4))
        a = np.array(self._record)
        return a[a[:, 0] >= a[-1, 0] - seconds - 1e-9]

    def in_seaway(self) -> bool:
        """The ship's measured significant heave (4σ of η₃ over the last minute, 30 s at least) is
        ``seaway_heave`` or more: the crane's own base moves, so a quay target is landed by the hover
        and the drop too (in calm water it is lowered onto as before)."""
        if len(self._heave) < int(30.0 / self.dt):
            return False
        return deck_significant_heave(self._heave.values()) >= self.p.seaway_heave

    def significant_heave(self) -> float:
        return deck_significant_heave(self.history(60.0)[:, 3])

    def forecast(self, r_body, horizons):
        return self.predictor.deck_point_forecast(r_body, horizons)

    def window(self, r_body, duration: float) -> tuple[bool, str, object]:
        """(ok, why, forecast): a window of ``duration`` s starting now for the body point
        ``r_body`` (m; None: a fixed quay target, whose window is always open: the measured offset
        alone gates the drop); the forecast (DeckPointForecast at 0.25 s steps) for the record."""
        p = self.p
        if r_body is None:
            return True, "a fixed target (the quay)", None
        need = duration + p.window_margin
        end = math.ceil(need / 0.25 - 1e-9) * 0.25           # the grid covers the whole window
        horizons = np.arange(0.0, end + 1e-9, 0.25)
        if end > self.predictor.config.max_horizon:
            return False, (f"the window needed ({need:.1f} s) is longer than the predictor's horizon "
                           f"({self.predictor.config.max_horizon:g} s)"), None
        f = self.forecast(r_body, horizons)
        if f.ready:
            w = drop_window(p, f.horizons, f.position, f.velocity, duration)
            if w is None:
                vz = float(np.abs(f.velocity[:, 2]).max())
                vh = float(np.hypot(f.velocity[:, 0], f.velocity[:, 1]).max())
                return False, (f"no predicted quiet window: the target's speed over the next {need:.1f} s "
                               f"reaches {vz:.2f} m/s vertically (limit {p.window_heave_rate:g}), {vh:.2f} m/s "
                               f"horizontally (limit {p.window_sway_rate:g})"), f
            return True, f"predicted quiet window of {need:.1f} s", f
        h = self.history(p.min_history)
        if h.shape[0] < 2 or h[-1, 0] - h[0, 0] < p.min_history - 2 * self.dt:
            return False, "the ship-motion predictor is warming up and the deck's motion is not yet measured", f
        v = np.diff(h[:, 1:4], axis=0) / np.diff(h[:, 0])[:, None]
        vz, vh = float(np.abs(v[:, 2]).max()), float(np.hypot(v[:, 0], v[:, 1]).max())
        if vz <= 0.5 * p.window_heave_rate and vh <= 0.5 * p.window_sway_rate:
            return True, (f"a still deck (predictor warming up; measured over {p.min_history:g} s: at most "
                          f"{vz:.3f} m/s vertically, {vh:.3f} m/s horizontally)"), f
        return False, (f"the ship-motion predictor is warming up and the deck moves ({vz:.2f} m/s vertically, "
                       f"{vh:.2f} m/s horizontally over {p.min_history:g} s)"), f


def twistlock_request(phase: str, lock_phase: str, error, tension: float, weight: float, p: LandingParams,
                      slack_fraction: float) -> str | None:
    """The supervisor's twistlock request after a touchdown on a deck target (None: none).

    ``phase``: the job's LOCK or UNLOCK; ``lock_phase``: the plant's interlock (UNLOCKED, LOCKING,
    LOCKED, UNLOCKING); ``error``: the spreader's bottom − target (m, the target's frame), None if
    not measured.  LOCK: ``lock`` only while the load sits on the target (within
    ``bounce_clearance``) within ``lock_offset`` along each axis — never lock misaligned — or once
    the pins are LOCKED (kept).  UNLOCK: ``unlock`` only while the box stands on the target and the
    wire is slack (tension < ``slack_fraction`` × ``weight``) — never release a hanging load."""
    e = None if error is None else np.asarray(error, dtype=float)
    on_target = e is not None and bool(np.all(np.isfinite(e))) and abs(float(e[2])) <= p.bounce_clearance
    if phase == "LOCK":
        if lock_phase == "LOCKED":
            return "lock"
        aligned = on_target and max(abs(float(e[0])), abs(float(e[1]))) <= p.lock_offset
        return "lock" if aligned else None
    if phase == "UNLOCK":
        slack = math.isfinite(tension) and tension < slack_fraction * weight
        return "unlock" if on_target and slack else None
    return None


@dataclass
class LandingCommand:
    phase: str                     # APPROACH | HOVER | DROP
    reason: str
    standoff: float | None         # m, the winch's hover (None: not hovering)
    winch_speed: float | None      # m/s, the drop's payout (None: not dropping)
    hold: str | None = None        # a reason to HOLD (no window in max_wait, too many attempts)
    forecast: object = None        # the DeckPointForecast asked this tick (None: none asked)


class DeckLanding:
    """One leg's landing on a deck target (module docstring); :meth:`step` each tick of the leg's
    lowering phase.  ``guided``: the target's corners carry guides (the empty spreader's flippers
    on a box's top, a stack's cones under a locked box): the drop goes on while the load is within
    ``guided_abort_offset`` of the target, and the guides' lead-in takes out the rest before the
    twistlocks are asked (they still lock only within ``lock_offset``)."""

    def __init__(self, p: LandingParams, t: float, guided: bool = False):
        self.p = p
        self.guided = bool(guided)
        self.abort_offset = p.guided_abort_offset if self.guided else p.abort_offset
        self.phase = APPROACH
        self.since = float(t)
        self.attempts = 0
        self.window_reason = "no forecast yet"
        self._last_check = -math.inf
        self._last_error = None
        self.events: list[tuple[float, str]] = []

    def _go(self, t: float, phase: str, why: str) -> None:
        self.phase, self.since = phase, float(t)
        self.events.append((float(t), f"{phase}: {why}"))

    def back_to_hover(self, t: float, why: str) -> None:
        """A bounce, lost contact, refused locks or a load off the target: up to the hover again."""
        self._go(t, HOVER, f"lift back to the hover: {why}")

    def step(self, t: float, error, deck: DeckMotion, r_body) -> LandingCommand:
        """``error``: the spreader's bottom − target (m, the target's frame: body axes), measured
        this tick; ``deck``: the motion record and forecast; ``r_body``: the target point (m, body)."""
        p = self.p
        e = np.asarray(error, dtype=float)
        last, self._last_error = self._last_error, (float(t), e.copy())
        rate = math.inf if last is None or t <= last[0] else float(np.hypot(*(e[0:2] - last[1][0:2]))) / (t - last[0])
        off = float(np.hypot(e[0], e[1]))
        height = float(e[2])
        forecast = None
        if self.phase == APPROACH and abs(height - p.standoff) <= p.hover_tolerance:
            self._go(t, HOVER, f"hovering {height:.2f} m above the target")
        if self.phase == DROP:
            if off > self.abort_offset and height > p.bounce_clearance:
                self.back_to_hover(t, f"the load {100 * off:.1f} cm off the target in the drop "
                                      f"(limit {100 * self.abort_offset:.0f} cm"
                                      + (": the guides' reach" if self.guided else "") + ")")
            else:
                return LandingCommand(DROP, f"final drop at {p.drop_speed:g} m/s: the load {100 * off:.1f} cm off, "
                                            f"{height:.2f} m above the target", None, p.drop_speed)
        if self.phase == HOVER:
            waited = t - self.since
            if t - self._last_check >= p.forecast_interval - 1e-9:
                self._last_check = t
                ok, why, forecast = deck.window(r_body, p.drop_duration)
                self.window_reason = why
                aligned = off <= p.land_offset and rate <= p.land_offset_rate
                settled = abs(height - p.standoff) <= p.hover_tolerance
                if ok and aligned and settled:
                    if self.attempts >= p.max_attempts:
                        return LandingCommand(HOVER, self.window_reason, p.standoff, None,
                                              hold=f"{self.attempts} drops on the target did not end in a lock", forecast=forecast)
                    self.attempts += 1
                    self._go(t, DROP, f"{why}; the load {100 * off:.1f} cm off the target, moving "
                                      f"{100 * rate:.1f} cm/s (drop {self.attempts})")
                    return LandingCommand(DROP, self.events[-1][1], None, p.drop_speed, forecast=forecast)
                if not aligned:
                    self.window_reason = (f"{why}; aligning: the load {100 * off:.1f} cm off the target "
                                          f"(limit {100 * p.land_offset:.0f} cm), moving {100 * rate:.1f} cm/s "
                                          f"(limit {100 * p.land_offset_rate:.0f} cm/s)")
            if waited > p.max_wait:
                return LandingCommand(HOVER, self.window_reason, p.standoff, None,
                                      hold=f"no quiet window to land in {p.max_wait:g} s of hovering: "
                                           f"{self.window_reason}", forecast=forecast)
            return LandingCommand(HOVER, f"hovering {height:.2f} m above the target: {self.window_reason}",
                                  p.standoff, None, forecast=forecast)
        return LandingCommand(APPROACH, f"approaching the hover {p.standoff:g} m above the target, "
                                        f"{height:.2f} m now", p.standoff, None)

    def contact_lost(self, error, tension: float, weight: float, slack_fraction: float) -> bool:
        """After touchdown: the spreader's bottom is ``bounce_clearance`` above the target or the
        wire carries the load again (tension ≥ ``slack_fraction`` × weight)."""
        return float(np.asarray(error, float)[2]) > self.p.bounce_clearance or tension >= slack_fraction * weight
