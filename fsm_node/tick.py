"""One tick of the supervisor (pure): measurements → FSM inputs → decision.

``fsm_node`` maps its topics onto :meth:`FsmTick.tick`; the headless closed loop calls the
same method.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from crane_control_node.config import load_crane_control_params
from crane_control_node.inverse_kinematics import tip_setpoint_above
from revolt_sim_node.model import ModelParams

from .fsm import DEFAULT_FSM_FILE, FsmInputs, LoadingFSM, State, load_fsm_params

MODES = {"thesis": None, "improved": DEFAULT_FSM_FILE.parent / "fsm_improved.yaml"}


@dataclass(frozen=True)
class FsmDecision:
    state: str
    reason: str
    since: float      # s
    enabled: dict     # transport / sway / station_keeping / wire_control -> bool


class FsmTick:
    def __init__(self, model_params: ModelParams, *, mode: str = "improved", transport_duration: float,
                 start_state: str = "CRANE_TRANSPORT", end_after: str = "WIRE_CONTROL",
                 sway_time_max: float | None = None, params_file=None):
        """``end_after``: the run's last phase (scenario ``fsm_end``); ``sway_time_max`` (s,
        inf = never) overrides the parameter file's t_max (scenario ``sway_time_max``)."""
        if mode not in MODES:
            raise ValueError(f"controller mode must be one of {', '.join(MODES)}, got {mode!r}")
        params = load_fsm_params(params_file if params_file is not None else MODES[mode])
        if sway_time_max is not None:
            params = dataclasses.replace(params, sway_time_max=float(sway_time_max))
        self.fsm = LoadingFSM(params, end_after=State(end_after))
        self.clearance = load_crane_control_params().setpoint.tip_clearance
        self.model_params = model_params
        self.transport_duration = float(transport_duration)
        self.start_state = State(start_state)
        self._target = None

    def tick(self, t: float, *, tip, spreader, wire_tension: float, target) -> FsmDecision:
        fsm = self.fsm
        if target is not None:
            target = np.asarray(target, float)
            new_target = self._target is None or not np.array_equal(target, self._target)
            self._target = target
            sp, g = self.model_params.spreader, self.model_params.environment.gravity
            tip_sp = tip_setpoint_above(target, self.clearance)
            transport_done = fsm.state is State.CRANE_TRANSPORT and t - fsm.state_since >= self.transport_duration
            inputs = FsmInputs(tip_error=tuple(tip_sp - np.asarray(tip, float)),
                               spreader_clearance=float(spreader[2]) - 0.5 * sp.height - float(target[2]),
                               wire_tension=float(wire_tension), spreader_weight=sp.mass * g,
                               start=new_target and self.start_state is State.CRANE_TRANSPORT,
                               transport_done=transport_done)
            if new_target and self.start_state in (State.SWAY_COMPENSATION, State.WIRE_CONTROL) and fsm.state is State.STANDBY:
                fsm.start_in(t, self.start_state, f"scenario starts in {self.start_state.value}")
            else:
                fsm.update(t, inputs)
        en = fsm.enabled
        return FsmDecision(fsm.state.value, fsm.reason, fsm.state_since,
                           {"transport": en.transport, "sway": en.sway, "station_keeping": en.station_keeping,
                            "wire_control": en.wire_control})
