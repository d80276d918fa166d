"""The closed loop of the fault and soak tests: plant + the three tick adapters, no ROS.

Used by ``test_faults`` (unreachable target, roll limit, bad measurements) and ``test_soak``
(one hour in HOLD)."""
from __future__ import annotations

import dataclasses

import numpy as np

from revolt_sim_node.model import Simulation
from revolt_sim_node.runs.closed_loop import scenario_model_params
from revolt_sim_node.runs.profile import make_ticks, resolve_profile
from revolt_sim_node.runs.scenario import load_scenario


class Loop:
    """Plant + the three tick adapters in lockstep order (revolt_sim_node.runs.closed_loop.run, step by step)."""

    def __init__(self, target=None, **fsm_safety):
        self.sc = load_scenario("integrated", target=target)
        p = scenario_model_params(self.sc)
        self.sim = Simulation(p, joints=self.sc.joints, wire_length=self.sc.wire_length)
        self.crane, self.winch, self.fsm = make_ticks(self.sc, resolve_profile(self.sc), p, self.sim.control_period)
        self.fsm.safety = dataclasses.replace(self.fsm.safety, **fsm_safety)
        self.target = np.asarray(self.sc.target, float)

    def step(self, wrench=None):
        s = self.sim
        t, eta, q, tip, spr = s.time, s.ship_pose, s.joint_angles, s.crane_tip, s.spreader_position
        d = self.fsm.tick(t, tip=tip, spreader=spr, wire_tension=s.wire_tension, target=self.target, eta=eta, q=q,
                          wire_length=s.wire_length)
        c = self.crane.tick(t, state=d.state, since=d.since, enabled=d.enabled, eta=eta, nu=s.ship_twist, q=q,
                            spreader=spr, target=self.target)
        v, _ = self.winch.tick(t, wire_control=d.enabled["wire_control"], wire_length=s.wire_length, tip_z=tip[2],
                               target=self.target)
        s.step_checked(c.joint_rates, v, external=wrench)
        return d
