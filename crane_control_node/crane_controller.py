"""The crane side of one control tick: transport, hand-over, sway/station keeping → joint rates.

Ties together the pure pieces so that the ROS node only maps topics onto :meth:`update`:

* transport (FSM CRANE_TRANSPORT): the quintic joint-rate reference (app. P) from the
  joint state at :meth:`start_transport` to the IK of the tip target (body frame, at the
  ship pose of that moment, or at the predicted static heel of the final pose);
* feedback (SWAY_COMPENSATION / WIRE_CONTROL / HOLD): :class:`SwayStationKeeping`'s tip
  velocity, mapped to joint rates through R·J(q) by damped least squares;
* hand-over: thesis mode switches at once; improved mode blends the still-running
  transport rates into the feedback rates over ``handover_time`` (smoothstep);
* optional ship feed-forward: the joints cancel the tip velocity the ship's motion causes.

Thesis behaviour is the default (``crane_control.yaml``); ``crane_control_improved.yaml``
switches on the improved law, the heel-predicting IK and the feed-forward.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from revolt_sim_node.model import ShipCraneModel, static_equilibrium

from .config import CraneControlParams
from .inverse_kinematics import inverse_kinematics, world_to_body
from .sway_control import (SwayStationKeeping, TipCommand, blend_joint_rates, handover_weight, ship_induced_tip_velocity,
                           joint_rates_from_tip_velocity, limit_joint_rates)
from .trajectory import JointTrajectory, PointToPointConstraints


@dataclass(frozen=True)
class CraneCommand:
    """One tick's output."""
    joint_rates: np.ndarray          # rad/s, [slew, luff, knuckle] command
    transport_rates: np.ndarray      # rad/s, quintic reference q̇ (0 when not transporting)
    feedback_rates: np.ndarray       # rad/s, from the tip controller (0 when off)
    handover_weight: float           # -, weight of the feedback rates
    tip: TipCommand | None           # tip-controller details (None when off)
    transport_done: bool             # the quintic has reached its t_f


def ik_at_static_heel(model_params, tip_target_world, eta, wire_length: float, *, iterations: int,
                      slew_near: float | None = None) -> np.ndarray:
    """Joints (rad) that put the tip at a world point (m) once the ship has settled.

    The IK is body-frame; the ship's static equilibrium (heave, roll, pitch; x, y, ψ of
    ``eta`` kept) depends on the crane pose and on the spreader hanging on ``wire_length`` m
    of wire.  Start from the IK at ``eta`` and iterate IK ↔ equilibrium ``iterations`` times
    (a contraction, ~0.3x per iteration at the thesis container pose).
    """
    crane = model_params.crane
    eta = np.asarray(eta, dtype=float).copy()
    q = inverse_kinematics(world_to_body(tip_target_world, eta), crane, slew_near=slew_near)
    for _ in range(int(iterations)):
        eq = static_equilibrium(model_params, q, wire_length)
        eta[2:5] = (eq.heave, eq.roll, eq.pitch)
        q = inverse_kinematics(world_to_body(tip_target_world, eta), crane, slew_near=slew_near)
    return q


class CraneController:
    """Crane-side controller; see the module docstring.

    Parameters
    ----------
    params : CraneControlParams
    model : ShipCraneModel (for the crane geometry and the tip Jacobian)
    dt : float, s, control period
    p2p : PointToPointConstraints
        Rates, accelerations and durations of the move (Table 8 for the integrated run);
        its q_i / q_f are replaced by the joint state and the IK.
    mode : "thesis" | "improved", optional (overrides the YAML)
    """

    def __init__(self, params: CraneControlParams, model: ShipCraneModel, dt: float,
                 p2p: PointToPointConstraints, *, mode: str | None = None):
        self.params = params
        self.model = model
        self.dt = float(dt)
        self.p2p = p2p
        self.tip_controller = SwayStationKeeping(params, dt, model.params.environment.gravity, mode=mode)
        self.mode = self.tip_controller.mode
        self.trajectory: JointTrajectory | None = None
        self.t_transport = 0.0
        self._t_switch: float | None = None
        self._was_transport = False

    def final_joints(self, q_c, tip_target_world, eta, wire_length: float) -> np.ndarray:
        """IK of the world tip target (rad), at the ship pose chosen by ``transport.ik_ship_pose``.

        ``current``: at ``eta`` as it is now (thesis).  ``predicted``: at the static
        equilibrium (heave, roll, pitch; x, y, ψ kept) of the ship carrying the crane in the
        final pose and the spreader on ``wire_length`` m of wire, iterated with the IK.
        """
        q_c = np.asarray(q_c, dtype=float)
        n = int(self.params.transport.heel_iterations) if self.params.transport.ik_ship_pose == "predicted" else 0
        return ik_at_static_heel(self.model.params, tip_target_world, eta, wire_length, iterations=n, slew_near=q_c[0])

    def start_transport(self, t: float, q_c, tip_target_world, eta, wire_length: float) -> JointTrajectory:
        """Plan the point-to-point move at sim time ``t`` (s) from joints ``q_c`` (rad) to the
        world tip target (m), ship at pose ``eta``, ``wire_length`` m of wire out (for the
        heel prediction).  Raises ``UnreachableTarget``."""
        q_c = np.asarray(q_c, dtype=float)
        q_f = self.final_joints(q_c, tip_target_world, eta, wire_length)
        constraints = self.p2p.with_endpoints(q_i=q_c, q_f=q_f)
        if self.params.transport.accelerations == "directed":
            constraints = constraints.directed()
        self.trajectory = JointTrajectory(constraints)
        self.t_transport = float(t)
        return self.trajectory

    def update(self, t: float, *, q_c, R, tip, spreader, tip_setpoint, transport: bool, sway: bool,
               station_keeping: bool, ship_twist=None) -> CraneCommand:
        """Joint-rate command for sim time ``t`` (s) from the FSM's enable flags and the
        measurements: joints q_c (rad), R = R_world_body, and in the world frame the tip,
        the spreader CoG and the tip setpoint (m).  ``ship_twist`` ν (body frame, m/s and
        rad/s) is used by the ship feed-forward when ``sway_control.ship_feedforward`` is on."""
        zero = np.zeros(3)
        done = self.trajectory is not None and t - self.t_transport >= self.trajectory.duration
        feedback_on = bool(sway or station_keeping)
        if transport:
            self._t_switch = None
            w = 0.0
        elif feedback_on:
            if self._was_transport:
                self._t_switch = float(t)          # transport just ended: hand-over starts
            blend_time = self.params.sway_control.handover_time if self.mode == "improved" else 0.0
            w = 1.0 if self._t_switch is None else handover_weight(t - self._t_switch, blend_time)
        else:
            w = 0.0
        self._was_transport = bool(transport)

        qd_tr = zero
        if self.trajectory is not None and (transport or (feedback_on and w < 1.0)):
            _, qd_tr, _ = self.trajectory.evaluate(max(0.0, t - self.t_transport))
        tip_cmd = self.tip_controller.update(tip_setpoint, tip, spreader, sway=sway, station_keeping=station_keeping)
        qd_fb = zero
        if feedback_on:
            v_ship = None
            if self.params.sway_control.ship_feedforward == "on":
                if ship_twist is None:
                    raise ValueError("ship_feedforward is on: CraneController.update needs ship_twist ν")
                v_ship = ship_induced_tip_velocity(ship_twist, R, self.model.crane_tip(q_c))
            qd_fb = joint_rates_from_tip_velocity(tip_cmd.v_cmd, self.model.tip_jacobian(q_c), R,
                                                  self.params.joint_rates, v_ship)
        qd = blend_joint_rates(qd_tr, qd_fb, w) if feedback_on else qd_tr
        qd = limit_joint_rates(qd, self.params.joint_rates.rate_limit)
        return CraneCommand(joint_rates=qd, transport_rates=np.array(qd_tr, dtype=float), feedback_rates=qd_fb,
                            handover_weight=w, tip=tip_cmd if feedback_on else None, transport_done=bool(done))
