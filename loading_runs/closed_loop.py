"""A scenario run without ROS: the four nodes' per-tick code in one Python loop.

:class:`ClosedLoop` runs, tick by tick and in the lockstep graph's order, exactly what the
node graph runs: the simulator's :class:`~revolt_sim_node.sim_tick.SimTick` publishes the
state of tick k as CDR bytes; the FSM decides on it (its inputs decoded from those bytes
with the decoders its node uses, ``fsm_node.tick.INPUTS``), and its status bytes go to the
crane and winch ticks the same way; their command bytes are decoded as the simulator node
decodes them, and the plant integrates to k+1.  Every message either engine publishes comes
from the one description next to each tick, so the headless bag (``--bag``) has the graph's
topics, counts and bytes, and the run ends at the same tick (:mod:`.completion`).  For
batch studies, tuning and tests (~50x real time).

    python -m loading_runs.closed_loop --scenario integrated [--controller thesis] [--bag OUT.mcap]
        [--hs M --tp S --heading DEG --seed N]
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from control_common import linalg
from ballast_node import tick as ballast_io
from crane_control_node import tick as crane_io
from fsm_node import job as job_io
from fsm_node import tick as fsm_io
from msgs_py import topics as T
from msgs_py.codecs import (decode_joint_state, decode_point_stamped, decode_rotator_torque, decode_stamp_ns, decode_twistlock_cmd,
                            encode_empty,
                            encode_time)
from msgs_py.records import WatchdogEntry
from msgs_py.timing import ns_to_seconds, seconds_to_ns
from winch_node import tick as winch_io

from revolt_model import Simulation, load_params, warm_up
from revolt_sim_node.sim_tick import COMMAND_TOPICS, SimTick
from .completion import SETTLE, Completion
from .profile import ControllerProfile, ballast_tick, make_ticks, resolve_profile
from .scenario import Scenario, ScenarioError, add_sea_state_arguments, add_switch_arguments, scenario_from_args
from .summary import RunSummary, SummaryTap


def scenario_model_params(scenario: Scenario):
    """The plant parameters of ``scenario``: its override file, the container on its target."""
    return load_params(scenario.params_file).replace(container__top_centre=tuple(scenario.target))


@dataclass
class Trace:
    """Plant truth per tick (not through messages): for tests and plots of internal state."""
    t: list = field(default_factory=list)
    spreader: list = field(default_factory=list)
    tip: list = field(default_factory=list)
    roll: list = field(default_factory=list)
    fsm_times: list = field(default_factory=list)
    fsm_states: list = field(default_factory=list)
    ballast: list = field(default_factory=list)     # kg, water moved to port (0 without ballast)


def _decode(inputs: dict, data: dict, decoded: dict | None = None, shared=frozenset()) -> dict:
    """Each input of ``inputs`` decoded from the tick's ``data`` (topic name -> bytes).

    ``decoded`` (the tick's, (topic, decoder) -> value) and ``shared`` (the (topic, decoder) pairs
    that several nodes' inputs have): what another node decodes from the same bytes with the same
    decoder is decoded once a tick, and each node gets its own copy of the value (new arrays and
    dicts, the same numbers), as its own decoder gives it in the graph."""
    out = {}
    for name, (spec, decode) in inputs.items():
        key = (spec.name, decode)
        if key not in shared:
            out[name] = decode(data[spec.name])
            continue
        value = decoded.get(key)
        if value is None:
            value = decoded[key] = decode(data[spec.name])
        out[name] = _fresh(value)
    return out


def _own(v):
    kind = type(v)
    return v.copy() if kind is np.ndarray else dict(v) if kind is dict else v


def _fresh(value):
    """A copy of a decoded value whose arrays and dicts (the value, or its fields) are new; the
    numbers, str and tuples of str in it are shared (immutable)."""
    kind = type(value)
    if kind is np.ndarray or kind is dict:
        return _own(value)
    if isinstance(value, tuple):
        items = [_own(v) for v in value]
        return kind._make(items) if hasattr(kind, "_fields") else kind(items)
    return value


def _shared(*inputs: dict) -> frozenset:
    """The (topic, decoder) pairs that more than one of these nodes' inputs have."""
    seen, twice = set(), set()
    for node in inputs:
        for spec, decode in node.values():
            key = (spec.name, decode)
            (twice if key in seen else seen).add(key)
    return frozenset(twice)


class ClosedLoop:
    """One headless run of ``scenario``; :meth:`step` advances one tick, :meth:`run` to the end.

    ``record(spec, data)``: called with every message the graph would publish (a bag, a tap).
    ``summary`` / ``trace``: keep the series of
    :meth:`summary` / :attr:`trace` (both grow with the run; a soak turns them off)."""

    def __init__(self, scenario: Scenario, *, mode: str | None = None, profile: ControllerProfile | None = None,
                 settle: float = SETTLE, record: Callable[[T.TopicSpec, bytes], None] | None = None,
                 summary: bool = True, trace: bool = True):
        self.scenario = scenario
        self.model_params = p = scenario_model_params(scenario)
        warm_up(p)                 # the plant's compiled kernel, before anything times a tick
        linalg.warm_up()           # the controllers' compiled helpers
        self.sim = Simulation(p, joints=scenario.joints, wire_length=scenario.wire_length,
                              waves=scenario.wave_field(p.environment.gravity), hydrodynamics=scenario.hydrodynamics,
                              mooring=scenario.mooring, wind=scenario.wind_field(), current=scenario.current,
                              ballast=scenario.ballast is not None, rotator=scenario.rotator is not None)
        self.dt = self.sim.control_period
        self.period_ns = seconds_to_ns(self.dt)
        self.sim_tick = SimTick(self.sim, scenario)
        self.profile = profile or resolve_profile(scenario, mode)
        self.crane, self.winch, self.fsm = make_ticks(scenario, self.profile, p, self.dt)
        self.job = bool(scenario.job)
        self.crane_out, self.winch_out = crane_io.CraneOutputs(), winch_io.WinchOutputs()
        self.fsm_out = job_io.JobOutputs() if self.job else fsm_io.FsmOutputs()
        self.ballast = ballast_tick(scenario, self.profile, p, self.dt)     # None without ballast
        self.ballast_out = ballast_io.BallastOutputs()
        self.inputs = self.sim_tick.command_inputs
        self._ballast_inputs = None if self.ballast is None else (
            ballast_io.JOB_INPUTS if self.ballast.legs is not None else ballast_io.INPUTS)
        self._shared = _shared(job_io.JOB_INPUTS if self.job else fsm_io.INPUTS, crane_io.INPUTS, winch_io.INPUTS,
                               self._ballast_inputs or {})
        self.completion = Completion(scenario.duration, settle)
        self.record = record
        # the optional topics (markers, setpoints, errors) only when someone records them,
        # as the nodes build them only when someone subscribes
        self.wanted = (lambda spec: True) if record is not None else (lambda spec: False)
        self.trace = Trace() if trace else None
        self.tap = SummaryTap() if summary else None
        self.finished = False
        self.last_decision = None
        self.wall_time = 0.0
        # what the graph publishes before tick 0: the latched target (the nodes read it back),
        # the launcher's start gate, the simulator's first watchdog report
        spec, data = self.sim_tick.target_message()
        self.target = decode_point_stamped(data).xyz
        self._emit([(spec, data), (T.SIM_START, encode_empty()), self.sim_tick.watchdog_message(
            [WatchdogEntry(name, COMMAND_TOPICS[name].name, False, 0, 0.0) for name in self.inputs])])

    def _emit(self, msgs) -> None:
        for spec, data in msgs:
            if self.tap is not None:
                self.tap.put(spec.name, data)
            if self.record is not None:
                self.record(spec, data)

    def step(self) -> bool:
        """One tick (state, FSM, controllers, integration); False once the run has ended."""
        if self.finished:
            return False
        wall0 = time.perf_counter()
        sim, tr = self.sim, self.trace
        if tr is not None:
            tr.ballast.append(sim.ballast_transfer)
            tr.t.append(sim.time)
            tr.spreader.append(sim.spreader_position)
            tr.tip.append(sim.crane_tip)
            tr.roll.append(sim.ship_pose[3])
        state = self.sim_tick.state_messages(wanted=self.wanted)
        self._emit(state)
        data = {spec.name: d for spec, d in state}
        t = ns_to_seconds(decode_stamp_ns(data[T.CRANE_TIP.name]))   # the tick's time as the nodes read it
        decoded = {}                    # topic and decoder -> value, this tick's (_decode)
        if self.job:
            d = job_io.job_tick_inputs(self.fsm, t, _decode(job_io.JOB_INPUTS, data, decoded, self._shared))
        else:
            d = fsm_io.tick_inputs(self.fsm, t, _decode(fsm_io.INPUTS, data, decoded, self._shared), self.target)
        self.last_decision = d
        if tr is not None and (not tr.fsm_states or d.state != tr.fsm_states[-1]):
            tr.fsm_times.append(d.since)
            tr.fsm_states.append(d.state)
        fsm_msgs = self.fsm_out.messages(t, d)
        self._emit(fsm_msgs)
        data.update({spec.name: b for spec, b in fsm_msgs if spec is T.FSM_STATUS})
        if self.completion.update(t, d.state, d.since):       # the launcher's stop request
            self._emit([(T.SIM_STOP, encode_time(self.completion.end_time))])
        out = crane_io.tick_inputs(self.crane, t, _decode(crane_io.INPUTS, data, decoded, self._shared), self.target)
        crane_msgs = self.crane_out.messages(t, out, self.crane.controller.trajectory, self.wanted)
        winch_inputs = _decode(winch_io.INPUTS, data, decoded, self._shared)
        rate, cmd = winch_io.tick_inputs(self.winch, t, winch_inputs, self.target)
        winch_msgs = self.winch_out.messages(t, rate, cmd, self.winch, winch_inputs["tip"], self.wanted)
        ballast_msgs = []
        if self.ballast is not None:
            ballast_msgs = self.ballast_out.messages(t, ballast_io.tick_inputs(
                self.ballast, t, _decode(self._ballast_inputs, data, decoded, self._shared)))
        self._emit(crane_msgs + winch_msgs + ballast_msgs)
        if sim.tick >= self.completion.last_tick(self.period_ns):   # the last tick is answered: the simulator finishes
            self._emit([self.sim_tick.finished_message({name: 0 for name in self.inputs})])
            self.finished = True
            self.wall_time += time.perf_counter() - wall0
            return False
        # the commands as the simulator node decodes them
        rates = decode_joint_state(crane_msgs[0][1], T.CRANE_JOINTS).velocity
        payout = decode_joint_state(winch_msgs[0][1], (T.WINCH_JOINT,)).velocity
        flow = decode_joint_state(ballast_msgs[0][1], (T.BALLAST_JOINT,)).velocity[0] if ballast_msgs else 0.0
        twistlock = next((decode_twistlock_cmd(b) for spec, b in fsm_msgs if spec is T.TWISTLOCK_CMD), None)
        torque = decode_rotator_torque(crane_msgs[0][1]) if self.sim_tick.rotator else None
        for text in self.sim_tick.step(rates, float(payout[0]), float(flow), twistlock, rotator_torque=torque):
            self._emit([self.sim_tick.diagnostic("WARN", text)])
        self.wall_time += time.perf_counter() - wall0
        return True

    def run(self) -> RunSummary:
        """Step to the end; the summary (from the run's messages, as the launcher computes it)."""
        while self.step():
            pass
        return self.summary()

    def summary(self) -> RunSummary:
        if self.tap is None:
            raise ValueError("this ClosedLoop keeps no summary series (summary=False)")
        return self.tap.summary(self.scenario, self.model_params, wall_time=self.wall_time,
                                end_time=self.completion.end_time, profile=self.profile)


def run(scenario: Scenario, *, mode: str | None = None, settle: float = SETTLE,
        bag=None) -> tuple[RunSummary, Trace, Simulation]:
    """Run ``scenario`` to completion (STANDBY after wire control, plus ``settle`` s) or its duration.

    ``bag`` (path, optional): also record the run as the node graph would
    (:class:`loading_runs.headless_bag.ClosedLoopBag`).
    """
    rec = None
    if bag is not None:
        from .headless_bag import ClosedLoopBag
        rec = ClosedLoopBag(bag)
    loop = ClosedLoop(scenario, mode=mode, settle=settle, record=None if rec is None else rec.put)
    try:
        summary = loop.run()
    finally:
        if rec is not None:
            rec.close()
    return summary, loop.trace, loop.sim


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Run a scenario headless (no ROS) and print the summary.")
    ap.add_argument("--scenario", default="integrated")
    ap.add_argument("--controller", choices=("thesis", "improved"), default=None)
    add_switch_arguments(ap)
    add_sea_state_arguments(ap)
    ap.add_argument("--target", nargs=3, type=float)
    ap.add_argument("--duration", type=float)
    ap.add_argument("--settle", type=float, default=SETTLE, help="seconds to keep running after touchdown")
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
    if sc.job:                  # a job run: done, every box on its target (no single landing)
        return 0 if summary.job_done else 1
    return 0 if summary.landed or not sc.expects_landing else 1


if __name__ == "__main__":
    raise SystemExit(main())
