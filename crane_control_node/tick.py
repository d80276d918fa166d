"""One control tick of the crane side, from measurements and the FSM decision (pure).

``crane_control_node`` maps its topics onto :meth:`CraneTick.tick`; the headless closed
loop (:mod:`revolt_sim_node.runs.closed_loop`) calls the same method, so both run the same code.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from revolt_sim_node.model import ModelParams, tip_in_world
from revolt_sim_node.model.rotations import rot_zyx

from .config import CraneControlParams
from .crane_controller import CraneCommand, CraneController
from control_common.inverse_kinematics import UnreachableTarget, tip_setpoint_above
from control_common.transport import TransportPlanner

@dataclass(frozen=True)
class CraneTickOutput:
    joint_rates: np.ndarray          # rad/s command
    tip: np.ndarray                  # measured tip, world (m), from the joints and the ship pose
    tip_setpoint: np.ndarray | None  # desired tip, world (m)
    command: CraneCommand | None     # controller details (None when idle)
    q_ref: np.ndarray | None         # point-to-point reference of this tick (rad, rad/s, rad/s²)
    qd_ref: np.ndarray | None
    qdd_ref: np.ndarray | None


class CraneTick:
    def __init__(self, model_params: ModelParams, dt: float, params: CraneControlParams, planner: TransportPlanner, *,
                 sway_compensation: bool = True, station_keeping: bool = True, wire_length: float | None = None):
        """``params``: the crane controller's parameters (the run's profile,
        :mod:`revolt_sim_node.runs.profile`); ``planner``: the transport planner (the FSM
        checks reach with the same one).  ``sway_compensation`` / ``station_keeping`` false
        switch that loop off in every state (the thesis' runs without sway compensation,
        §8.3; the crane standing still while the wire is controlled, §8.4)."""
        self.params = params
        self.model = planner.model
        self.controller = CraneController(params, planner, dt)
        self.sway_compensation = bool(sway_compensation)
        self.station_keeping = bool(station_keeping)
        self.wire_length = float(wire_length if wire_length is not None else model_params.wire.initial_length)
        self._transport_since = math.nan
        self.plan_error = ""       # why the last transport could not be planned ("" = planned)

    @property
    def transport_duration(self) -> float:
        return self.controller.planner.duration

    def tick(self, t: float, *, state: str, since: float, enabled: dict, eta, nu, q, spreader,
             target) -> CraneTickOutput:
        eta = np.asarray(eta, float)
        q = np.asarray(q, float)
        R = rot_zyx(eta[3], eta[4], eta[5])
        tip = tip_in_world(eta, q, self.model.P)
        if target is None:
            return CraneTickOutput(np.zeros(3), tip, None, None, None, None, None)
        tip_sp = tip_setpoint_above(target, self.params.setpoint.tip_clearance)
        if enabled.get("transport") and since != self._transport_since:
            self._transport_since = since
            try:       # the FSM checks reach before it starts; this keeps the joints still if it could not
                self.controller.start_transport(since, q, tip_sp, eta, self.wire_length)
                self.plan_error = ""
            except UnreachableTarget as exc:
                self.controller.trajectory = None
                self.plan_error = str(exc)
        cmd = self.controller.update(t, q_c=q, R=R, tip=tip, spreader=np.asarray(spreader, float), tip_setpoint=tip_sp,
                                     transport=bool(enabled.get("transport")),
                                     sway=bool(enabled.get("sway")) and self.sway_compensation,
                                     station_keeping=bool(enabled.get("station_keeping")) and self.station_keeping,
                                     ship_twist=np.asarray(nu, float))
        q_ref = qd_ref = qdd_ref = None
        if self.controller.trajectory is not None:
            q_ref, qd_ref, qdd_ref = self.controller.trajectory.evaluate(max(0.0, t - self.controller.t_transport))
        return CraneTickOutput(cmd.joint_rates, tip, cmd.tip_setpoint, cmd, q_ref, qd_ref, qdd_ref)
