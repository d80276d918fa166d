"""``ballast_node``: the anti-heeling ballast as a thin ROS 2 node over
:class:`ballast_node.tick.BallastTick`.

Each tick it waits for ``/revolt/odom``, ``/crane/joint_states`` and ``/ballast/state`` stamped
t_k, then publishes ``/ballast/pump_cmd`` stamped t_k (a lockstep input of the simulator in a
ballast run).  Parameters: ``scenario`` (its ``ballast:`` block: the list limit and the pacing),
``model_params``, ``mode`` (the crane's mode: the planned move the pump prepares for is the
crane's).
"""
from __future__ import annotations

from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_model import load_params
from loading_runs.profile import ballast_tick, resolve_profile
from loading_runs.scenario import node_scenario

from msgs_py.sync import StampSync

from .tick import INPUTS, JOB_INPUTS, BallastOutputs, tick_inputs


class BallastNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("ballast_node", tuple(INPUTS), context=context, parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated_ballast")
        # the launcher's validated copy of the scenario (loading_runs.graph.hand_over_scenarios); "": load `scenario`
        self.declare_parameter("scenario_json", "")
        self.declare_parameter("model_params", "")
        self.declare_parameter("mode", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = node_scenario(g("scenario"), g("scenario_json"))
        if scenario.ballast is None:
            raise ValueError(f"scenario {scenario.source} has no 'ballast:' block: nothing for ballast_node to do")
        self.model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None)
        self.logic = ballast_tick(scenario, profile, self.model, self.model.simulation.control_period)
        self.outputs = BallastOutputs()
        inputs = JOB_INPUTS if self.logic.legs is not None else INPUTS    # a job: its phase too
        self.sync = StampSync(tuple(inputs))
        self._subs = [self.input(spec, name, decode) for name, (spec, decode) in inputs.items()]
        self.advertise_all((BallastOutputs.COMMAND,) + BallastOutputs.DEBUG)

    def on_tick(self, t: float, inp: dict) -> None:
        self.publish_all(self.outputs.messages(t, tick_inputs(self.logic, t, inp)))


def main(args=None) -> int:
    return node_main(lambda: BallastNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
