"""Supervisory state machine of the loading operation (thesis §6.5, Fig. 22, §7.7, app. M).

    STANDBY ──start──▶ CRANE_TRANSPORT ──tip error < margin or trajectory done──▶ SWAY_COMPENSATION
        ▲                                                                     │ t − t_sway ≥ t_max
        └────────────── touchdown ◀── WIRE_CONTROL ◀──────────────────────────┘

* ``start`` is an event: the node sets it for one sample when a new target arrives
  (``/loading/target``); the thesis starts transporting at t = 0.
* Combined tip error (eq. 106): |x_d − x_m| + |y_d − y_m| + |z_d − z_m|, m.  Transport
  also ends when the point-to-point trajectory has finished (``transport_done``), as in the
  thesis ("either when the joint has reached its desired position or the end-effector is
  sufficiently close", §8.5.5): the IK is solved in the body frame at the start, so a heeling
  ship can leave a world-frame error that only station keeping removes.
* Sway timer: sim time since SWAY_COMPENSATION began ≥ t_max (15 s, §8.5; inf = never).
* ``end_after`` (a scenario's ``fsm_end``): the last active phase of the run; when the FSM
  would leave it for the next phase it goes to STANDBY instead ("scenario ends after ...").
  The thesis verifies transport (§8.2) and sway control (§8.3) each on its own.
* Touchdown, ``touchdown_rule: slack`` (default): the wire has gone slack (tension <
  ``slack_tension_fraction`` · m g) while the spreader is within ``slack_clearance`` of the
  top: the container carries the spreader.  ``touchdown_rule: clearance`` adds the thesis'
  rule ("spreader sufficiently close to the top of the container", §7.7): the spreader
  bottom within ``touchdown_margin`` of the container top (clearance = z_bottom − z_top ≤
  margin; negative when the contact is compressed).  With a plant that has contact the
  clearance rule stops the winch *above* the container, so it is not the default.
* Sway settling at t_max (``sway_timeout_action``): the horizontal spreader−tip distance
  must be ≤ ``sway_settled_tolerance``; if not, ``proceed`` (thesis: the timer alone
  decides, the reason says so) or ``hold``.
* HOLD, the fallback state (thesis §2.2, §9 "include fallback states"): entered on
  :meth:`request_hold` with a reason (the faults of :mod:`fsm_node.safety`); every
  controller is off — joints stopped, winch holding, no station keeping (the loading job's
  landing hoists a load clear of a rolling deck first, :mod:`fsm_node.job`).
  :meth:`resume` continues from a safe state once no fault persists: transport is planned
  anew from the joints where they stopped, sway compensation and wire control restart.
* ABORTED (:meth:`abort`): everything off and stays so; only a new target (``start``)
  begins a new operation.

Which controllers each state enables is the explicit table :data:`ENABLED` (§7.7 Fig. 32:
station keeping stays on while lowering the wire).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np




class State(str, enum.Enum):
    """FSM states; the values are the strings published on ``/fsm/state`` (DESIGN §5)."""
    STANDBY = "STANDBY"
    CRANE_TRANSPORT = "CRANE_TRANSPORT"
    SWAY_COMPENSATION = "SWAY_COMPENSATION"
    WIRE_CONTROL = "WIRE_CONTROL"
    HOLD = "HOLD"
    ABORTED = "ABORTED"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Controllers:
    """Which controllers run (app. M: InitiateCraneTransport, …SwayComp, …StationKeeping, …WireControl)."""
    transport: bool
    sway: bool
    station_keeping: bool
    wire_control: bool


#: Controllers enabled in each state (thesis §6.5 / §7.7 / app. M).
ENABLED: dict[State, Controllers] = {
    State.STANDBY: Controllers(transport=False, sway=False, station_keeping=False, wire_control=False),
    State.CRANE_TRANSPORT: Controllers(transport=True, sway=False, station_keeping=False, wire_control=False),
    State.SWAY_COMPENSATION: Controllers(transport=False, sway=True, station_keeping=True, wire_control=False),
    State.WIRE_CONTROL: Controllers(transport=False, sway=False, station_keeping=True, wire_control=True),
    State.HOLD: Controllers(transport=False, sway=False, station_keeping=False, wire_control=False),
    State.ABORTED: Controllers(transport=False, sway=False, station_keeping=False, wire_control=False),
}
#: States in which the crane or the winch may move.
ACTIVE = (State.CRANE_TRANSPORT, State.SWAY_COMPENSATION, State.WIRE_CONTROL)


@dataclass(frozen=True)
class FsmParams:
    transport_error_margin: float   # m, combined tip error (eq. 106) that ends CRANE_TRANSPORT
    sway_time_max: float            # s, t_max of SWAY_COMPENSATION (inf: stay in it)
    touchdown_margin: float         # m, spreader-bottom clearance above the container top for touchdown
    slack_tension_fraction: float   # -, tension below this fraction of m g counts as slack
    slack_clearance: float          # m, slack only counts as touchdown within this clearance
    sway_in_wire_control: str       # "off" (thesis) or "on": keep sway damping while lowering
    sway_in_transport: str          # "off" (thesis) or "on": damp sway during the transport too
    touchdown_rule: str             # "slack" (the container carries the spreader) or "clearance" (thesis)
    sway_settled_tolerance: float   # m, horizontal spreader-tip distance that counts as settled at t_max
    sway_timeout_action: str        # "proceed" (thesis) or "hold" when sway has not settled by t_max

    def __post_init__(self):
        for name in ("transport_error_margin", "sway_time_max", "touchdown_margin", "slack_clearance",
                     "sway_settled_tolerance"):
            v = getattr(self, name)
            if not (v > 0.0 and (math.isfinite(v) or (name == "sway_time_max" and v == math.inf))):
                raise ValueError(f"fsm.{name} must be > 0" + (" (inf: no timer)" if name == "sway_time_max" else "")
                                 + f", got {v!r}")
        if not 0.0 <= self.slack_tension_fraction < 1.0:
            raise ValueError(f"fsm.slack_tension_fraction must be in [0, 1), got {self.slack_tension_fraction!r}")
        if self.touchdown_rule not in ("slack", "clearance"):
            raise ValueError(f"fsm.touchdown_rule must be 'slack' or 'clearance', got {self.touchdown_rule!r}")
        if self.sway_timeout_action not in ("proceed", "hold"):
            raise ValueError(f"fsm.sway_timeout_action must be 'proceed' or 'hold', got {self.sway_timeout_action!r}")
        for name in ("sway_in_wire_control", "sway_in_transport"):
            if getattr(self, name) not in ("off", "on"):
                raise ValueError(f"fsm.{name} must be 'off' or 'on', got {getattr(self, name)!r}")


@dataclass(frozen=True)
class FsmInputs:
    """Measurements the FSM decides on (one sample).

    tip_error : 3 floats, m — desired − measured crane tip (world), eq. 106.
    spreader_clearance : m — spreader bottom minus container top (world z).
    wire_tension : N.
    spreader_weight : N — m g of the hanging load (for the slack test).
    start : bool — a new loading target arrived this sample (event).
    transport_done : bool — the point-to-point trajectory has reached its t_f.
    sway : m — horizontal distance spreader − crane tip (judged at t_max).
    """
    tip_error: tuple[float, float, float] = (math.inf, math.inf, math.inf)
    spreader_clearance: float = math.inf
    wire_tension: float = math.inf
    spreader_weight: float = 0.0
    start: bool = False
    transport_done: bool = False
    sway: float = 0.0


@dataclass(frozen=True)
class Transition:
    t: float          # s, sim time of the transition
    source: State
    target: State
    reason: str


def combined_error(tip_error) -> float:
    """Eq. 106: |e_x| + |e_y| + |e_z|, m."""
    e = np.asarray(tip_error, dtype=float)
    if e.shape != (3,):
        raise ValueError(f"tip_error must have shape (3,), got shape {e.shape}")
    return float(np.sum(np.abs(e)))


class LoadingFSM:
    """Pure supervisory FSM: ``update(t, inputs) -> State``; see the module docstring."""

    def __init__(self, params: FsmParams, *, end_after: State = State.WIRE_CONTROL):
        end_after = State(end_after)
        if end_after not in (State.CRANE_TRANSPORT, State.SWAY_COMPENSATION, State.WIRE_CONTROL):
            raise ValueError(f"end_after must be CRANE_TRANSPORT, SWAY_COMPENSATION or WIRE_CONTROL, got {end_after}")
        self.params = params
        self.end_after = end_after
        self.state = State.STANDBY
        self.state_since = 0.0              # s, sim time the current state was entered
        self.reason = "initial state"
        self.resume_to: State | None = None   # where RESUME continues (set on entering HOLD)
        self.transitions: list[Transition] = []
        self._t: float | None = None
        #: False: a slack wire in WIRE_CONTROL is no touchdown (a deck landing's hover and approach,
        #: fsm_node.landing: only its final drop lands)
        self.touchdown_armed = True

    # -- queries ------------------------------------------------------------------
    @property
    def enabled(self) -> Controllers:
        """Controllers that run in the current state (:data:`ENABLED`, plus the sway options)."""
        c = ENABLED[self.state]
        if ((self.state is State.WIRE_CONTROL and self.params.sway_in_wire_control == "on")
                or (self.state is State.CRANE_TRANSPORT and self.params.sway_in_transport == "on")):
            return Controllers(transport=c.transport, sway=True, station_keeping=c.station_keeping,
                               wire_control=c.wire_control)
        return c

    def time_in_state(self, t: float) -> float:
        return t - self.state_since

    def touchdown(self, inputs: FsmInputs) -> str | None:
        """Reason string if the inputs mean the spreader has landed, else None."""
        p = self.params
        c = float(inputs.spreader_clearance)
        if p.touchdown_rule == "clearance" and c <= p.touchdown_margin:
            return f"touchdown: spreader bottom {c:.3f} m above the container top <= margin {p.touchdown_margin:.3f} m"
        slack = float(inputs.wire_tension) < p.slack_tension_fraction * float(inputs.spreader_weight)
        if slack and c <= p.slack_clearance:
            return (f"touchdown: wire slack (tension {inputs.wire_tension:.0f} N < {p.slack_tension_fraction:g}*m*g) "
                    f"with the spreader {c:.3f} m above the container top <= {p.slack_clearance:.3f} m")
        return None

    # -- transitions ----------------------------------------------------------------
    def _next_phase(self, t: float, target: State, reason: str) -> None:
        """Go on to the next phase, or to STANDBY when the current one is ``end_after``."""
        if self.state is self.end_after:
            target, reason = State.STANDBY, f"{reason}; scenario ends after {self.end_after}"
        self._go(t, target, reason)

    def _go(self, t: float, target: State, reason: str) -> None:
        self.transitions.append(Transition(t, self.state, target, reason))
        self.state = target
        self.state_since = t
        self.reason = reason

    def _check_time(self, t: float) -> float:
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"FSM time must be finite, got {t!r}")
        if self._t is not None and t < self._t:
            raise ValueError(f"FSM time went backwards: {t} s after {self._t} s")
        self._t = t
        return t

    def start_in(self, t: float, state: State, reason: str) -> State:
        """Leave STANDBY straight into an active state: the thesis verifies sway control
        (§8.3) and wire control (§8.4) each on its own, with the crane already in place."""
        t = self._check_time(t)
        if self.state is not State.STANDBY:
            raise ValueError(f"start_in({state}) is only allowed from STANDBY, the FSM is in {self.state}")
        if state not in (State.CRANE_TRANSPORT, State.SWAY_COMPENSATION, State.WIRE_CONTROL):
            raise ValueError(f"cannot start in {state}")
        self._go(t, state, reason)
        return self.state

    def request_hold(self, t: float, reason: str, *, refuse_start: bool = False) -> State:
        """Enter HOLD from an active state (the reason is kept; RESUME continues that state);
        no-op in STANDBY, HOLD or ABORTED.  ``refuse_start``: from STANDBY too, with RESUME
        then starting the transport (a start refused for this reason)."""
        t = self._check_time(t)
        if self.state in ACTIVE:
            self.resume_to = self.state
        elif refuse_start and self.state in (State.STANDBY, State.ABORTED):
            self.resume_to = State.CRANE_TRANSPORT
        else:
            return self.state
        self._go(t, State.HOLD, f"hold: {reason}")
        return self.state

    def resume(self, t: float, faults=()) -> tuple[bool, str]:
        """RESUME: leave HOLD for the state it was entered from (a refused start: transport).

        ``faults``: reasons that still stand; any refuses the resume.  Returns
        ``(success, message)`` for a std_srvs/Trigger reply.
        """
        t = self._check_time(t)
        if self.state is not State.HOLD:
            return False, f"nothing to resume: the FSM is in {self.state}, not HOLD"
        faults = list(faults)
        if faults:
            return False, "cannot resume, fault persists: " + "; ".join(faults)
        target = self.resume_to or State.CRANE_TRANSPORT
        self._go(t, target, f"resumed in {target} after {self.reason}")
        self.resume_to = None
        return True, self.reason

    def back_to(self, t: float, state: State, reason: str) -> State:
        """Enter an active ``state`` again after a touchdown (from STANDBY): a landing on a deck
        that bounced or did not lock goes back to WIRE_CONTROL, its hover (fsm_node.job)."""
        t = self._check_time(t)
        if self.state is not State.STANDBY or state not in ACTIVE:
            raise ValueError(f"back_to({state}) is only allowed from STANDBY into an active state, "
                             f"the FSM is in {self.state}")
        self._go(t, state, reason)
        return self.state

    def abort(self, t: float, reason: str = "abort requested") -> tuple[bool, str]:
        """ABORT: everything off and stay (ABORTED) until a new target starts a new operation."""
        t = self._check_time(t)
        if self.state is State.ABORTED:
            return True, "already aborted"
        self._go(t, State.ABORTED, f"aborted: {reason} (in {self.state})")
        self.resume_to = None
        return True, self.reason

    def update(self, t: float, inputs: FsmInputs) -> State:
        """Advance the FSM at sim time ``t`` (s, non-decreasing); returns the (new) state.

        At most one transition per call, so every state is visible for at least one sample.
        """
        t = self._check_time(t)
        p = self.params
        s = self.state
        if s in (State.STANDBY, State.ABORTED):
            if inputs.start:
                self._go(t, State.CRANE_TRANSPORT, "start: new loading target")
        elif s is State.CRANE_TRANSPORT:
            err = combined_error(inputs.tip_error)
            if err < p.transport_error_margin:
                self._next_phase(t, State.SWAY_COMPENSATION,
                                 f"end-effector point reached: combined tip error {err:.3f} m < margin {p.transport_error_margin:.3f} m")
            elif inputs.transport_done:
                self._next_phase(t, State.SWAY_COMPENSATION,
                                 f"transport trajectory finished with combined tip error {err:.3f} m (margin {p.transport_error_margin:.3f} m)")
        elif s is State.SWAY_COMPENSATION:
            dt = t - self.state_since
            if dt >= p.sway_time_max:
                timer = f"sway timer: {dt:.2f} s >= t_max {p.sway_time_max:.2f} s"
                sway = float(inputs.sway)
                if not sway <= p.sway_settled_tolerance:
                    unsettled = f"sway {sway:.3f} m not settled (tolerance {p.sway_settled_tolerance:.3f} m)"
                    if p.sway_timeout_action == "hold":
                        return self.request_hold(t, f"{timer}, {unsettled}")
                    timer = f"{timer}; {unsettled}, proceeding"
                self._next_phase(t, State.WIRE_CONTROL, timer)
        elif s is State.WIRE_CONTROL:
            why = self.touchdown(inputs) if self.touchdown_armed else None
            if why is not None:
                self._go(t, State.STANDBY, why)
        return self.state
