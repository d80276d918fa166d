"""One control tick of the anti-heeling ballast (pure): the pump command from the list, the
crane's joints and the tanks' transfer.

``ballast_node`` maps its topics onto :meth:`BallastTick.tick` through :data:`INPUTS` and
:func:`tick_inputs` and publishes what :class:`BallastOutputs` says; the headless closed loop
uses the same three.
"""
from __future__ import annotations

import math

from msgs_py import topics as T
from msgs_py.codecs import (decode_ballast_joint, decode_crane_joints, decode_fsm_status, decode_odometry,
                            encode_ballast_pump_cmd)
from revolt_model import ModelParams

from control_common.anti_heel import clamp_transfer, crane_moments, levelling_transfer

from .ballast_controller import BallastCommand, BallastControlParams, BallastController

_LOCK, _HOIST, _TRANSPORT_LOADED, _SET_DOWN, _UNLOCK, _HOIST_EMPTY = T.JOB_STATES


#: The job's phases whose leg is the move's place leg (the pump prepares for it from LOCK on).
PLACE_PHASES = (_LOCK, _HOIST, _TRANSPORT_LOADED, _SET_DOWN)
#: The phases after a set-down: the pump prepares for the next move's pick leg.
NEXT_PHASES = (_UNLOCK, _HOIST_EMPTY)
#: A leg's transport (pick leg, place leg), the hoist before it (its schedule may begin there)
#: and the phases before the hoist (the schedule's first value).
TRANSPORTS = ("CRANE_TRANSPORT", _TRANSPORT_LOADED)
HOISTS = (_HOIST, _HOIST_EMPTY)
WAITS = ("STANDBY", _LOCK, _UNLOCK)


def schedule_time(state: str, since: float, t: float, schedule, transport_since: float | None = None) -> float:
    """s on a leg's transfer schedule at tick ``t`` (s) in ``state`` entered at ``since``: from
    the transport's start in it and in the sway damping after it (``transport_since``: when the
    leg's transport began), from the schedule's start (``schedule.start`` ≤ 0 s) in the hoist
    before it, the start before that; ``inf`` after that and in HOLD (the go-to-target law then:
    in HOLD the crane stands where the schedule cannot know)."""
    if state in TRANSPORTS:
        return t - since
    if state == "SWAY_COMPENSATION" and transport_since is not None:
        return t - transport_since
    if state in HOISTS:
        return min(0.0, schedule.start + (t - since))
    if state in WAITS:
        return schedule.start
    return math.inf


class BallastTick:
    """``list_limit`` (deg, the scenario's), ``final_transfer`` (kg: the plan's levelling
    transfer of the move's end pose), ``load_mass`` (kg at the tip).  ``legs`` (a job): each
    leg's (kind, levelling transfer of its end pose, transfer schedule or None), in order; the
    tick then follows the job's phase, its start and the hook load in ``/fsm/status``
    (:meth:`leg_of`, :func:`schedule_time`)."""

    def __init__(self, model_params: ModelParams, dt: float, params: BallastControlParams, *, list_limit: float,
                 final_transfer: float, load_mass: float, legs=None):
        self.controller = BallastController(model_params, params, list_limit=list_limit,
                                            final_transfer=final_transfer, load_mass=load_mass, dt=dt)
        self.legs = None if legs is None else list(legs)
        self.spreader_mass = model_params.spreader.mass
        self.leg = 0
        self.transport_since: float | None = None   # s, when the leg's transport began (its schedule's 0)
        self.held = False           # the leg has been in HOLD: the go-to-target law for the rest of it

    def leg_of(self, state: str, move: int, hook_mass: float) -> int | None:
        """The leg whose end the pump prepares for (None: the job is done, level where the crane is)."""
        if state == "HOLD":
            return self.leg
        if state == "STANDBY":
            return 0 if move == 0 and self.leg == 0 else None
        if state in PLACE_PHASES or (state == "SWAY_COMPENSATION" and hook_mass > self.spreader_mass):
            leg = 2 * move + 1
        elif state in NEXT_PHASES:
            leg = 2 * move + 2
            if state == _HOIST_EMPTY and leg == self.leg + 2:     # a move's last tick names the next move
                leg = self.leg
        else:
            leg = 2 * move
        return leg if leg < len(self.legs) else None

    def tick(self, t: float, *, roll: float, joints, transfer: float, fsm=None) -> BallastCommand:
        c = self.controller
        schedule, at = None, math.nan
        if self.legs is not None and fsm is not None and fsm.job:
            hook = float(fsm.job.get("hook_mass") or self.spreader_mass)
            leg = self.leg_of(fsm.state, int(fsm.job.get("move") or 0), hook)
            c.load_mass = hook
            if leg is None:         # done: level the ship with the crane where it is
                c.final_transfer = clamp_transfer(c.model_params, levelling_transfer(
                    c.model_params, crane_moments(c.model, joints, hook)))
            else:
                if leg != self.leg:
                    self.transport_since, self.held = None, False
                self.leg = leg
                self.held = self.held or fsm.state == "HOLD"
                _, c.final_transfer, schedule = self.legs[leg]
                if fsm.state in TRANSPORTS:
                    self.transport_since = fsm.since
                if self.held:       # after a HOLD the crane restarts from where it stopped: not the schedule's path
                    schedule = None
                elif schedule is not None:
                    at = schedule_time(fsm.state, fsm.since, t, schedule, self.transport_since)
        return c.update(roll, joints, transfer, schedule, at)


#: The tick's inputs, name -> (topic, decoder of its CDR bytes).
INPUTS = {
    "ship": (T.SHIP_ODOM, decode_odometry),
    "joints": (T.CRANE_JOINT_STATES, decode_crane_joints),
    "ballast": (T.BALLAST_STATE, decode_ballast_joint),
}


#: In a job: the FSM's status too (the job's phase, move and hook load).
JOB_INPUTS = dict(INPUTS, fsm=(T.FSM_STATUS, decode_fsm_status))


def tick_inputs(logic: BallastTick, t: float, inputs: dict) -> BallastCommand:
    """:meth:`BallastTick.tick` from the decoded :data:`INPUTS` (a job: :data:`JOB_INPUTS`) of tick ``t`` (s)."""
    return logic.tick(t, roll=float(inputs["ship"].rpy[0]), joints=inputs["joints"].position,
                      transfer=float(inputs["ballast"].position[0]), fsm=inputs.get("fsm"))


class BallastOutputs:
    """What ``ballast_node`` publishes for each tick: ``/ballast/pump_cmd``."""

    COMMAND = T.BALLAST_PUMP_CMD
    DEBUG = ()

    def messages(self, t: float, cmd: BallastCommand) -> list:
        return [(T.BALLAST_PUMP_CMD, encode_ballast_pump_cmd(t, cmd.flow))]
