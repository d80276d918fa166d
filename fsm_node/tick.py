"""One tick of the supervisor (pure): measurements → FSM inputs → decision.

``fsm_node`` maps its topics onto :meth:`FsmTick.tick`; the headless closed loop calls the
same method.  Every tick the faults of :mod:`fsm_node.safety` are collected; in an active
state (or when a new target would start one) any fault sends the FSM to HOLD with the
reasons.  :meth:`FsmTick.resume` / :meth:`FsmTick.abort` are the RESUME and ABORT requests.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from msgs_py import topics as T
from msgs_py.codecs import (decode_crane_joints, decode_odometry, decode_point_xyz, decode_winch_joint,
                            encode_diagnostic_array, encode_fsm_status, encode_string)
from control_common.inverse_kinematics import tip_setpoint_above
from revolt_model import ModelParams

from .fsm import ACTIVE, FsmInputs, FsmParams, LoadingFSM, State
from .safety import SafetyParams, non_finite, plant_faults, reach_faults



@dataclass(frozen=True)
class FsmDecision:
    state: str
    reason: str
    since: float      # s
    enabled: dict     # transport / sway / station_keeping / wire_control -> bool


class FsmTick:
    """``planner``: the transport planner (:class:`control_common.transport.TransportPlanner`,
    the crane's, so the reach check plans exactly the move the crane will make) or None
    (no reach check)."""

    def __init__(self, model_params: ModelParams, params: FsmParams, safety: SafetyParams, *,
                 transport_duration: float, tip_clearance: float, start_state: str = "CRANE_TRANSPORT",
                 end_after: str = "WIRE_CONTROL", planner=None, start_time: float = 0.0):
        """``params`` / ``safety``: the FSM's and the safety checks' parameters (the run's
        profile, :mod:`loading_runs.profile`); ``transport_duration`` (s): the
        planned move's duration; ``tip_clearance`` (m): the tip setpoint's height above the
        container top; ``end_after``: the run's last phase (scenario ``fsm_end``);
        ``start_time`` (s): the FSM takes the target (and leaves STANDBY) only from this sim time
        on (scenario ``start_time``: a sea builds up, a moored ship settles, before the job)."""
        self.fsm = LoadingFSM(params, end_after=State(end_after))
        self.safety = safety
        self.clearance = float(tip_clearance)
        self.model_params = model_params
        self.transport_duration = float(transport_duration)
        self.start_state = State(start_state)
        self.start_time = float(start_time)
        self.planner = planner
        self._tip_height = None
        if planner is not None:
            self._tip_height = lambda q: float(planner.model.crane_tip(q)[2])
        self._target = None
        self._last = None          # (t, eta, q, wire_length) of the last tick, for RESUME
        self.faults: list[str] = []
        self.payload_mass = 0.0    # kg locked under the spreader (the loading job, fsm_node.job)

    def _reach(self, target, eta, q, wire_length) -> list[str]:
        if self.planner is None or eta is None or q is None or wire_length is None:
            return []
        tip_sp = tip_setpoint_above(target, self.clearance)
        return reach_faults(lambda: self.planner.final_joints(q, tip_sp, eta, wire_length, self.payload_mass),
                            self.model_params.actuators, self._tip_height)

    def tick(self, t: float, *, tip, spreader, wire_tension: float, target, eta=None, q=None,
             wire_length: float | None = None, faults=()) -> FsmDecision:
        """Decide for tick ``t`` (s) from the tip and spreader (world, m), the tension (N),
        the target (container top, m, or None), optionally the ship pose η (m, rad), the
        joints (rad) and the wire length (m) — for the roll and reach checks — and the
        external ``faults`` (reason strings, e.g. the command watchdog's)."""
        fsm = self.fsm
        found = non_finite({"crane tip": tip, "spreader position": spreader, "wire tension": wire_tension,
                            "target": target, "ship pose": eta, "joint angles": q, "wire length": wire_length})
        found += list(faults)
        sp, g = self.model_params.spreader, self.model_params.environment.gravity
        weight = (sp.mass + self.payload_mass) * g
        if not found:
            found += plant_faults(fsm.state, self.safety, roll=None if eta is None else float(eta[3]),
                                  tension=float(wire_tension), weight=weight)
        self._last = (t, eta, q, wire_length)
        if t < self.start_time - 1e-9:      # before the job: the target is not taken yet
            target = None
        new_target = False
        if target is not None and not non_finite({"target": target}):
            target = np.asarray(target, float)
            new_target = self._target is None or not np.array_equal(target, self._target)
            self._target = target
        starting = new_target and fsm.state in (State.STANDBY, State.ABORTED)
        if starting and not found and self.start_state is State.CRANE_TRANSPORT:
            found += self._reach(target, eta, q, wire_length)
        self.faults = found
        if found and (fsm.state in ACTIVE or starting):
            fsm.request_hold(t, "; ".join(found), refuse_start=starting)
        elif target is not None and self._target is not None and not found:
            target = self._target
            tip_sp = tip_setpoint_above(target, self.clearance)
            transport_done = fsm.state is State.CRANE_TRANSPORT and t - fsm.state_since >= self.transport_duration
            inputs = FsmInputs(tip_error=tuple(tip_sp - np.asarray(tip, float)),
                               spreader_clearance=float(spreader[2]) - 0.5 * sp.height - float(target[2]),
                               wire_tension=float(wire_tension), spreader_weight=weight,
                               start=new_target and self.start_state is State.CRANE_TRANSPORT,
                               transport_done=transport_done,
                               sway=float(np.hypot(*(np.asarray(spreader, float) - np.asarray(tip, float))[:2])))
            if new_target and self.start_state in (State.SWAY_COMPENSATION, State.WIRE_CONTROL) and fsm.state is State.STANDBY:
                fsm.start_in(t, self.start_state, f"scenario starts in {self.start_state.value}")
            else:
                fsm.update(t, inputs)
        return self.decision()

    def follow_target(self, target) -> None:
        """The current target moves (a box on deck with the ship, fsm_node.job): take ``target``
        (m) as the same target, not as a new one that would start an operation."""
        if self._target is not None:
            self._target = np.asarray(target, float)

    def resume(self) -> tuple[bool, str]:
        """RESUME at the last tick's time: refused while a fault persists; a transport to
        resume is checked for reach from the joints where they stopped."""
        if self._last is None:
            return False, "no tick yet: nothing to resume"
        t, eta, q, wire_length = self._last
        faults = list(self.faults)
        if not faults and self.fsm.resume_to is State.CRANE_TRANSPORT and self._target is not None:
            faults = self._reach(self._target, eta, q, wire_length)
        return self.fsm.resume(t, faults)

    def abort(self) -> tuple[bool, str]:
        """ABORT at the last tick's time (or 0 before the first tick)."""
        return self.fsm.abort(self._last[0] if self._last is not None else 0.0)

    def decision(self) -> FsmDecision:
        fsm = self.fsm
        en = fsm.enabled
        return FsmDecision(fsm.state.value, fsm.reason, fsm.state_since,
                           {"transport": en.transport, "sway": en.sway, "station_keeping": en.station_keeping,
                            "wire_control": en.wire_control})


# -- what the supervisor reads and publishes (one description: node and headless loop) ----------

#: The tick's inputs, name -> (topic, decoder of its CDR bytes) (see crane_control_node.tick.INPUTS).
INPUTS = {
    "tip": (T.CRANE_TIP, decode_point_xyz),
    "spreader": (T.SPREADER_ODOM, lambda data: decode_odometry(data).position),
    "winch": (T.WINCH_STATE, decode_winch_joint),
    "ship": (T.SHIP_ODOM, decode_odometry),
    "joints": (T.CRANE_JOINT_STATES, decode_crane_joints),
}
NODE_NAME = "fsm_node"


def tick_inputs(logic: FsmTick, t: float, inputs: dict, target, faults=()) -> FsmDecision:
    """:meth:`FsmTick.tick` from the decoded :data:`INPUTS` of tick ``t`` (s) and the
    external faults (the command watchdog's reasons)."""
    winch, ship = inputs["winch"], inputs["ship"]
    return logic.tick(t, tip=inputs["tip"], spreader=inputs["spreader"],
                      wire_tension=float(winch.effort[0]) if len(winch.effort) else float("nan"), target=target,
                      eta=np.concatenate([ship.position, ship.rpy]), q=inputs["joints"].position,
                      wire_length=float(winch.position[0]) if len(winch.position) else float("nan"),
                      faults=list(faults))


class FsmOutputs:
    """What ``fsm_node`` publishes for each decision, as (topic, CDR bytes): ``/fsm/status``
    stamped t_k every tick (the controllers wait for it); when the state changes,
    ``/fsm/state`` (latched) and the state with its reason on ``/diagnostics`` (ERROR for
    HOLD and ABORTED, else OK)."""

    TOPICS = (T.FSM_STATUS, T.FSM_STATE, T.DIAGNOSTICS)

    def __init__(self):
        self.state = None        # the last state published on /fsm/state

    def messages(self, t: float, d: FsmDecision) -> list:
        msgs = [(T.FSM_STATUS, encode_fsm_status(t, d.state, d.reason, d.since, d.enabled,
                                                 getattr(d, "job_values", None)))]
        if d.state != self.state:
            self.state = d.state
            level = "ERROR" if d.state in (State.HOLD.value, State.ABORTED.value) else "OK"
            msgs += [(T.FSM_STATE, encode_string(d.state)),
                     (T.DIAGNOSTICS, encode_diagnostic_array(t, [(level, NODE_NAME, d.state, {"reason": d.reason})]))]
        return msgs

    @staticmethod
    def diagnostic(t: float, level: str, message: str, values: dict) -> tuple:
        """A ``/diagnostics`` status of the supervisor (service answers, ignored targets)."""
        return T.DIAGNOSTICS, encode_diagnostic_array(t, [(level, NODE_NAME, message, values)])
