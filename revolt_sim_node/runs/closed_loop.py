"""A scenario run without ROS: the plant and the three tick adapters in one Python loop.

Exactly the per-tick code the node graph runs (``CraneTick``, ``WinchTick``, ``FsmTick``),
in the same order as the lockstep graph (FSM decides on the state of tick k, the
controllers command tick k with that decision), for batch studies, tuning and tests.

    python -m revolt_sim_node.runs.closed_loop --scenario integrated [--controller thesis] [--bag OUT.mcap]
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from control_common import linalg

from ..model import Simulation, load_params, warm_up
from .profile import make_ticks, resolve_profile
from .scenario import Scenario, ScenarioError, scenario_from_args
from .summary import RunSummary, summarize


def scenario_model_params(scenario: Scenario):
    """The plant parameters of ``scenario``: its override file, the container on its target."""
    return load_params(scenario.params_file).replace(container__top_centre=tuple(scenario.target))


@dataclass
class Trace:
    t: list = field(default_factory=list)
    spreader: list = field(default_factory=list)
    tip: list = field(default_factory=list)
    roll: list = field(default_factory=list)
    fsm_times: list = field(default_factory=list)
    fsm_states: list = field(default_factory=list)


def run(scenario: Scenario, *, mode: str | None = None, settle: float = 2.0,
        bag=None) -> tuple[RunSummary, Trace, Simulation]:
    """Run ``scenario`` to completion (STANDBY after wire control, plus ``settle`` s) or its duration.

    ``bag`` (path, optional): also record the run as the node graph would
    (:class:`revolt_sim_node.runs.headless_bag.ClosedLoopBag`).
    """
    p = scenario_model_params(scenario)
    warm_up(p)                 # the plant's compiled kernel, before anything times a tick
    sim = Simulation(p, joints=scenario.joints, wire_length=scenario.wire_length)
    crane, winch, fsm = make_ticks(scenario, resolve_profile(scenario, mode), p, sim.control_period)
    linalg.warm_up()           # the controllers' compiled helpers, before the first tick
    rec = None
    if bag is not None:
        from .headless_bag import ClosedLoopBag
        rec = ClosedLoopBag(bag, scenario)
    target = np.asarray(scenario.target, float)
    tr = Trace()
    end = scenario.duration
    visited_wire = False
    wall0 = time.perf_counter()
    n = int(round(scenario.duration / sim.control_period))
    for _ in range(n + 1):
        t = sim.time
        eta, nu, q = sim.ship_pose, sim.ship_twist, sim.joint_angles
        spreader, tip = sim.spreader_position, sim.crane_tip
        tr.t.append(t)
        tr.spreader.append(spreader)
        tr.tip.append(tip)
        tr.roll.append(eta[3])
        if rec is not None:
            rec.state(sim)
        if t > end + 1e-9 or sim.tick >= n:
            break
        d = fsm.tick(t, tip=tip, spreader=spreader, wire_tension=sim.wire_tension, target=target, eta=eta, q=q,
                     wire_length=sim.wire_length)
        if not tr.fsm_states or d.state != tr.fsm_states[-1]:
            tr.fsm_times.append(d.since)
            tr.fsm_states.append(d.state)
        visited_wire |= d.state == "WIRE_CONTROL"
        if visited_wire and d.state == "STANDBY" and end == scenario.duration:
            end = min(scenario.duration, t + settle)
        c = crane.tick(t, state=d.state, since=d.since, enabled=d.enabled, eta=eta, nu=nu, q=q,
                       spreader=spreader, target=target)
        payout, wcmd = winch.tick(t, wire_control=d.enabled["wire_control"], wire_length=sim.wire_length,
                                  tip_z=tip[2], target=target, state=d.state)
        if rec is not None:
            rec.fsm(t, d)
            rec.crane(t, c, crane.controller)
            rec.winch(t, payout, wcmd, winch.controller)
        sim.step_checked(c.joint_rates, payout, external=scenario.ship_wrench(t),
                         spreader_force=scenario.spreader_force(t))
    wall = time.perf_counter() - wall0
    if rec is not None:
        if sim.tick >= n:
            rec.finished(sim, wall)
        rec.close()
    summary = summarize(t=tr.t, spreader=tr.spreader, tip=tr.tip, roll=tr.roll, fsm_times=tr.fsm_times,
                        fsm_states=tr.fsm_states, container_top=target, spreader_height=p.spreader.height,
                        container_size=(p.container.length, p.container.width), wall_time=wall,
                        gravity=p.environment.gravity)
    return summary, tr, sim


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Run a scenario headless (no ROS) and print the summary.")
    ap.add_argument("--scenario", default="integrated")
    ap.add_argument("--controller", choices=("thesis", "improved"), default=None)
    ap.add_argument("--no-sway-comp", action="store_true")
    ap.add_argument("--no-heave-comp", action="store_true")
    ap.add_argument("--target", nargs=3, type=float)
    ap.add_argument("--duration", type=float)
    ap.add_argument("--settle", type=float, default=2.0, help="seconds to keep running after touchdown")
    ap.add_argument("--bag", default=None, help="also record the run as the node graph would (MCAP file)")
    args = ap.parse_args(argv)
    if args.bag is not None and not args.bag.endswith(".mcap"):
        print(f"closed_loop: --bag must name an .mcap file, got {args.bag}", file=sys.stderr)
        return 2
    try:
        sc = scenario_from_args(args)
    except ScenarioError as exc:
        print(f"closed_loop: {exc}", file=sys.stderr)
        return 2
    summary, _, _ = run(sc, mode=args.controller, settle=args.settle, bag=args.bag)
    for line in summary.lines():
        print(line)
    return 0 if summary.landed or not sc.expects_landing else 1


if __name__ == "__main__":
    raise SystemExit(main())
