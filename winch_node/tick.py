"""One control tick of the winch side (pure): hold the wire until the FSM enables wire
control, then reference filter + heave compensation + winch PID down to the landing length
(or to a commanded length).  Each time wire control is enabled (again, e.g. RESUME after
HOLD) the controller restarts from the measured length and tip height; non-finite
measurements hold the winch (the FSM holds on them too).

``winch_node`` maps its topics onto :meth:`WinchTick.tick` through :data:`INPUTS` and
:func:`tick_inputs` and publishes what :class:`WinchOutputs` says; the headless closed loop
uses the same three.
"""
from __future__ import annotations

import math

import numpy as np

from msgs_py import topics as T
from msgs_py.records import status_landing, status_target, status_target_frame, status_wire_target
from msgs_py.codecs import (decode_fsm_status, decode_point_xyz, decode_winch_joint, encode_point_stamped,
                            encode_vector3_stamped, encode_winch_length_error, encode_winch_length_ref,
                            encode_winch_speed_cmd)
from revolt_model import ModelParams

from .winch_controller import (WinchCommand, WinchControlParams, WinchController, wire_bounce_period,
                               wire_length_for_landing, wire_length_to_set_down)


class WinchTick:
    def __init__(self, model_params: ModelParams, dt: float, params: WinchControlParams, *,
                 heave_compensation: bool = True, target_length: float | None = None):
        """``params``: the winch controller's parameters (the run's profile,
        :mod:`loading_runs.profile`); ``target_length`` (m, scenario
        ``wire_target_length``): lower to this unstretched length instead of the landing
        length computed from the target."""
        if target_length is not None and not (math.isfinite(target_length) and target_length > 0.0):
            raise ValueError(f"target wire length must be a positive number of metres, got {target_length!r}")
        self.target_length = None if target_length is None else float(target_length)
        self.model_params = model_params
        sp, g = model_params.spreader, model_params.environment.gravity
        self.params = params
        self.controller = WinchController(self.params, dt, heave_compensation=heave_compensation,
                                          static_stretch=sp.mass * g / model_params.wire.EA)
        self._enabled = False
        self._wire_target: float | None = None
        self._mode = (None, None, None)      # (wire target, standoff, speed) the controller was started for

    def tick(self, t: float, *, wire_control: bool, wire_length: float, tip_z: float, target,
             state: str = "", wire_target: float | None = None, target_frame: str | None = None,
             standoff: float | None = None, speed: float | None = None,
             hook_mass: float | None = None) -> tuple[float, WinchCommand | None]:
        """Payout command (m/s) and the controller's details (None while holding).

        The controller (re)starts whenever the FSM switches wire control on.  After a
        set-down (the FSM back in STANDBY once wire control has run) it keeps running on its
        reached reference with heave compensation: the ship rights itself when the container
        takes the load (~2.7° here), the tip rises ~1 m, and a winch that simply stopped
        would lift the spreader off again.  Non-finite measurements hold the winch.

        A job leg's landing (docs/landing.md), from ``/fsm/status``: over a ``target_frame`` ``ship``
        target the heave compensation is relative to the target's height (the spreader keeps its
        distance from the deck); ``standoff`` (m): the length that hangs the spreader's bottom this
        far above the target (the hover; the wire stretched by ``hook_mass`` kg); ``speed`` (m/s):
        the reference moves at that speed (the final drop to the set-down length, a lift-off to
        ``wire_target``) instead of the reference filter.  A change of any restarts the controller
        from the measured length.
        """
        finite = math.isfinite(wire_length) and math.isfinite(tip_z)
        c = self.controller
        landed = self._enabled and state == "STANDBY"
        if not finite or target is None or (not wire_control and not landed):
            self._enabled = False
            return 0.0, None
        top = float(np.asarray(target, float)[2])
        moving = target_frame == "ship"
        mode = (wire_target, standoff, speed)
        if not self._enabled or mode != self._mode:
            self._enabled = True
            self._wire_target = wire_target
            self._mode = mode
            p = self.model_params
            kw = dict(target_z=top if moving else None, speed=None if speed is None else abs(speed))
            # target length from the tip height measured now (not the setpoint: the tip may sit off it)
            if wire_target is not None:          # the loading job's hoist (fsm_node.job)
                if speed is not None:            # a lift-off's hoist stops over the loaded wire's bounce period
                    mass = p.spreader.mass if hook_mass is None else float(hook_mass)
                    kw["stop_time"] = wire_bounce_period(wire_target, mass, p.wire.EA)
                c.start(wire_length, tip_z, wire_target, **kw)
            elif self.target_length is not None:
                c.start(wire_length, tip_z, self.target_length, **kw)
            elif standoff is not None:           # the hover over a moving target
                mass = p.spreader.mass if hook_mass is None else float(hook_mass)
                c.start(wire_length, tip_z, wire_length_for_landing(tip_z, top + standoff, p.spreader.height, mass,
                                                                    p.wire.EA, p.environment.gravity), **kw)
            else:
                c.start(wire_length, tip_z, wire_length_to_set_down(tip_z, top, p.spreader.height,
                                                                    self.params.landing.slack), **kw)
        cmd = c.update(wire_length, tip_z, top if moving else None)
        return cmd.payout_rate, cmd


# -- what the winch side reads and publishes (one description: node and headless loop) ----------

#: The tick's inputs, name -> (topic, decoder of its CDR bytes) (see crane_control_node.tick.INPUTS).
INPUTS = {
    "winch": (T.WINCH_STATE, decode_winch_joint),
    "tip": (T.CRANE_TIP, decode_point_xyz),
    "fsm": (T.FSM_STATUS, decode_fsm_status),
}


def tick_inputs(logic: WinchTick, t: float, inputs: dict, target) -> tuple[float, WinchCommand | None]:
    """:meth:`WinchTick.tick` from the decoded :data:`INPUTS` of tick ``t`` (s)."""
    fsm = inputs["fsm"]
    standoff, speed = status_landing(fsm)
    mass = fsm.job.get("hook_mass", "") if fsm.job else ""
    return logic.tick(t, wire_control=fsm.enabled["wire_control"], wire_length=float(inputs["winch"].position[0]),
                      tip_z=float(inputs["tip"][2]), target=status_target(fsm, target), state=fsm.state,
                      wire_target=status_wire_target(fsm), target_frame=status_target_frame(fsm),
                      standoff=standoff, speed=speed, hook_mass=float(mass) if mass else None)


class WinchOutputs:
    """What ``winch_node`` publishes for each tick, as (topic, CDR bytes): ``/winch/speed_cmd``
    always; while wire control runs and ``wanted(topic)``: the length reference and error,
    the command's parts (x = the reference filter's rate fed forward, y = the PID's output,
    z = the heave offset's rate fed forward; x + y + z = the command) and the spreader
    setpoint (below the measured tip at the height the reference would hang the spreader:
    z_tip − L_ref (1 + m g / EA))."""

    COMMAND = T.WINCH_SPEED_CMD
    DEBUG = (T.WINCH_LENGTH_REF, T.WINCH_LENGTH_ERROR, T.WINCH_CMD_COMPONENTS, T.SPREADER_SETPOINT)

    def messages(self, t: float, rate: float, cmd: WinchCommand | None, logic: WinchTick, tip,
                 wanted=lambda spec: True) -> list:
        msgs = [(T.WINCH_SPEED_CMD, encode_winch_speed_cmd(t, rate))]
        if cmd is None:
            return msgs
        c = logic.controller
        if wanted(T.WINCH_LENGTH_REF):
            msgs.append((T.WINCH_LENGTH_REF, encode_winch_length_ref(t, cmd.length_reference, c.filter.v_d)))
        if wanted(T.WINCH_LENGTH_ERROR):
            msgs.append((T.WINCH_LENGTH_ERROR, encode_winch_length_error(t, cmd.error, 0.0)))
        if wanted(T.WINCH_CMD_COMPONENTS):
            msgs.append((T.WINCH_CMD_COMPONENTS, encode_vector3_stamped(
                t, (cmd.feedforward, cmd.feedback, cmd.heave_feedforward))))
        if wanted(T.SPREADER_SETPOINT):
            z = float(tip[2]) - cmd.length_reference * (1.0 + c.static_stretch)
            msgs.append((T.SPREADER_SETPOINT, encode_point_stamped(t, (float(tip[0]), float(tip[1]), z))))
        return msgs
