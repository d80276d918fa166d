"""``winch_node``: wire lowering with heave compensation as a thin ROS 2 node over
:class:`winch_node.tick.WinchTick`.

Each tick it waits for ``/winch/state``, ``/crane/tip`` and ``/fsm/status`` stamped t_k,
then publishes ``/winch/speed_cmd`` stamped t_k (and ``/winch/*`` references and errors
when someone listens).  Parameters: ``scenario``, ``model_params``,
``heave_compensation`` (false = the thesis' runs without it).
"""
from __future__ import annotations


from msgs_py import topics as T
from msgs_py.codecs import (decode_fsm_status, decode_joint_state, decode_point_stamped, encode_vector3_stamped,
                            encode_winch_length_error, encode_winch_length_ref, encode_winch_speed_cmd)
from msgs_py.ros.lockstep_node import LockstepNode
from msgs_py.ros.runtime import node_main

from revolt_sim_node.model import load_params
from revolt_sim_node.runs.profile import resolve_profile, winch_tick
from revolt_sim_node.runs.scenario import load_scenario


class WinchNode(LockstepNode):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("winch_node", ("winch", "tip", "fsm"), context=context, parameter_overrides=parameter_overrides)
        self.declare_parameter("scenario", "integrated")
        self.declare_parameter("model_params", "")
        self.declare_parameter("heave_compensation", True)
        self.declare_parameter("mode", "")
        g = lambda name: self.get_parameter(name).value  # noqa: E731
        scenario = load_scenario(g("scenario"))
        self.model = load_params(g("model_params") or scenario.params_file)
        profile = resolve_profile(scenario, g("mode") or None, heave_compensation=bool(g("heave_compensation")))
        self.logic = winch_tick(scenario, profile, self.model, self.model.simulation.control_period)
        self._subs = [
            self.input(T.WINCH_STATE, "winch", lambda d: decode_joint_state(d, (T.WINCH_JOINT,))),
            self.input(T.CRANE_TIP, "tip", lambda d: decode_point_stamped(d).xyz),
            self.input(T.FSM_STATUS, "fsm", decode_fsm_status),
        ]
        pub = self.advertise
        self.pub_cmd = pub(T.WINCH_SPEED_CMD)
        self.debug = {spec.name: pub(spec) for spec in (T.WINCH_LENGTH_REF, T.WINCH_LENGTH_ERROR,
                                                         T.WINCH_CMD_COMPONENTS, T.SPREADER_SETPOINT)}

    def on_tick(self, t: float, inp: dict) -> None:
        winch, tip, fsm = inp["winch"], inp["tip"], inp["fsm"]
        L = float(winch.position[0])
        rate, cmd = self.logic.tick(t, wire_control=fsm.enabled["wire_control"], wire_length=L, tip_z=float(tip[2]),
                                    target=self.target, state=fsm.state)
        self.pub_cmd.publish(encode_winch_speed_cmd(t, rate))
        if cmd is None:
            return
        d = self.debug
        live = lambda spec: d[spec.name].get_subscription_count() > 0  # noqa: E731
        if live(T.WINCH_LENGTH_REF):
            d[T.WINCH_LENGTH_REF.name].publish(encode_winch_length_ref(t, cmd.length_reference, self.logic.controller.filter.v_d))
        if live(T.WINCH_LENGTH_ERROR):
            d[T.WINCH_LENGTH_ERROR.name].publish(encode_winch_length_error(t, cmd.error, 0.0))
        if live(T.WINCH_CMD_COMPONENTS):
            pid = self.logic.controller.pid
            d[T.WINCH_CMD_COMPONENTS.name].publish(encode_vector3_stamped(t, (0.0, pid.output, 0.0)))


def main(args=None) -> int:
    return node_main(lambda: WinchNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
