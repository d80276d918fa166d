"""Faults in the running node graph (issue 6 acceptance): a controller killed mid-transport,
a killed recorder, two runs at once.  Each test drives ``loading_run`` as a child process on
its own reserved domain and listens to the graph from the test's private context."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from bags.reader import BagReader
from msgs_py import ros_env
from msgs_py import topics as T
from msgs_py.ros import message_class, messages, qos_profile, service_class
from msgs_py.ros.runtime import make_executor

from helpers.ros import spin_until

pytestmark = pytest.mark.slow   # every test drives loading_run as a multi-process graph

DT = 0.02                 # s, control period
HOLD_WITHIN = 0.5         # s of sim time (issue 6): joints stopped and HOLD after a controller dies


def stamp_ns(data: bytes) -> int:
    """The Header stamp of a message (ns), 0 when it has none or it is 0 (both logged at the last /clock)."""
    from msgs_py.codecs import decode_stamp_ns
    try:
        return decode_stamp_ns(data)
    except Exception:
        return 0


def launch(tmp_path: Path, domain: int | None, *extra: str, name: str = "run"):
    bag, run_dir = tmp_path / f"{name}.mcap", tmp_path / f"{name}-dir"
    argv = [sys.executable, "-m", "revolt_sim_node.runs.launcher", "--bag", str(bag), "--run-dir", str(run_dir), *extra]
    if domain is not None:
        argv += ["--domain-id", str(domain)]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, bag, run_dir


def finish(proc, timeout: float = 120.0) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, out, err


def bag_series(path: Path, topic: str):
    cls = message_class(T.topic(topic))
    return [deserialize_message(m.data, cls) for m in BagReader(path).messages() if m.topic == topic]


class Listener:
    """Sim time and FSM state of a graph, seen from the test's context; calls RESUME."""

    def __init__(self, ctx):
        self.node = Node("fault_test", context=ctx)
        self.ex = make_executor("single", context=ctx)
        self.ex.add_node(self.node)
        self.t, self.state = -1.0, ""
        sub = lambda spec, cb: self.node.create_subscription(message_class(spec), spec.name, cb, qos_profile(spec))  # noqa: E731
        self._subs = [sub(T.CLOCK_TOPIC, lambda m: setattr(self, "t", messages.clock_to_seconds(m))),
                      sub(T.FSM_STATE, lambda m: setattr(self, "state", m.data))]
        self.resume = self.node.create_client(service_class(T.FSM_RESUME), T.FSM_RESUME.name)

    def until(self, done, timeout: float) -> bool:
        return spin_until(self.ex, done, timeout)

    def call_resume(self, timeout: float = 10.0):
        if not self.resume.wait_for_service(timeout_sec=timeout):
            return None
        fut = self.resume.call_async(service_class(T.FSM_RESUME).Request())
        self.until(fut.done, timeout)
        return fut.result() if fut.done() else None


def test_killed_crane_controller_holds_then_resumes_after_restart(tmp_path, ros_context, domain_id):
    proc, bag, run_dir = launch(tmp_path, domain_id, "--keep-going", "--duration", "200",
                                "--command-timeout", "1.0")
    lis = Listener(ros_context)
    restarted = None
    try:
        assert lis.until(lambda: lis.t >= 5.0 or proc.poll() is not None, 90), "the run did not reach t = 5 s"
        assert lis.state == "CRANE_TRANSPORT"
        os.kill(int((run_dir / "crane_control_node.pid").read_text()), signal.SIGKILL)
        assert lis.until(lambda: lis.state == "HOLD", 30), f"no HOLD after the kill (state {lis.state})"
        t_hold_seen = lis.t
        restarted = subprocess.Popen([sys.executable, "-m", "crane_control_node.node", "--ros-args", "--params-file",
                                      str(run_dir / "params.yaml")], env=ros_env.isolated_ros_env(domain_id),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        replies = []
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:         # refused until the simulator hears the new node
            reply = lis.call_resume()
            replies.append(reply)
            if reply is not None and reply.success:
                break
            lis.until(lambda: False, 0.5)
        assert replies[-1] is not None and replies[-1].success, [r.message for r in replies if r]
        assert any(r is not None and not r.success and "crane commands" in r.message for r in replies[:-1]), \
            "RESUME must be refused while the crane's commands are missing"
        code, out, err = finish(proc)
    finally:
        if restarted is not None:
            restarted.send_signal(signal.SIGINT)
            restarted.wait(20)
        if proc.poll() is None:
            proc.kill()
    print(out, err)
    # the launcher names the dead node, exits non-zero, and the bag is complete
    assert code == 1
    assert "node 'crane_control_node' exited with code -9" in err
    assert BagReader(bag).summary().complete
    # the operation completed after RESUME: touchdown on the container.  5 cm: the resumed
    # transport starts from wherever the joints stopped (wall-time dependent) and ends on the
    # 0.5 m tip-error margin; measured 1.4-2.4 cm over runs (nominal, uninterrupted: 0.2 cm)
    m = re.search(r"touchdown at [0-9.]+ s; landing error ([0-9.]+) cm", out)
    assert m and float(m.group(1)) < 5.0, out

    cmds = [messages.time_to_seconds(c.header.stamp) for c in bag_series(bag, T.JOINT_RATE_CMD.name)]
    gap = int(np.argmax(np.diff(cmds)))
    t_dead, t_back = cmds[gap], cmds[gap + 1]            # last command of the killed node, first of the new one
    assert t_back - t_dead > 1.0 and t_hold_seen > t_dead
    status = [messages.fsm_status_to_numpy(s) for s in bag_series(bag, T.FSM_STATUS.name)]
    t_hold = min(s.t for s in status if s.state == "HOLD")
    hold = next(s for s in status if s.state == "HOLD")
    assert "crane commands (/crane/joint_rate_cmd) stopped" in hold.reason
    assert 0.0 < t_hold - t_dead <= HOLD_WITHIN
    joints = bag_series(bag, T.CRANE_JOINT_STATES.name)
    stopped = [messages.time_to_seconds(j.header.stamp) for j in joints
               if t_dead < messages.time_to_seconds(j.header.stamp) < t_back and not np.any(np.array(j.velocity))]
    assert stopped and stopped[0] - t_dead <= HOLD_WITHIN        # rates exactly 0: the simulator holds
    # still from the stop until the FSM leaves HOLD on RESUME (the restarted node commands
    # nothing in HOLD).  The bag's first command of the new node (t_back) cannot bound this:
    # the launcher's recorder may match the new node's publisher later than the simulator.
    t_resume = min(s.t for s in status if s.t > t_hold and s.state != "HOLD")
    moving = [j for j in joints if stopped[0] <= messages.time_to_seconds(j.header.stamp) <= t_resume
              and np.any(np.array(j.velocity))]
    assert not moving, "a joint moved while the crane controller was dead or the FSM held"
    after = [s.state for s in status if s.t > t_back]
    assert after.index("CRANE_TRANSPORT") < after.index("WIRE_CONTROL") < len(after) - after[::-1].index("STANDBY")
    print(f"controller dead at t = {t_dead:.2f} s; joints stopped at {stopped[0]:.2f} s, HOLD at {t_hold:.2f} s; "
          f"new node's first command at {t_back:.2f} s")


def test_killed_recorder_run_goes_on_and_chunks_are_recovered(tmp_path, ros_context, domain_id):
    proc, bag, run_dir = launch(tmp_path, domain_id, "--recorder", "process", "--duration", "12")
    lis = Listener(ros_context)
    try:
        assert lis.until(lambda: lis.t >= 5.0 or proc.poll() is not None, 90)
        os.kill(int((run_dir / "bag_record.pid").read_text()), signal.SIGKILL)
        t_kill = lis.t
        code, out, err = finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    print(out, err)
    assert "recorder 'bag_record' exited with code -9" in err
    assert "run ended: scenario duration reached" in out          # the simulation went on to 12 s
    assert code == 1
    assert not BagReader(bag).summary().complete
    fixed = BagReader(tmp_path / "run-recovered.mcap").summary()
    assert fixed.complete and fixed.message_count > 0
    # chunks are cut per simulated second (bags.recording): all but the last second before the kill survive
    assert t_kill - 2.0 <= fixed.end_ns * 1e-9 <= t_kill + 0.5


def test_two_runs_started_at_once_do_not_hear_each_other(tmp_path):
    targets = ([0.0, 20.0, 7.69], [1.0, 21.0, 7.0])
    runs = [launch(tmp_path, None, "--in-process", "--duration", "3", "--target", *map(str, tg), name=f"run{i}")
            for i, tg in enumerate(targets)]
    results = [finish(p) for p, _, _ in runs]
    domains = [re.search(r"domain (\d+)", out).group(1) for _, out, _ in results]
    assert domains[0] != domains[1]
    n_ticks = int(round(3.0 / DT)) + 1
    for (_, bag, _), target in zip(runs, targets):
        tops = {tuple(messages.point_to_numpy(m).xyz) for m in bag_series(bag, T.LOADING_TARGET.name)}
        assert tops == {tuple(target)}
        clock = [messages.clock_to_seconds(m) for m in bag_series(bag, T.CLOCK_TOPIC.name)]
        assert len(clock) == n_ticks and np.all(np.diff(clock) > 0)      # one simulator, no foreign ticks
        status = bag_series(bag, T.FSM_STATUS.name)
        assert len(status) == n_ticks - 1 or len(status) == n_ticks


def test_clock_every_changes_only_clock_and_stampless_log_times(tmp_path):
    """--clock-every 5: the lockstep runs on stamps, so every stamped message of the bag is the
    same (data and log time); only /clock thins out (every 5th tick) and stamp-less messages
    (/fsm/state, /revolt_sim/start: log time = last /clock) may be logged earlier."""
    runs = [launch(tmp_path, None, "--in-process", "--duration", "2", *extra, name=name)
            for name, extra in (("every1", ()), ("every5", ("--clock-every", "5")))]
    results = [finish(p) for p, _, _ in runs]
    # 2 s: no touchdown, so exit code 1 for both; the summaries agree but for wall time and paths
    assert [code for code, _, _ in results] == [1, 1], results
    keep = lambda out: [ln for ln in out.splitlines() if not re.search(r"wall time|bag:|logs in|domain", ln)]  # noqa: E731
    assert keep(results[0][1]) == keep(results[1][1]) and len(keep(results[0][1])) >= 3
    bags = [{} for _ in runs]
    for (_, bag, _), out in zip(runs, bags):
        for m in BagReader(bag).messages():
            out.setdefault(m.topic, []).append((m.log_time_ns, bytes(m.data)))
    a, b = bags
    assert set(a) == set(b)
    n_ticks = int(round(2.0 / DT)) + 1
    assert len(a[T.CLOCK_TOPIC.name]) == n_ticks
    assert b[T.CLOCK_TOPIC.name] == a[T.CLOCK_TOPIC.name][::5]
    stampless = {T.FSM_STATE.name, T.SIM_START.name}
    for topic in set(a) - {T.CLOCK_TOPIC.name}:
        assert [d for _, d in a[topic]] == [d for _, d in b[topic]], topic
        if topic not in stampless:      # a stamp of 0 is logged as stamp-less (bags.recording): the target, a move planned at t = 0
            assert [lt for (lt, d) in a[topic] if stamp_ns(d)] == [lt for (lt, d) in b[topic] if stamp_ns(d)], topic
    assert finish(launch(tmp_path, None, "--clock-every", "0", name="bad")[0])[0] == 2
