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
from msgs_py.ros import messages, service_class
from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_model import load_params, warm_up
from msgs_py.sync import StampSync
from loading_runs.profile import resolve_profile, supervisor_tick
from loading_runs.scenario import node_scenario

from .job import JOB_INPUTS, JobOutputs, job_tick_inputs
from .tick import INPUTS, FsmOutputs, tick_inputs


class FsmNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("fsm_node", tuple(INPUTS), context=context, parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        # the launcher's validated copy of the scenario (loading_runs.graph.hand_over_scenarios); "": load `scenario`
        self.declare_parameter("scenario_json", "")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        self.declare_parameter("fsm_params", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = node_scenario(g("scenario"), g("scenario_json"))
        model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, fsm_params_file=g("fsm_params") or None)
        self.job = bool(scenario.job)      # a job run: the job's supervisor (fsm_node.job) over the FSM
        self.logic = supervisor_tick(scenario, profile, model)
        warm_up(model, simulation=False)   # the planner's kinematics, compiled now and not in tick 0
        self.watchdog: dict[str, str] = {}     # lost command input -> reason
        self.outputs = JobOutputs() if self.job else FsmOutputs()
        inputs = JOB_INPUTS if self.job else INPUTS
        self.sync = StampSync(tuple(inputs))
        self._subs = [self.input(spec, name, decode) for name, (spec, decode) in inputs.items()]
        self._subs.append(self.subscribe(T.WATCHDOG, self._on_watchdog))
        self.advertise_all(type(self.outputs).TOPICS)
        self._t = 0.0
        self._services = [
            self.create_service(service_class(T.FSM_RESUME), T.FSM_RESUME.name, lambda req, res: self._trigger(res, self.logic.resume)),
            self.create_service(service_class(T.FSM_ABORT), T.FSM_ABORT.name, lambda req, res: self._trigger(res, self.logic.abort)),
        ]

    def _trigger(self, response, action):
        response.success, response.message = action()
        level = "OK" if response.success else "WARN"
        self.get_logger().info(f"{action.__name__}: {'done' if response.success else 'refused'}: {response.message}")
        self.publish_all([FsmOutputs.diagnostic(self._t, level, action.__name__, {"message": response.message})])
        return response

    def _on_target(self, msg) -> None:
        xyz = messages.point_to_numpy(msg).xyz
        if not np.all(np.isfinite(xyz)):
            self.publish_all([FsmOutputs.diagnostic(self._t, "WARN", "target ignored",
                                                 {"reason": f"non-finite target {xyz.tolist()}"})])
        super()._on_target(msg)

    def _on_watchdog(self, msg) -> None:
        for e in messages.command_watchdog_to_numpy(msg):
            if e.lost:
                self.watchdog[e.name] = f"{e.name} commands ({e.topic}) stopped at t = {e.since:.2f} s, the simulator holds the actuators"
            else:
                self.watchdog.pop(e.name, None)

    def on_tick(self, t: float, inp: dict) -> None:
        self._t = t
        before = self.outputs.state
        if self.job:
            d = job_tick_inputs(self.logic, t, inp, self.watchdog.values())
        else:
            d = tick_inputs(self.logic, t, inp, self.target, self.watchdog.values())
        self.publish_all(self.outputs.messages(t, d))
        if d.state != before:
            self.get_logger().info(f"t = {t:.2f} s: {d.state} ({d.reason})")


def main(args=None) -> int:
    return node_main(lambda: FsmNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
