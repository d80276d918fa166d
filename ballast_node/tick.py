"""One control tick of the anti-heeling ballast (pure): the pump command from the list, the
crane's joints and the tanks' transfer.

``ballast_node`` maps its topics onto :meth:`BallastTick.tick` through :data:`INPUTS` and
:func:`tick_inputs` and publishes what :class:`BallastOutputs` says; the headless closed loop
uses the same three.
"""
from __future__ import annotations

from msgs_py import topics as T
from msgs_py.codecs import decode_joint_state, decode_odometry, encode_ballast_pump_cmd
from revolt_sim_node.model import ModelParams

from .ballast_controller import BallastCommand, BallastControlParams, BallastController


class BallastTick:
    """``list_limit`` (deg, the scenario's), ``final_transfer`` (kg: the plan's levelling
    transfer of the move's end pose), ``load_mass`` (kg at the tip)."""

    def __init__(self, model_params: ModelParams, dt: float, params: BallastControlParams, *, list_limit: float,
                 final_transfer: float, load_mass: float):
        self.controller = BallastController(model_params, params, list_limit=list_limit,
                                            final_transfer=final_transfer, load_mass=load_mass, dt=dt)

    def tick(self, t: float, *, roll: float, joints, transfer: float) -> BallastCommand:
        return self.controller.update(roll, joints, transfer)


#: The tick's inputs, name -> (topic, decoder of its CDR bytes).
INPUTS = {
    "ship": (T.SHIP_ODOM, decode_odometry),
    "joints": (T.CRANE_JOINT_STATES, lambda data: decode_joint_state(data, T.CRANE_JOINTS)),
    "ballast": (T.BALLAST_STATE, lambda data: decode_joint_state(data, (T.BALLAST_JOINT,))),
}


def tick_inputs(logic: BallastTick, t: float, inputs: dict) -> BallastCommand:
    """:meth:`BallastTick.tick` from the decoded :data:`INPUTS` of tick ``t`` (s)."""
    return logic.tick(t, roll=float(inputs["ship"].rpy[0]), joints=inputs["joints"].position,
                      transfer=float(inputs["ballast"].position[0]))


class BallastOutputs:
    """What ``ballast_node`` publishes for each tick: ``/ballast/pump_cmd``."""

    COMMAND = T.BALLAST_PUMP_CMD
    DEBUG = ()

    def messages(self, t: float, cmd: BallastCommand) -> list:
        return [(T.BALLAST_PUMP_CMD, encode_ballast_pump_cmd(t, cmd.flow))]
