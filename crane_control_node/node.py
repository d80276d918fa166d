"""``crane_control_node``: point-to-point transport, sway compensation and crane-tip station
keeping as a thin ROS 2 node over :class:`crane_control_node.tick.CraneTick`.

Each tick it waits for ``/revolt/odom``, ``/crane/joint_states``, ``/spreader/odom`` and the
FSM's ``/fsm/status`` stamped t_k, then publishes ``/crane/joint_rate_cmd`` stamped t_k and
its setpoints and errors (``/crane_control/*``, only when someone listens).

Parameters: ``scenario`` (name or path: controller mode, point-to-point table, start wire
length), ``model_params`` (plant override), ``mode`` (``thesis``/``improved``, empty = the
scenario's), ``sway_compensation`` (false = the thesis' runs without it).
"""
from __future__ import annotations

import numpy as np

from control_common import linalg
from msgs_py import topics as T
from msgs_py.codecs import (decode_fsm_status, decode_joint_state, decode_odometry, encode_joint_rate_cmd,
                            encode_joint_reference, encode_point_stamped, encode_vector3_stamped)
from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.messages import p2p_goal
from msgs_py.ros.runtime import node_main

from revolt_sim_node.model import load_params, warm_up
from revolt_sim_node.runs.profile import crane_tick, resolve_profile
from revolt_sim_node.runs.scenario import load_scenario


class CraneControlNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("crane_control_node", ("ship", "joints", "spreader", "fsm"), context=context,
                         parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        self.declare_parameter("sway_compensation", True)
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = load_scenario(g("scenario"))
        model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, sway_compensation=bool(g("sway_compensation")))
        self.logic = crane_tick(scenario, profile, model, model.simulation.control_period)
        # compile / load numba's cache now, not in tick 0: on a cold cache the kernel and the
        # DLS inverse compile for seconds, and the simulator waits only so long for a first answer
        warm_up(model, simulation=False)
        linalg.warm_up()
        self._trajectory = None
        self._subs = [
            self.input(T.SHIP_ODOM, "ship", decode_odometry),
            self.input(T.CRANE_JOINT_STATES, "joints", lambda d: decode_joint_state(d, T.CRANE_JOINTS)),
            self.input(T.SPREADER_ODOM, "spreader", lambda d: decode_odometry(d).position),
            self.input(T.FSM_STATUS, "fsm", decode_fsm_status),
        ]
        pub = self.advertise
        self.pub_cmd = pub(T.JOINT_RATE_CMD)
        self.debug = {spec.name: pub(spec) for spec in (T.TIP_SETPOINT, T.TIP_ERROR, T.STATION_KEEPING_CMD, T.SWAY_ERROR,
                                                         T.SWAY_CMD, T.JOINT_REFERENCE, T.P2P_GOAL)}

    def on_tick(self, t: float, inp: dict) -> None:
        ship, joints, fsm = inp["ship"], inp["joints"], inp["fsm"]
        eta = np.concatenate([ship.position, ship.rpy])
        nu = np.concatenate([ship.linear, ship.angular])
        out = self.logic.tick(t, state=fsm.state, since=fsm.since, enabled=fsm.enabled, eta=eta, nu=nu,
                              q=joints.position, spreader=inp["spreader"], target=self.target)
        self.pub_cmd.publish(encode_joint_rate_cmd(t, out.joint_rates))
        self._publish_debug(t, out)

    def _publish_debug(self, t: float, out) -> None:
        d = self.debug
        live = lambda spec: d[spec.name].get_subscription_count() > 0  # noqa: E731
        if out.tip_setpoint is not None and live(T.TIP_SETPOINT):
            d[T.TIP_SETPOINT.name].publish(encode_point_stamped(t, out.tip_setpoint))
        cmd = out.command.tip if out.command is not None else None
        if cmd is not None:
            for spec, value in ((T.TIP_ERROR, cmd.e_station_keeping), (T.STATION_KEEPING_CMD, cmd.u_station_keeping),
                                (T.SWAY_ERROR, cmd.e_sway), (T.SWAY_CMD, cmd.u_sway)):
                if live(spec):
                    d[spec.name].publish(encode_vector3_stamped(t, value))
        if out.q_ref is not None and live(T.JOINT_REFERENCE):
            d[T.JOINT_REFERENCE.name].publish(encode_joint_reference(t, out.q_ref, out.qd_ref, out.qdd_ref))
        traj = self.logic.controller.trajectory
        if traj is not None and traj is not self._trajectory:
            self._trajectory = traj
            c = traj.constraints
            d[T.P2P_GOAL.name].publish(p2p_goal(t, c.q_i, c.qd_i, c.qdd_i, c.q_f, c.qd_f, c.qdd_f, traj.duration))


def main(args=None) -> int:
    return node_main(lambda: CraneControlNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
