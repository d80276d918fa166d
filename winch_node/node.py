"""``winch_node``: wire lowering with heave compensation as a thin ROS 2 node over
:class:`winch_node.tick.WinchTick`.

Each tick it waits for ``/winch/state``, ``/crane/tip`` and ``/fsm/status`` stamped t_k,
then publishes ``/winch/speed_cmd`` stamped t_k (and ``/winch/*`` references and errors
when someone listens).  Parameters: ``scenario``, ``model_params``, ``mode`` and the run's
switches ``sway_compensation`` and ``heave_compensation`` (``all`` | ``crane`` | ``winch`` |
``none``, or true / false), resolved into the same profile as the crane node's
(:func:`loading_runs.profile.resolve_profile`); this node's part of heave
compensation is the tip's rise in the length reference and its rate fed forward.
"""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_model import load_params
from loading_runs.profile import resolve_profile, winch_tick
from loading_runs.scenario import node_scenario

from .tick import INPUTS, WinchOutputs, tick_inputs


class WinchNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("winch_node", tuple(INPUTS), context=context, parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        # the launcher's validated copy of the scenario (loading_runs.graph.hand_over_scenarios); "": load `scenario`
        self.declare_parameter("scenario_json", "")
        self.declare_parameter("model_params", "")
        self.declare_parameter("sway_compensation", True)
        self.declare_parameter("heave_compensation", "all", ParameterDescriptor(dynamic_typing=True))
        self.declare_parameter("mode", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = node_scenario(g("scenario"), g("scenario_json"))
        self.model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, sway_compensation=bool(g("sway_compensation")),
                                  heave_compensation=g("heave_compensation"))
        self.logic = winch_tick(scenario, profile, self.model, self.model.simulation.control_period)
        self.outputs = WinchOutputs()
        self._subs = [self.input(spec, name, decode) for name, (spec, decode) in INPUTS.items()]
        self.advertise_all((WinchOutputs.COMMAND,) + WinchOutputs.DEBUG)

    def on_tick(self, t: float, inp: dict) -> None:
        rate, cmd = tick_inputs(self.logic, t, inp, self.target)
        self.publish_all(self.outputs.messages(t, rate, cmd, self.logic, inp["tip"], self.live))


def main(args=None) -> int:
    return node_main(lambda: WinchNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
