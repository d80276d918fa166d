"""The loading job (pure): the supervisor's phases for every move of the scenario's ``job:``
(DESIGN §10).

For each move — container C to its destination — the job runs two legs of the thesis' FSM
(:class:`.tick.FsmTick`: transport, sway compensation, wire control down to touchdown) and the
load handling between them:

    CRANE_TRANSPORT → SWAY_COMPENSATION → WIRE_CONTROL   (pick leg: land on C's top)
    → LOCK → HOIST
    → TRANSPORT_LOADED → SWAY_COMPENSATION → SET_DOWN    (place leg: C's bottom onto its slot)
    → UNLOCK → HOIST_EMPTY → the next move, or STANDBY when the job is done

* A leg's target is where the spreader's bottom lands: C's top (pick; from ``/containers/poses``,
  so a box on deck moves with the ship), or the destination's bottom-face centre raised by the
  container's height (place; a destination in the ship's frame taken through the measured ship
  pose).  The controllers get it in ``/fsm/status`` (values ``target_x/y/z``), with the wire
  length to haul in to (``wire_target``, HOIST and HOIST_EMPTY) and the hook's load
  (``hook_mass``).
* A leg's slot yaw (values ``slot_yaw``, rad, and ``slot_frame``): the yaw the load is to have,
  for the spreader rotator's controller (a run without the rotator ignores it).  Pick
  leg: the picked container's own yaw, from ``/containers/poses`` when the leg starts, in the
  frame it rests in (``ship`` for a box on deck, which turns with the ship, ``world`` on the
  quay); place leg: the destination's yaw in its frame.  It is latched for the leg and the job
  phases after it (LOCK, HOIST, or UNLOCK, HOIST_EMPTY): the picked box, once locked, turns with
  the spreader, so its live yaw would be no reference.
* LOCK and UNLOCK ask the plant's twistlocks (``/spreader/twistlock_cmd``) and wait for
  ``/spreader/twistlocks`` to report LOCKED / UNLOCKED; the winch holds its landing reference
  (slack wire) meanwhile.  ``lock_timeout`` s without it: HOLD with the interlock's last reason.
* HOIST and HOIST_EMPTY haul the wire in to the job's travel length (the scenario's initial
  wire length) and end within ``hoist_tolerance`` m of it.
* HOLD from any phase keeps the twistlocks as they are (a locked container stays locked:
  the plant never unlocks a hanging load anyway); RESUME continues the phase (a leg resumes
  its FSM state, as without a job).  The landing's own HOLD over a deck target in a seaway
  (no window, no lock; no fault) first hoists the hanging load clear (:meth:`JobTick._hold_clear`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from msgs_py import topics as T
from msgs_py.codecs import (decode_pose_array, decode_twistlock_state, encode_pose_array, encode_twistlock_cmd,
                            encode_vector3_stamped)
from revolt_model.containers import on_deck as in_deck_slot
from revolt_model.rotations import quaternion_to_matrix, rot_zyx

from .fsm import State
from .landing import DROP, DeckLanding, DeckMotion, LandingParams, liftoff_speed, twistlock_request
from .safety import non_finite, plant_faults
from .tick import INPUTS, FsmDecision, FsmOutputs, FsmTick

#: The job's own phases, published on /fsm/state besides the FSM's (the names: msgs_py.topics).
JOB_STATES = T.JOB_STATES
LOCK, HOIST, TRANSPORT_LOADED, SET_DOWN, UNLOCK, HOIST_EMPTY = JOB_STATES
PICK, PLACE = "pick", "place"


@dataclass(frozen=True)
class JobParams:
    lock_timeout: float = 10.0       # s, LOCK / UNLOCK waiting for the twistlocks before HOLD
    hoist_tolerance: float = 0.05    # m, HOIST ends this close to the travel wire length
    align_tolerance: float = 0.01    # m, the load is lowered only once its centre is this close to the target
                                     #   horizontally (the twistlocks need ±2 cm, a set-down the job's 3 cm)
    align_timeout: float = 60.0      # s, lowering begins anyway after this long aligning (the reason says so)
    align_speed: float = 0.005       # m/s, ... and moving relative to it no faster than this (a swing about it has settled)


@dataclass(frozen=True)
class Move:
    """One move: ``container`` (id, its index in ``/containers/poses``, mass kg, height m) to
    the bottom-face centre ``position`` (m) and ``yaw`` (rad) in ``frame`` (ship | world), from
    where it rests in ``pick_frame`` (ship | world: the frame its stack stands in when the move
    comes)."""
    container: str
    index: int
    mass: float
    height: float
    position: tuple
    frame: str
    yaw: float = 0.0
    pick_frame: str = "world"


@dataclass(frozen=True)
class JobDecision(FsmDecision):
    target: tuple | None = None          # m, world: where the spreader's bottom lands this leg
    wire_target: float | None = None     # m, HOIST / HOIST_EMPTY: the length to haul in to
    hook_mass: float = 0.0               # kg, spreader + the locked container
    twistlock: str | None = None         # "lock" | "unlock" | None: the request to the plant
    move: int = 0                        # the move being done (0-based; len(job) when done)
    duration: float | None = None        # s, the leg's transport duration (paced), None: the planner's
    slot: tuple | None = None            # (yaw rad, frame world | ship): the leg's slot yaw, None: no leg
    target_frame: str | None = None      # world | ship: the frame the target lives in (None: no target)
    standoff: float | None = None        # m, the hover: the winch holds the spreader's bottom this far above the target
    winch_speed: float | None = None     # m/s, the final drop (+) or the lift-off (-) at this speed relative to the target
    relative_error: tuple | None = None  # m, spreader bottom − target in the target's frame (/landing/relative_error)
    forecast: tuple | None = None        # (positions (n, 3) m, quaternions (n, 4)) at T.FORECAST_HORIZONS, world

    @property
    def job_values(self) -> dict:
        """The job's values of ``/fsm/status`` (:data:`msgs_py.records.JOB_VALUES`)."""
        x, y, z = ("", "", "") if self.target is None else (repr(v) for v in self.target)
        return {"target_x": x, "target_y": y, "target_z": z,
                "wire_target": "" if self.wire_target is None else repr(float(self.wire_target)),
                "hook_mass": repr(float(self.hook_mass)), "twistlock": self.twistlock or "", "move": str(self.move),
                "duration": "" if self.duration is None else repr(float(self.duration)),
                "slot_yaw": "" if self.slot is None else repr(float(self.slot[0])),
                "slot_frame": "" if self.slot is None else str(self.slot[1]),
                "target_frame": self.target_frame or "",
                "standoff": "" if self.standoff is None else repr(float(self.standoff)),
                "winch_speed": "" if self.winch_speed is None else repr(float(self.winch_speed))}


class JobTick:
    """The job's supervisor over an :class:`FsmTick` (``fsm``: built for this run) for
    ``moves``; ``travel_length`` (m): the wire length the load travels on; ``spreader_mass`` (kg)."""

    def __init__(self, fsm: FsmTick, moves: list[Move], *, travel_length: float, spreader_mass: float,
                 params: JobParams = JobParams(), leg_durations=None, landing: LandingParams | None = None,
                 dt: float | None = None):
        """``leg_durations`` (s, pick and place of each move in order; a job with ballast): each
        leg's transport duration, paced to the anti-heeling pump (runs.profile.job_legs); None:
        the planner's own.  ``landing`` (with ``dt``, s, the tick): land on and lift off a deck
        target by :mod:`.landing` (hover, predicted window, controlled drop); None: a deck target is
        landed on as a quay one (the align rule and the reference filter's lowering)."""
        self.fsm = fsm
        self.leg_durations = None if leg_durations is None else [float(v) for v in leg_durations]
        self.unpaced_duration = fsm.transport_duration
        self.moves = list(moves)
        self.travel_length = float(travel_length)
        self.spreader_mass = float(spreader_mass)
        self.params = params
        self.index = 0                          # the move being made
        self.leg = PICK
        self.phase: str | None = None           # a job phase (LOCK, HOIST, UNLOCK, HOIST_EMPTY) or None in a leg
        self.since = 0.0                        # s, when the job phase began
        self.reason = "job: initial state"
        self.held: tuple[str, str] | None = None    # (phase, reason) while held in a job phase
        self.done = not self.moves
        self.events: list[tuple[float, str]] = []
        self.target: np.ndarray | None = None   # m, world: the leg's landing point (live: a deck slot moves)
        self._target_body: np.ndarray | None = None   # m, ship frame: the same point, for a leg on deck
        self._held_clear: dict | None = None     # the winch's values in this HOLD (None: not decided yet)
        self._landing_held = False               # the HOLD is the landing's own (no window, no lock)
        self._guided = False     # this leg's target carries guides (flippers on a box's top, a stack's or deck slot's cones)
        self.slot: tuple | None = None          # (yaw rad, frame): the leg's slot yaw (latched for the leg)
        self._aligned_since = None              # (t, aligned) of the leg's lowering (see _align)
        self._last_offset = None                # (t, load − target xy) of the last tick aligning
        self._measured = None                   # (spreader m, η) of this tick, for the relative error
        self._forecast_out = None               # the forecast this tick publishes (JobDecision.forecast)
        self._t = 0.0
        self.landing_params = landing
        # the supervisor's ship-motion record and predictor (/revolt/odom), in a job with a deck target
        on_deck = any("ship" in (m.frame, m.pick_frame) for m in self.moves)
        self.deck = DeckMotion(dt, landing) if landing is not None else None
        self._has_deck_moves = on_deck
        self._landing: DeckLanding | None = None    # this leg's landing on a deck target
        self._lift: tuple | None = None             # (speed m/s, why) of a lift-off once its window came
        self._lost_since = None                     # s, when the contact after a deck touchdown was lost

    # -- queries ---------------------------------------------------------------------------
    @property
    def loaded(self) -> bool:
        """A container is (to be) on the hook: from HOIST until UNLOCK is done."""
        return not self.done and (self.phase in (HOIST, UNLOCK) or (self.phase is None and self.leg == PLACE))

    def hook_mass(self) -> float:
        """kg on the wire: the spreader's, and the container's while loaded."""
        return self.spreader_mass + (self.moves[self.index].mass if self.loaded else 0.0)

    def leg_target(self, eta, poses, quaternions=None) -> np.ndarray:
        """Where the spreader's bottom lands in this leg (world, m): the picked box's top-face
        centre (its bottom raised by its height along the box's own z axis: a box on a rolling
        deck leans with it, and its top is ``height`` · sin φ across the ship from above its
        bottom, 10 cm at 2.2° of roll), or its destination's bottom raised by the hanging box's
        height (world-vertical: a box hangs plumb under the spreader).  For a leg on deck it also
        keeps the point in the ship's frame: the job's own phases after the landing (LOCK, HOIST,
        UNLOCK, HOIST_EMPTY) hold the crane over it as the deck moves (:meth:`_follow_deck`)."""
        mv = self.moves[self.index]
        R = rot_zyx(eta[3], eta[4], eta[5])
        up = np.array([0.0, 0.0, mv.height])
        if self.leg == PICK:
            bottom = np.asarray(poses[mv.index], float)
            if quaternions is not None and np.all(np.isfinite(quaternions[mv.index])):
                up = quaternion_to_matrix(quaternions[mv.index]) @ up     # the box's measured attitude
            elif mv.pick_frame == "ship":
                up = R @ up                                                 # a deck box leans with the ship
        else:
            bottom = np.asarray(mv.position, float)
            if mv.frame == "ship":
                bottom = np.asarray(eta[0:3], float) + R @ bottom
        target = bottom + up
        if self.target is None:             # a new leg: whether its target has guides stays so for the leg
            self._guided = (self.leg == PICK or self._stacked(bottom, poses, mv)
                            or in_deck_slot(mv.position, mv.frame))
        on_deck = (mv.pick_frame if self.leg == PICK else mv.frame) == "ship"
        self._target_body = R.T @ (target - np.asarray(eta[0:3], float)) if on_deck else None
        return target

    @staticmethod
    def _stacked(bottom, poses, mv: Move) -> bool:
        """The destination's bottom ``bottom`` (world, m) is another container's top: a box set
        down on a stack is caught by its castings' cones and guides (docs/guides.md), as one set
        in a deck slot is by the deck's (:func:`~revolt_model.containers.on_deck`); one set on
        the quay is not.  Within 10 cm vertically and 0.5 m horizontally (a
        slot's position, not the landing's accuracy)."""
        for j, pose in enumerate(poses):
            if j == mv.index:
                continue
            top = np.asarray(pose, float) + np.array([0.0, 0.0, mv.height])
            if abs(top[2] - bottom[2]) < 0.10 and math.hypot(top[0] - bottom[0], top[1] - bottom[1]) < 0.5:
                return True
        return False

    def _follow_deck(self, eta) -> None:
        """A landing point on deck moves with the ship: after the leg (the load landed, locked
        or unlocking, or hoisting off it) the target is the same point of the deck, so the
        crane's station keeping holds the tip over it, not still in the world while the deck
        rolls under a load that is locked to it (that dragged a box 1.3 cm across the deck)."""
        if self._target_body is not None:
            self.target = np.asarray(eta[0:3], float) + rot_zyx(eta[3], eta[4], eta[5]) @ self._target_body

    def leg_slot(self, eta, quaternions) -> tuple | None:
        """(yaw rad, frame) the load is to have in this leg (module docstring): the destination's,
        or the picked container's in the frame it rests in, from its world quaternion (x, y, z, w)
        in ``quaternions`` (None: not measured, no slot)."""
        mv = self.moves[self.index]
        if self.leg == PLACE:
            return float(mv.yaw), mv.frame
        if quaternions is None:
            return None
        axis = quaternion_to_matrix(quaternions[mv.index])[:, 0]      # the box's x axis, world
        if mv.pick_frame == "ship":
            axis = rot_zyx(eta[3], eta[4], eta[5]).T @ axis          # ... in the ship's frame (exact for a deck box)
        return math.atan2(float(axis[1]), float(axis[0])), mv.pick_frame

    # -- the tick --------------------------------------------------------------------------
    def tick(self, t: float, *, tip, spreader, wire_tension: float, eta, q, wire_length: float,
             poses, twistlocks: str, faults=(), quaternions=None) -> JobDecision:
        """One tick: the leg's FSM or the job's own phase; ``poses``: the containers' bottom-face
        centres (world, m) in the order of ``containers:``, ``quaternions`` their orientations
        (x, y, z, w; None: the pick leg has no slot yaw); ``twistlocks``: the plant's state
        (``UNLOCKED`` / ``LOCKING`` / ``LOCKED`` / ``UNLOCKING``, then the container's id)."""
        self._t = t
        self._measured = (np.asarray(spreader, float), np.asarray(eta, float))
        self._forecast_out = None
        if self.deck is not None and np.all(np.isfinite(eta)):
            point = None
            if self._target_body is not None and self.target is not None:
                point = np.asarray(eta[0:3], float) + rot_zyx(eta[3], eta[4], eta[5]) @ self._target_body
            self.deck.update(t, eta, point)
        fsm = self.fsm
        fsm.payload_mass = self.hook_mass() - self.spreader_mass
        if self.phase is None and not self.done:
            if self.target is None:         # a new leg: its target, its pace
                self.target = self.leg_target(eta, poses, quaternions)
                self.slot = self.leg_slot(eta, quaternions)
                self._aligned_since = None
                self._landing = self._lift = None
                if self.leg_durations is not None:
                    fsm.transport_duration = self.leg_durations[2 * self.index + (self.leg == PLACE)]
            else:                           # the same leg: the target moves with the ship (a box on deck)
                self.target = self.leg_target(eta, poses, quaternions)
                fsm.follow_target(self.target)
            fsm.fsm.touchdown_armed = not self._lands_on_deck or (self._landing is not None
                                                                  and self._landing.phase == DROP)
            d = fsm.tick(t, tip=tip, spreader=spreader, wire_tension=wire_tension, target=self.target, eta=eta,
                         q=q, wire_length=wire_length, faults=faults)
            tr = fsm.fsm.transitions
            if d.state == State.STANDBY.value and tr and tr[-1].source is State.WIRE_CONTROL and tr[-1].t == t:
                self._go(t, LOCK if self.leg == PICK else UNLOCK, d.reason)     # touchdown: the load handling
                self._lost_since = None
            else:
                state = d.state
                enabled, reason = dict(d.enabled), d.reason
                landing = {}
                if d.state == State.WIRE_CONTROL.value and self._lands_on_deck:
                    enabled, reason, landing = self._land(t, enabled, reason)
                elif d.state == State.WIRE_CONTROL.value:
                    enabled, reason = self._align(t, spreader, enabled, reason)
                elif d.state == State.HOLD.value:
                    self._landing = None          # RESUME approaches the hover again
                if self.leg == PLACE:
                    state = {State.CRANE_TRANSPORT.value: TRANSPORT_LOADED,
                             State.WIRE_CONTROL.value: SET_DOWN}.get(state, state)
                if self.fsm.fsm.state is State.HOLD:
                    state, reason = State.HOLD.value, self.fsm.fsm.reason
                    enabled = {k: False for k in enabled}
                    landing = self._hold_clear(enabled)
                else:
                    self._held_clear, self._landing_held = None, False
                return self._decision(state, reason, d.since, enabled, **landing)
        if self.done:
            return self._decision(State.STANDBY.value, self.reason, self.since, _enabled(False, False))
        return self._phase_tick(t, wire_tension, eta, wire_length, twistlocks.split()[0] if twistlocks else "", faults)

    @property
    def _lands_on_deck(self) -> bool:
        """This leg lands by :mod:`.landing`'s hover and drop: the ship is in a seaway
        (:meth:`.landing.DeckMotion.in_seaway`: the deck and the crane's base move), on a deck target
        or a quay one; latched for the leg once its landing began.  In calm water every target is
        lowered onto as before (the align rule and the reference filter)."""
        if self.deck is None:
            return False
        return self._landing is not None or self.deck.in_seaway()

    def _land(self, t: float, enabled: dict, reason: str) -> tuple[dict, str, dict]:
        """The lowering phase over a deck target (:class:`.landing.DeckLanding`): the hover, the
        window, the drop; a HOLD when no window comes (never a blind landing on a timeout)."""
        if self._landing is None:
            self._landing = DeckLanding(self.landing_params, t, guided=self._guided)
        err = self.relative_error()
        if err is None:
            return enabled, reason, {"standoff": self.landing_params.standoff}
        cmd = self._landing.step(t, err, self.deck, self._target_body)
        self._publish_forecast(cmd.forecast)
        if cmd.hold is not None:
            self.events.append((t, f"hold: {cmd.hold}"))
            self.fsm.fsm.request_hold(t, cmd.hold)
            self._landing_held = True
            self._landing = None
            return enabled, cmd.hold, {}
        return enabled, f"{reason}; {cmd.phase}: {cmd.reason}", {"standoff": cmd.standoff,
                                                                 "winch_speed": cmd.winch_speed}

    def _hold_clear(self, enabled: dict) -> dict:
        """The landing's own HOLD over a deck target in a seaway (no window came, the drops did not
        lock; no fault present) leaves no load braked at the hover over a rolling deck: the winch
        hauls the spreader's bottom to ``hold_clearance`` above the target (or keeps it where it
        is if higher: it never lowers) at the lift-off's EN 13852-1 speed and keeps it there
        relative to the deck (its heave compensation), the crane holding still.  Decided once, at
        the HOLD's first tick, for the whole HOLD.  Sets ``enabled`` (wire control on) and returns
        the winch's status values; {} (everything held: a fault's HOLD, a quay target, calm water)
        otherwise."""
        if self._held_clear is None:
            err = self.relative_error()
            lp = self.landing_params
            self._held_clear = {}
            if (self._landing_held and not self.fsm.faults and self._target_body is not None
                    and self.deck is not None and self.deck.in_seaway() and err is not None):
                self._held_clear = {"standoff": max(lp.hold_clearance, float(err[2])),
                                    "winch_speed": -liftoff_speed(lp, self.deck.significant_heave())}
        if self._held_clear:
            enabled["wire_control"] = True
        return dict(self._held_clear)

    def _publish_forecast(self, f) -> None:
        """Keep this tick's forecast (a DeckPointForecast at 0.25 s steps) at the topic's horizons."""
        if f is None or not f.ready:
            return
        idx = [int(round(h / 0.25)) for h in T.FORECAST_HORIZONS if h <= f.horizons[-1] + 1e-9]
        eta = self.deck.predictor.forecast(f.horizons[idx]).eta
        quats = np.array([_quaternion_zyx(*e[3:6]) for e in eta])
        self._forecast_out = (f.position[idx], quats)

    def _deck_phase(self, t: float, ph: str, lock_phase: str, wire_tension: float) -> tuple[dict, str | None]:
        """LOCK / UNLOCK after a touchdown on a deck target, and the lift-off in HOIST / HOIST_EMPTY:
        (the landing's status values, the twistlock request override or None for the phase's own).

        LOCK / UNLOCK: the winch stays on the drop's reference; the pins are asked only while the
        load is on the target within the lock tolerance (never lock misaligned) and, unlocking,
        while the box stands on it with the wire slack (never release a hanging load); contact lost
        for ``bounce_time`` or the locks not engaging in ``relock_time``: back to the hover.
        HOIST / HOIST_EMPTY: wait for a predicted lift-off window, then haul in at EN 13852-1's
        hoisting speed (:func:`.landing.liftoff_speed`)."""
        lp, fsm = self.landing_params, self.fsm
        err = self.relative_error()
        weight = self.hook_mass() * fsm.model_params.environment.gravity
        keep = {"winch_speed": lp.drop_speed}
        if ph in (LOCK, UNLOCK):
            engaged = ("LOCKING", "LOCKED") if ph == LOCK else ("UNLOCKING", "UNLOCKED")
            request = twistlock_request(ph, lock_phase, err, wire_tension, weight, lp,
                                        fsm.fsm.params.slack_tension_fraction)
            if lock_phase in engaged:
                self._lost_since = None
                return keep, request
            lost = err is None or self._landing.contact_lost(err, wire_tension, weight,
                                                             fsm.fsm.params.slack_tension_fraction)
            self._lost_since = (self._lost_since if self._lost_since is not None else t) if lost else None
            why = None
            if self._lost_since is not None and t - self._lost_since >= lp.bounce_time:
                why = f"contact lost for {t - self._lost_since:.2f} s before the twistlocks engaged"
            elif t - self.since >= lp.relock_time:
                why = f"the twistlocks did not engage in {lp.relock_time:g} s ({lock_phase or 'silent'})"
            if why is not None:
                self._back_to_hover(t, why)
                return {"standoff": lp.standoff}, None
            return keep, request
        # HOIST / HOIST_EMPTY off the deck
        if self._lift is None:
            ok, why, f = self.deck.window(self._target_body, lp.liftoff_duration)
            self._publish_forecast(f)
            if not ok:
                if t - self.since > lp.max_wait:
                    self._hold(t, f"no quiet window to lift off in {lp.max_wait:g} s: {why}")
                self.reason = f"waiting to lift off: {why}"
                return keep, None
            speed = liftoff_speed(lp, self.deck.significant_heave())
            self._lift = (speed, why)
            self.reason = (f"lift-off at {speed:.2f} m/s (EN 13852-1 from the deck's significant heave "
                           f"{self.deck.significant_heave():.2f} m): {why}")
            self.events.append((t, f"{ph}: {self.reason}"))
        return {"winch_speed": -self._lift[0]}, None

    def _back_to_hover(self, t: float, why: str) -> None:
        """A deck touchdown that did not lock (or unlock): the leg's lowering again, at the hover."""
        self.events.append((t, f"{self.phase}: lift back to the hover: {why}"))
        self.phase = None
        self._lost_since = None
        self.fsm.fsm.back_to(t, State.WIRE_CONTROL, f"lift back to the hover: {why}")
        self._landing.back_to_hover(t, why)

    def _align(self, t: float, spreader, enabled: dict, reason: str) -> tuple[dict, str]:
        """Before the leg's lowering: hold the wire (sway damping and station keeping on) until the
        load's centre is within ``align_tolerance`` of the target horizontally; then lower (latched
        for the leg).  After ``align_timeout`` s it lowers anyway, saying so."""
        if self._aligned_since is None:
            self._aligned_since = (t, False)
            self._last_offset = None
        start, done = self._aligned_since
        if done:
            return enabled, reason
        d = np.asarray(spreader, float)[0:2] - self.target[0:2]
        off = float(np.hypot(*d))
        last, self._last_offset = self._last_offset, (t, d)
        speed = math.inf if last is None or t <= last[0] else float(np.hypot(*(d - last[1]))) / (t - last[0])
        p = self.params
        if (off <= p.align_tolerance and speed <= p.align_speed) or t - start >= p.align_timeout:
            self._aligned_since = (start, True)
            why = (f"aligned: the load {100 * off:.1f} cm from the target" if off <= p.align_tolerance else
                   f"lowering after {p.align_timeout:g} s aligning, the load {100 * off:.1f} cm from the target")
            self.events.append((t, why))
            return enabled, f"{reason}; {why}"
        return (dict(enabled, wire_control=False, sway=True, station_keeping=True),
                f"{reason}; aligning: the load {100 * off:.1f} cm from the target (limit {100 * p.align_tolerance:.0f} cm)")

    def _phase_tick(self, t, wire_tension, eta, wire_length, lock_phase, faults) -> JobDecision:
        """LOCK, HOIST, UNLOCK, HOIST_EMPTY, and HOLD in them."""
        p, fsm = self.params, self.fsm
        self._follow_deck(eta)
        found = list(faults) + non_finite({"wire tension": wire_tension, "wire length": wire_length, "ship pose": eta})
        if not found:
            found += plant_faults(State.WIRE_CONTROL, fsm.safety, roll=float(eta[3]), tension=float(wire_tension),
                                  weight=self.hook_mass() * fsm.model_params.environment.gravity)
        fsm.faults = found
        if self.held is None and found:
            self._hold(t, "; ".join(found))
        ph = self.phase
        deck_values, request = {}, ""          # "": the phase's own twistlock request (a quay target's)
        if self.held is None and self._landing is not None:
            deck_values, request = self._deck_phase(t, ph, lock_phase, float(wire_tension))
            if self.phase is None:          # lifted back to the hover: the leg's lowering again
                state = SET_DOWN if self.leg == PLACE else State.WIRE_CONTROL.value
                return self._decision(state, self.fsm.fsm.reason, t, dict(self.fsm.decision().enabled),
                                      **deck_values)
            if self.held is not None:
                return self._decision(State.HOLD.value, self.held[1], self.since, _enabled(False, False))
            if ph in (HOIST, HOIST_EMPTY) and self._lift is None:     # waiting for the lift-off window
                return self._decision(ph, self.reason, self.since, _enabled(True, True), **deck_values)
        if self.held is None:
            if ph in (LOCK, UNLOCK):
                want = "LOCKED" if ph == LOCK else "UNLOCKED"
                if lock_phase == want:
                    self._go(t, HOIST if ph == LOCK else HOIST_EMPTY, f"twistlocks {want.lower()}")
                elif t - self.since > p.lock_timeout:
                    self._hold(t, f"the twistlocks are {lock_phase or 'silent'}, not {want}, {p.lock_timeout:g} s "
                                  f"after the request")
            elif abs(wire_length - self.travel_length) <= p.hoist_tolerance:      # HOIST / HOIST_EMPTY done
                box = self.moves[self.index].container
                self.slot = None
                self._landing = self._lift = None
                if ph == HOIST:
                    self.leg, self.phase, self.target = PLACE, None, None
                    self.events.append((t, f"hoisted {box}: wire {wire_length:.2f} m"))
                else:
                    self.index += 1
                    self.leg, self.phase, self.target = PICK, None, None
                    self.events.append((t, f"{box} moved"))
                    if self.index >= len(self.moves):
                        self.done, self.since = True, t
                        self.reason = f"job done: all {len(self.moves)} moves made"
                        self.events.append((t, self.reason))
                        return self._decision(State.STANDBY.value, self.reason, t, _enabled(False, False))
                # the next leg starts with the next tick (its target from that tick's measurements)
                return self._decision(ph, "next leg", self.since, _enabled(True, False, hold_wire=True))
        if self.held is not None:
            return self._decision(State.HOLD.value, self.held[1], self.since, _enabled(False, False))
        hauling = ph in (HOIST, HOIST_EMPTY)
        return self._decision(ph, self.reason, self.since, _enabled(True, True),
                              wire_target=self.travel_length if hauling else None, request=request,
                              **deck_values)

    def _go(self, t: float, phase: str, reason: str) -> None:
        self.phase, self.since, self.reason = phase, t, reason
        self.events.append((t, f"{phase}: {reason}"))

    def _hold(self, t: float, why: str) -> None:
        self.held = (self.phase, f"hold: {why}")
        self.since = t
        self.events.append((t, self.held[1]))

    # -- requests --------------------------------------------------------------------------
    def resume(self) -> tuple[bool, str]:
        """RESUME: a leg's HOLD as the FSM's; a job phase's continues that phase."""
        if self.held is None:
            return self.fsm.resume()
        if self.fsm.faults:
            return False, "cannot resume, fault persists: " + "; ".join(self.fsm.faults)
        phase, why = self.held
        self.held = None
        self._go(self._t, phase, f"resumed in {phase} after {why}")
        return True, self.reason

    def abort(self) -> tuple[bool, str]:
        return self.fsm.abort()

    def relative_error(self) -> np.ndarray | None:
        """m, the spreader's bottom-face centre minus the target, in the target's frame (the ship's
        body axes for a deck target, the world's for a quay one), from this tick's measurements;
        None without a target or a finite measurement."""
        if self.target is None or self._measured is None:
            return None
        spreader, eta = self._measured
        e = spreader - np.array([0.0, 0.0, 0.5 * self.fsm.model_params.spreader.height]) - self.target
        if self._target_body is not None:
            e = rot_zyx(eta[3], eta[4], eta[5]).T @ e
        return e if np.all(np.isfinite(e)) else None

    def _decision(self, state: str, reason: str, since: float, enabled: dict, *,
                  wire_target: float | None = None, standoff: float | None = None,
                  winch_speed: float | None = None, request: str | None = "") -> JobDecision:
        """``request``: the twistlock request ("" = the phase's own: lock in LOCK, unlock in UNLOCK)."""
        err = self.relative_error()
        if request == "":
            request = "lock" if state == LOCK else "unlock" if state == UNLOCK else None
        return JobDecision(state, reason, since, enabled,
                           target=None if self.target is None else tuple(float(v) for v in self.target),
                           wire_target=wire_target, hook_mass=self.hook_mass(),
                           twistlock=request,
                           move=self.index, duration=None if self.leg_durations is None else self.fsm.transport_duration,
                           slot=self.slot,
                           target_frame=None if self.target is None else
                           ("ship" if self._target_body is not None else "world"),
                           standoff=standoff, winch_speed=winch_speed,
                           relative_error=None if err is None else tuple(float(v) for v in err),
                           forecast=self._forecast_out)


def _quaternion_zyx(phi: float, theta: float, psi: float) -> tuple:
    """[x, y, z, w] of R = Rz(ψ)Ry(θ)Rx(φ) (DESIGN §2)."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def _enabled(station_keeping: bool, wire_control: bool, *, hold_wire: bool = False) -> dict:
    """The controllers of a job phase: no transport, no sway feedback; station keeping and wire
    control as said (``hold_wire``: the winch off, holding its length)."""
    return {"transport": False, "sway": False, "station_keeping": station_keeping,
            "wire_control": wire_control and not hold_wire}


# -- what the job's supervisor reads and publishes (one description: node and headless loop) -----

#: The FSM's inputs and the job's: the containers' poses and the twistlocks' state.
JOB_INPUTS = dict(INPUTS, containers=(T.CONTAINER_POSES, decode_pose_array),
                  twistlocks=(T.TWISTLOCK_STATE, decode_twistlock_state))


def job_tick_inputs(logic: JobTick, t: float, inputs: dict, faults=()) -> JobDecision:
    """:meth:`JobTick.tick` from the decoded :data:`JOB_INPUTS` of tick ``t`` (s)."""
    winch, ship, containers = inputs["winch"], inputs["ship"], inputs["containers"]
    phase, _ = inputs["twistlocks"]
    return logic.tick(t, tip=inputs["tip"], spreader=inputs["spreader"],
                      wire_tension=float(winch.effort[0]) if len(winch.effort) else float("nan"),
                      eta=np.concatenate([ship.position, ship.rpy]), q=inputs["joints"].position,
                      wire_length=float(winch.position[0]) if len(winch.position) else float("nan"),
                      poses=containers.positions, quaternions=containers.quaternions, twistlocks=phase,
                      faults=list(faults))


class JobOutputs(FsmOutputs):
    """The FSM's messages with the job's values in ``/fsm/status``, and ``/spreader/twistlock_cmd``
    stamped t_k every tick (a lockstep input of the simulator)."""

    TOPICS = FsmOutputs.TOPICS + (T.TWISTLOCK_CMD, T.LANDING_RELATIVE_ERROR, T.SHIP_MOTION_FORECAST)

    def messages(self, t: float, d: JobDecision) -> list:
        msgs = super().messages(t, d) + [(T.TWISTLOCK_CMD, encode_twistlock_cmd(t, d.twistlock))]
        if d.relative_error is not None:
            frame = T.SHIP_FRAME if d.target_frame == "ship" else T.WORLD_FRAME
            msgs.append((T.LANDING_RELATIVE_ERROR, encode_vector3_stamped(t, d.relative_error, frame)))
        if d.forecast is not None:
            msgs.append((T.SHIP_MOTION_FORECAST, encode_pose_array(t, d.forecast[0], d.forecast[1])))
        return msgs


def job_moves(scenario, yard_ids, heights: float) -> list[Move]:
    """The scenario's ``job:`` as :class:`Move` s (containers by their index in ``containers:``;
    each picked in the frame it rests in then: its ``containers:`` frame, or its last move's)."""
    by_id = {c.id: c for c in scenario.containers}
    resting = {c.id: c.frame for c in scenario.containers}
    moves = []
    for m in scenario.job:
        moves.append(Move(m.container, list(yard_ids).index(m.container), by_id[m.container].mass, heights,
                          tuple(m.position), m.frame, float(m.yaw), resting[m.container]))
        resting[m.container] = m.frame
    return moves
