"""Run supervision for ``loading_run``: the monitor node, child processes, the summary."""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from collections import deque
from pathlib import Path

import numpy as np

import msgs_py.convert as cv
from msgs_py import topics as T
from msgs_py.runtime import make_executor

from rclpy.node import Node

from .model import load_params
from .summary import RunSummary, summarize

COMPLETE = "operation complete"


class MonitorNode(Node):
    """Collects the series the summary needs and decides when the run is over."""

    def __init__(self, scenario, *, settle: float = 2.0, context=None):
        super().__init__("loading_monitor", context=context)
        self.scenario = scenario
        self.settle = float(settle)
        self.samples: dict[int, dict] = {}
        self.fsm_times: list[float] = []
        self.fsm_states: list[str] = []
        self.visited_wire_control = False
        self.complete_at = math.nan
        self.sim_finished = False
        self.last_t = 0.0
        self.done_reason = ""
        sub = lambda spec, cb: self.create_subscription(spec.msg_class(), spec.name, cb, spec.qos.to_rclpy())  # noqa: E731
        self._subs = [
            sub(T.SPREADER_ODOM, self._on_spreader), sub(T.CRANE_TIP, self._on_tip),
            sub(T.SHIP_ODOM, self._on_ship), sub(T.FSM_STATUS, self._on_fsm), sub(T.DIAGNOSTICS, self._on_diag),
        ]

    def _sample(self, msg) -> dict:
        ns = cv.time_to_ns(msg.header.stamp)
        self.last_t = max(self.last_t, ns * 1e-9)
        return self.samples.setdefault(ns, {})

    def _on_spreader(self, msg):
        self._sample(msg)["spreader"] = cv.odometry_to_numpy(msg).position

    def _on_tip(self, msg):
        self._sample(msg)["tip"] = cv.point_to_numpy(msg).xyz

    def _on_ship(self, msg):
        self._sample(msg)["roll"] = float(cv.odometry_to_numpy(msg).rpy[0])

    def _on_fsm(self, msg):
        st = cv.fsm_status_to_numpy(msg)
        if not self.fsm_states or st.state != self.fsm_states[-1]:
            self.fsm_times.append(st.since)
            self.fsm_states.append(st.state)
        if st.state == "WIRE_CONTROL":
            self.visited_wire_control = True
        if st.state == "STANDBY" and self.visited_wire_control and not math.isfinite(self.complete_at):
            self.complete_at = st.t

    def _on_diag(self, msg):
        for s in msg.status:
            if s.name == "revolt_sim_node" and s.message == "finished":
                self.sim_finished = True

    @property
    def end_time(self) -> float:
        """Sim time up to which the run counts (completion + settle, or the scenario end)."""
        if math.isfinite(self.complete_at):
            return self.complete_at + self.settle
        return self.scenario.duration

    def done(self) -> bool:
        if self.sim_finished:
            self.done_reason = self.done_reason or "scenario duration reached"
            return True
        if math.isfinite(self.complete_at) and self.last_t >= self.end_time:
            self.done_reason = COMPLETE
            return True
        return False

    def summary(self, wall_time: float) -> RunSummary:
        p = load_params(self.scenario.params_file)
        keys = sorted(k for k, v in self.samples.items() if {"spreader", "tip", "roll"} <= v.keys() and k * 1e-9 <= self.end_time + 1e-9)
        t = np.array([k * 1e-9 for k in keys])
        rows = [self.samples[k] for k in keys]
        return summarize(t=t, spreader=[r["spreader"] for r in rows], tip=[r["tip"] for r in rows],
                         roll=[r["roll"] for r in rows], fsm_times=self.fsm_times, fsm_states=self.fsm_states,
                         container_top=self.scenario.target, spreader_height=p.spreader.height,
                         container_size=(p.container.length, p.container.width), wall_time=wall_time,
                         gravity=p.environment.gravity)

    def final_sample(self) -> dict:
        keys = [k for k in sorted(self.samples) if k * 1e-9 <= self.end_time + 1e-9
                and {"spreader", "tip", "roll"} <= self.samples[k].keys()]
        return self.samples[keys[-1]] if keys else {}


class Child:
    """One node process with its log file."""

    def __init__(self, name: str, module: str, params_file: Path, run_dir: Path, env: dict):
        self.name = name
        self.log_path = run_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen([sys.executable, "-m", module, "--ros-args", "--params-file", str(params_file)],
                                     env=env, stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def poll(self):
        return self.proc.poll()

    def stop(self, timeout: float = 5.0) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()

    def tail(self, n: int = 15) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(lines[-n:])


def run_graph(*, scenario, params, params_file, run_dir, env, in_process, bag, settle, say) -> int:
    """Start the graph, spin the monitor until the run is over, print the summary."""
    import rclpy

    from .launcher import MODULES, NODES, make_nodes

    from rclpy.context import Context

    context = Context()
    context.init(domain_id=int(env["ROS_DOMAIN_ID"]))
    children: list[Child] = []
    nodes = []
    failure = ""
    wall0 = time.perf_counter()
    try:
        executor = make_executor(context=context)
        monitor = MonitorNode(scenario, settle=settle, context=context)
        executor.add_node(monitor)
        if in_process:
            nodes = make_nodes(params, context=context)
            for n in nodes:
                executor.add_node(n)
        else:
            children = [Child(n, MODULES[n], params_file, run_dir, env) for n in NODES]
        wall_limit = max(120.0, 10.0 * scenario.duration)   # a hung graph must not hang the caller
        last_progress = time.monotonic()
        last_t = -1.0
        while not monitor.done():
            executor.spin_once(timeout_sec=0.05)
            for c in children:
                code = c.poll()
                if code is not None:
                    failure = f"node '{c.name}' exited with code {code} at sim time {monitor.last_t:.2f} s; log {c.log_path}:\n{c.tail()}"
                    break
            if failure:
                break
            if monitor.last_t != last_t:
                last_t = monitor.last_t
                last_progress = time.monotonic()
            elif time.monotonic() - last_progress > 30.0:
                failure = f"no progress for 30 s of wall time at sim time {monitor.last_t:.2f} s (graph stalled)"
                break
            if time.perf_counter() - wall0 > wall_limit:
                failure = f"wall-time limit {wall_limit:.0f} s exceeded at sim time {monitor.last_t:.2f} s"
                break
        wall = time.perf_counter() - wall0
        summary = monitor.summary(wall)
        final = monitor.final_sample()
    finally:
        for c in children:
            c.stop()
        for n in nodes:
            n.destroy_node()
        context.try_shutdown()
    if failure:
        print(f"loading_run: FAILED: {failure}", file=sys.stderr)
    say(f"run ended: {monitor.done_reason or 'failure'}")
    for line in summary.lines():
        print(line)
    if final:
        print(f"final spreader position [m]: {np.round(final.get('spreader', np.full(3, np.nan)), 4).tolist()}")
    if failure:
        return 1
    return 0 if summary.landed else 1
