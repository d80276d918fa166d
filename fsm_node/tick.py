"""One tick of the supervisor (pure): measurements → FSM inputs → decision.

``fsm_node`` maps its topics onto :meth:`FsmTick.tick`; the headless closed loop calls the
same method.  Every tick the faults of :mod:`fsm_node.safety` are collected; in an active
state (or when a new target would start one) any fault sends the FSM to HOLD with the
reasons.  :meth:`FsmTick.resume` / :meth:`FsmTick.abort` are the RESUME and ABORT requests.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from crane_control_node.config import load_crane_control_params
from crane_control_node.inverse_kinematics import tip_setpoint_above
from revolt_sim_node.model import ModelParams

from .fsm import ACTIVE, DEFAULT_FSM_FILE, FsmInputs, LoadingFSM, State, load_fsm_files
from .safety import non_finite, plant_faults, reach_faults

MODES = {"thesis": None, "improved": DEFAULT_FSM_FILE.parent / "fsm_improved.yaml"}


@dataclass(frozen=True)
class FsmDecision:
    state: str
    reason: str
    since: float      # s
    enabled: dict     # transport / sway / station_keeping / wire_control -> bool


class FsmTick:
    """Parameters: ``planner`` — an object with ``final_joints(q, tip_target, eta,
    wire_length)`` (the crane controller's, so the reach check plans exactly as the crane
    will) or None (no reach check); ``params_file`` — an override of ``fsm.yaml`` (any of
    its sections, ``fsm`` and ``safety``)."""

    def __init__(self, model_params: ModelParams, *, mode: str = "improved", transport_duration: float,
                 start_state: str = "CRANE_TRANSPORT", end_after: str = "WIRE_CONTROL",
                 sway_time_max: float | None = None, params_file=None, planner=None):
        """``end_after``: the run's last phase (scenario ``fsm_end``); ``sway_time_max`` (s,
        inf = never) overrides the parameter file's t_max (scenario ``sway_time_max``)."""
        if mode not in MODES:
            raise ValueError(f"controller mode must be one of {', '.join(MODES)}, got {mode!r}")
        files = load_fsm_files(params_file if params_file is not None else MODES[mode])
        params = files["fsm"]
        if sway_time_max is not None:
            params = dataclasses.replace(params, sway_time_max=float(sway_time_max))
        self.fsm = LoadingFSM(params, end_after=State(end_after))
        self.safety = files["safety"]
        self.clearance = load_crane_control_params().setpoint.tip_clearance
        self.model_params = model_params
        self.transport_duration = float(transport_duration)
        self.start_state = State(start_state)
        self.planner = planner
        self._tip_height = None
        if planner is not None:
            self._tip_height = lambda q: float(planner.model.crane_tip(q)[2])
        self._target = None
        self._last = None          # (t, eta, q, wire_length) of the last tick, for RESUME
        self.faults: list[str] = []

    def _reach(self, target, eta, q, wire_length) -> list[str]:
        if self.planner is None or eta is None or q is None or wire_length is None:
            return []
        tip_sp = tip_setpoint_above(target, self.clearance)
        return reach_faults(lambda: self.planner.final_joints(q, tip_sp, eta, wire_length),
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
        weight = sp.mass * g
        if not found:
            found += plant_faults(fsm.state, self.safety, roll=None if eta is None else float(eta[3]),
                                  tension=float(wire_tension), weight=weight)
        self._last = (t, eta, q, wire_length)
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
