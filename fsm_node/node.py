"""``fsm_node``: the supervisory state machine as a thin ROS 2 node over
:class:`fsm_node.tick.FsmTick`.

Each tick it waits for ``/crane/tip``, ``/spreader/odom`` and ``/winch/state`` stamped t_k,
decides, and publishes ``/fsm/status`` stamped t_k (the controllers wait for it) and
``/fsm/state`` when the state changes (transient local: late joiners get the current one).
Parameters: ``scenario``, ``model_params``, ``mode`` (empty = the scenario's).
"""
from __future__ import annotations

import numpy as np

import msgs_py.convert as cv
from msgs_py import topics as T
from msgs_py.runtime import node_main
from msgs_py.sync import StampSync

from rclpy.node import Node

from crane_control_node.tick import CraneTick
from revolt_sim_node.closed_loop import controller_options
from revolt_sim_node.model import load_params
from revolt_sim_node.scenario import load_scenario

from .tick import FsmTick


class FsmNode(Node):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("fsm_node", context=context, parameter_overrides=parameter_overrides or [])
        self.declare_parameter("scenario", "integrated")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = load_scenario(g("scenario"))
        model = load_params(g("model_params") or scenario.params_file)
        opts = controller_options(scenario, g("mode") or None)
        duration = max(CraneTick(model, model.simulation.control_period, p2p_table=opts["p2p_table"]).controller.p2p.t_f)
        self.logic = FsmTick(model, mode=opts["mode"], transport_duration=duration, start_state=scenario.fsm_start,
                             end_after=scenario.fsm_end, sway_time_max=scenario.sway_time_max)
        self.target = None
        self.sync = StampSync(("tip", "spreader", "winch"))
        self._last_state = None
        sub = lambda spec, cb: self.create_subscription(spec.msg_class(), spec.name, cb, spec.qos.to_rclpy())  # noqa: E731
        pub = lambda spec: self.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())  # noqa: E731
        self._subs = [
            sub(T.CRANE_TIP, lambda m: self._put("tip", m, cv.point_to_numpy(m).xyz)),
            sub(T.SPREADER_ODOM, lambda m: self._put("spreader", m, cv.odometry_to_numpy(m).position)),
            sub(T.WINCH_STATE, lambda m: self._put("winch", m, cv.joint_state_to_numpy(m, (T.WINCH_JOINT,)))),
            sub(T.LOADING_TARGET, self._on_target),
        ]
        self.pub_status = pub(T.FSM_STATUS)
        self.pub_state = pub(T.FSM_STATE)
        self.pub_diag = pub(T.DIAGNOSTICS)

    def _on_target(self, msg) -> None:
        xyz = cv.point_to_numpy(msg).xyz
        if np.all(np.isfinite(xyz)):
            self.target = xyz

    def _put(self, name, msg, value) -> None:
        inputs = self.sync.put(name, cv.time_to_ns(msg.header.stamp), value)
        if inputs is not None:
            self._tick(cv.time_to_seconds(msg.header.stamp), inputs)

    def _tick(self, t: float, inp: dict) -> None:
        winch = inp["winch"]
        tension = float(winch.effort[0]) if len(winch.effort) else float("nan")
        d = self.logic.tick(t, tip=inp["tip"], spreader=inp["spreader"], wire_tension=tension, target=self.target)
        self.pub_status.publish(cv.fsm_status(t, d.state, d.reason, d.since, d.enabled))
        if d.state != self._last_state:
            self._last_state = d.state
            self.pub_state.publish(cv.fsm_state(d.state))
            self.get_logger().info(f"t = {t:.2f} s: {d.state} ({d.reason})")
            self.pub_diag.publish(cv.diagnostic_array(t, [("OK", "fsm_node", d.state, {"reason": d.reason})]))


def main(args=None) -> int:
    return node_main(lambda: FsmNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
