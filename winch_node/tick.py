"""One control tick of the winch side (pure): hold the wire until the FSM enables wire
control, then reference filter + heave compensation + winch PID down to the landing length
(or to a commanded length).  Each time wire control is enabled (again, e.g. RESUME after
HOLD) the controller restarts from the measured length and tip height; non-finite
measurements hold the winch (the FSM holds on them too).

``winch_node`` maps its topics onto :meth:`WinchTick.tick`; the headless closed loop calls
the same method.
"""
from __future__ import annotations

import math

import numpy as np

from revolt_sim_node.model import ModelParams

from .winch_controller import WinchCommand, WinchControlParams, WinchController, wire_length_to_set_down


class WinchTick:
    def __init__(self, model_params: ModelParams, dt: float, params: WinchControlParams, *,
                 heave_compensation: bool = True, target_length: float | None = None):
        """``params``: the winch controller's parameters (the run's profile,
        :mod:`revolt_sim_node.runs.profile`); ``target_length`` (m, scenario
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

    def tick(self, t: float, *, wire_control: bool, wire_length: float, tip_z: float, target,
             state: str = "") -> tuple[float, WinchCommand | None]:
        """Payout command (m/s) and the controller's details (None while holding).

        The controller (re)starts whenever the FSM switches wire control on.  After a
        set-down (the FSM back in STANDBY once wire control has run) it keeps running on its
        reached reference with heave compensation: the ship rights itself when the container
        takes the load (~2.7° here), the tip rises ~1 m, and a winch that simply stopped
        would lift the spreader off again.  Non-finite measurements hold the winch.
        """
        finite = math.isfinite(wire_length) and math.isfinite(tip_z)
        c = self.controller
        landed = self._enabled and state == "STANDBY"
        if not finite or target is None or (not wire_control and not landed):
            self._enabled = False
            return 0.0, None
        if not self._enabled:
            self._enabled = True
            p = self.model_params
            top = float(np.asarray(target, float)[2])
            # target length from the tip height measured now (not the setpoint: the tip may sit off it)
            if self.target_length is not None:
                c.start(wire_length, tip_z, self.target_length)
            else:
                c.start(wire_length, tip_z, wire_length_to_set_down(tip_z, top, p.spreader.height, self.params.landing.slack))
        cmd = c.update(wire_length, tip_z)
        return cmd.payout_rate, cmd
