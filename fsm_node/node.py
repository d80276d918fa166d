"""``fsm_node``: the supervisory state machine as a thin ROS 2 node over
:class:`fsm_node.tick.FsmTick`.

Each tick it waits for ``/crane/tip``, ``/spreader/odom``, ``/winch/state``,
``/revolt/odom`` and ``/crane/joint_states`` stamped t_k, decides, and publishes
``/fsm/status`` stamped t_k (the controllers wait for it) and ``/fsm/state`` when the state
changes (transient local: late joiners get the current one), with the reason on
``/diagnostics`` (ERROR for HOLD and ABORTED).  ``/revolt_sim/watchdog`` (a controller's
commands stopped) is a fault that holds the FSM.  Services (std_srvs/Trigger):
``/fsm/resume`` and ``/fsm/abort`` (names in :mod:`msgs_py.topics`).
Parameters: ``scenario``, ``model_params``, ``mode`` (empty = the scenario's),
``fsm_params`` (override file of ``fsm.yaml``: limits, timer, margins; empty = none).
"""
from __future__ import annotations

import numpy as np

from msgs_py import topics as T
from msgs_py.codecs import decode_joint_state, decode_odometry, decode_point_stamped, encode_fsm_status
from msgs_py.ros import messages, service_class
from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_sim_node.model import load_params, warm_up
from revolt_sim_node.runs.profile import fsm_tick, resolve_profile
from revolt_sim_node.runs.scenario import load_scenario


class FsmNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("fsm_node", ("tip", "spreader", "winch", "ship", "joints"), context=context, parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        self.declare_parameter("fsm_params", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = load_scenario(g("scenario"))
        model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, fsm_params_file=g("fsm_params") or None)
        self.logic = fsm_tick(scenario, profile, model)
        warm_up(model, simulation=False)   # the planner's kinematics, compiled now and not in tick 0
        self.watchdog: dict[str, str] = {}     # lost command input -> reason
        self._last_state = None
        self._subs = [
            self.input(T.CRANE_TIP, "tip", lambda d: decode_point_stamped(d).xyz),
            self.input(T.SPREADER_ODOM, "spreader", lambda d: decode_odometry(d).position),
            self.input(T.WINCH_STATE, "winch", lambda d: decode_joint_state(d, (T.WINCH_JOINT,))),
            self.input(T.SHIP_ODOM, "ship", decode_odometry),
            self.input(T.CRANE_JOINT_STATES, "joints", lambda d: decode_joint_state(d, T.CRANE_JOINTS)),
            self.subscribe(T.WATCHDOG, self._on_watchdog),
        ]
        pub = self.advertise
        self.pub_status = pub(T.FSM_STATUS)
        self.pub_state = pub(T.FSM_STATE)
        self.pub_diag = pub(T.DIAGNOSTICS)
        self._t = 0.0
        self._services = [
            self.create_service(service_class(T.FSM_RESUME), T.FSM_RESUME.name, lambda req, res: self._trigger(res, self.logic.resume)),
            self.create_service(service_class(T.FSM_ABORT), T.FSM_ABORT.name, lambda req, res: self._trigger(res, self.logic.abort)),
        ]

    def _trigger(self, response, action):
        response.success, response.message = action()
        level = "OK" if response.success else "WARN"
        self.get_logger().info(f"{action.__name__}: {'done' if response.success else 'refused'}: {response.message}")
        self.pub_diag.publish(messages.diagnostic_array(self._t, [(level, "fsm_node", action.__name__, {"message": response.message})]))
        return response

    def _on_target(self, msg) -> None:
        xyz = messages.point_to_numpy(msg).xyz
        if not np.all(np.isfinite(xyz)):
            self.pub_diag.publish(messages.diagnostic_array(self._t, [("WARN", "fsm_node", "target ignored",
                                                                       {"reason": f"non-finite target {xyz.tolist()}"})]))
        super()._on_target(msg)

    def _on_watchdog(self, msg) -> None:
        for e in messages.command_watchdog_to_numpy(msg):
            if e.lost:
                self.watchdog[e.name] = f"{e.name} commands ({e.topic}) stopped at t = {e.since:.2f} s, the simulator holds the actuators"
            else:
                self.watchdog.pop(e.name, None)

    def on_tick(self, t: float, inp: dict) -> None:
        winch = inp["winch"]
        tension = float(winch.effort[0]) if len(winch.effort) else float("nan")
        ship = inp["ship"]
        self._t = t
        d = self.logic.tick(t, tip=inp["tip"], spreader=inp["spreader"], wire_tension=tension, target=self.target,
                            eta=np.concatenate([ship.position, ship.rpy]), q=inp["joints"].position,
                            wire_length=float(winch.position[0]) if len(winch.position) else float("nan"),
                            faults=list(self.watchdog.values()))
        self.pub_status.publish(encode_fsm_status(t, d.state, d.reason, d.since, d.enabled))
        if d.state != self._last_state:
            self._last_state = d.state
            self.pub_state.publish(messages.fsm_state(d.state))
            self.get_logger().info(f"t = {t:.2f} s: {d.state} ({d.reason})")
            level = "ERROR" if d.state in ("HOLD", "ABORTED") else "OK"
            self.pub_diag.publish(messages.diagnostic_array(t, [(level, "fsm_node", d.state, {"reason": d.reason})]))


def main(args=None) -> int:
    return node_main(lambda: FsmNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
