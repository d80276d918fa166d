"""``crane_control_node``: point-to-point transport, sway compensation and crane-tip station
keeping as a thin ROS 2 node over :class:`crane_control_node.tick.CraneTick`.

Each tick it waits for ``/revolt/odom``, ``/crane/joint_states``, ``/spreader/odom`` and the
FSM's ``/fsm/status`` stamped t_k, then publishes ``/crane/joint_rate_cmd`` stamped t_k and
its setpoints and errors (``/crane_control/*``, only when someone listens).

Parameters: ``scenario`` (name or path: controller mode, point-to-point table, start wire
length), ``model_params`` (plant override), ``mode`` (``thesis``/``improved``, empty = the
scenario's) and the run's switches, which both controller nodes get and resolve into the
same profile (:func:`loading_runs.profile.resolve_profile`): ``sway_compensation``
(false: no sway damping) and ``heave_compensation`` (``all`` | ``crane`` | ``winch`` |
``none``, or true / false: which side compensates heave; this node's part is the vertical
ship feed-forward).
"""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from control_common import linalg
from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_model import load_params, warm_up
from loading_runs.profile import crane_tick, resolve_profile
from loading_runs.scenario import node_scenario

from .tick import INPUTS, CraneOutputs, tick_inputs


class CraneControlNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("crane_control_node", tuple(INPUTS), context=context,
                         parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        # the launcher's validated copy of the scenario (loading_runs.graph.hand_over_scenarios); "": load `scenario`
        self.declare_parameter("scenario_json", "")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        self.declare_parameter("sway_compensation", True)
        self.declare_parameter("heave_compensation", "all", ParameterDescriptor(dynamic_typing=True))
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = node_scenario(g("scenario"), g("scenario_json"))
        model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, sway_compensation=bool(g("sway_compensation")),
                                  heave_compensation=g("heave_compensation"))
        self.logic = crane_tick(scenario, profile, model, model.simulation.control_period)
        # compile / load numba's cache now, not in tick 0: on a cold cache the kernel and the
        # DLS inverse compile for seconds, and the simulator waits only so long for a first answer
        warm_up(model, simulation=False)
        linalg.warm_up()
        self.outputs = CraneOutputs()
        self._subs = [self.input(spec, name, decode) for name, (spec, decode) in INPUTS.items()]
        self.advertise_all((CraneOutputs.COMMAND,) + CraneOutputs.DEBUG)

    def on_tick(self, t: float, inp: dict) -> None:
        out = tick_inputs(self.logic, t, inp, self.target)
        self.publish_all(self.outputs.messages(t, out, self.logic.controller.trajectory, self.live))


def main(args=None) -> int:
    return node_main(lambda: CraneControlNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
