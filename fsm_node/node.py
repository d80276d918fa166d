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
from msgs_py.lockstep_node import LockstepNode

from crane_control_node.tick import CraneTick
from revolt_sim_node.closed_loop import controller_options
from revolt_sim_node.model import load_params
from revolt_sim_node.scenario import load_scenario

from .tick import FsmTick


class FsmNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("fsm_node", ("tip", "spreader", "winch"), context=context, parameter_overrides=parameter_overrides)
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
        self._last_state = None
        self._subs = [
            self.input(T.CRANE_TIP, "tip", lambda m: cv.point_to_numpy(m).xyz),
            self.input(T.SPREADER_ODOM, "spreader", lambda m: cv.odometry_to_numpy(m).position),
            self.input(T.WINCH_STATE, "winch", lambda m: cv.joint_state_to_numpy(m, (T.WINCH_JOINT,))),
        ]
        pub = self.advertise
        self.pub_status = pub(T.FSM_STATUS)
        self.pub_state = pub(T.FSM_STATE)
        self.pub_diag = pub(T.DIAGNOSTICS)

    def on_tick(self, t: float, inp: dict) -> None:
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
