"""The simulator node under bad and missing commands (in-process, private context): bad
commands are ignored and reported, a silent controller is held by the watchdog."""
from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter

from msgs_py import topics as T
from msgs_py.records import DIAGNOSTIC_LEVELS
from msgs_py.ros import message_class, messages, qos_profile
from msgs_py.ros.runtime import make_executor
from revolt_sim_node.node import RevoltSimNode

from helpers.ros import spin_until

#: real-time pacing and 0.2 s command timeouts: run alone (make: after the two-worker batch)
pytestmark = pytest.mark.serial


class FakeControllers:
    """Answers every state of the simulator with the joint-rate command ``command(t)`` (None:
    no answer) and a zero winch command."""

    def __init__(self, ctx, command):
        self.node = Node("fake_crane", context=ctx)
        self.command = command
        self.pub = self.node.create_publisher(message_class(T.JOINT_RATE_CMD), T.JOINT_RATE_CMD.name,
                                              qos_profile(T.JOINT_RATE_CMD))
        self.winch = self.node.create_publisher(message_class(T.WINCH_SPEED_CMD), T.WINCH_SPEED_CMD.name,
                                                qos_profile(T.WINCH_SPEED_CMD))
        self.joints, self.diag, self.watchdog = [], [], []
        sub = lambda spec, cb: self.node.create_subscription(message_class(spec), spec.name, cb, qos_profile(spec))  # noqa: E731
        self._subs = [sub(T.CRANE_JOINT_STATES, self._on_joints),
                      sub(T.DIAGNOSTICS, lambda m: self.diag.extend((s.level, s.message) for s in m.status)),
                      sub(T.WATCHDOG, lambda m: self.watchdog.append(messages.command_watchdog_to_numpy(m)))]

    def _on_joints(self, msg):
        t = messages.time_to_seconds(msg.header.stamp)
        self.joints.append((t, messages.joint_state_to_numpy(msg, T.CRANE_JOINTS)))
        self.winch.publish(messages.winch_speed_cmd(t, 0.0))
        rates = self.command(t)
        if rates is not None:
            m = message_class(T.JOINT_RATE_CMD)(name=list(T.CRANE_JOINTS), velocity=[float(v) for v in rates])
            m.header.stamp = msg.header.stamp
            self.pub.publish(m)


def run(ctx, command, seconds, **params):
    over = [Parameter("duration", value=float(seconds)),
            Parameter("markers_every", value=0), Parameter("target", value=[0.0, 20.0, 7.69])] + [Parameter(k, value=v) for k, v in params.items()]
    sim = RevoltSimNode(context=ctx, parameter_overrides=over)
    crane = FakeControllers(ctx, command)
    ex = make_executor("single", context=ctx)
    ex.add_node(sim)
    ex.add_node(crane.node)
    assert spin_until(ex, lambda: sim.finished, timeout_s=60)
    spin_until(ex, lambda: False, timeout_s=0.3)            # deliver the last messages
    return sim, crane


def test_bad_commands_are_ignored_reported_and_never_reach_the_state(ros_context):
    bad = {0: (math.nan, 0.0, 0.0), 1: (1e300, -1e300, 0.0), 2: (math.inf, 0.0, 0.1)}
    sim, crane = run(ros_context, lambda t: bad[int(t / 0.2) % 3], 1.2)
    assert np.all(np.isfinite(sim.sim.state))
    for _, js in crane.joints:
        assert np.all(np.abs(js.velocity) <= 0.35)
    warns = [m for lvl, m in crane.diag if lvl == bytes((DIAGNOSTIC_LEVELS["WARN"],))]
    assert any("command invalid" in m and "not finite" in m for m in warns)
    assert any("command rate_clamped" in m and "clamped to 0.35 rad/s" in m for m in warns)
    assert sim.tick.issue_counts["invalid"] > 0 and sim.tick.issue_counts["rate_clamped"] > 0


def test_a_silent_controller_is_held_by_the_watchdog_and_the_graph_keeps_ticking(ros_context):
    """The fake crane answers its last state at t = 0.48 s: after the 0.2 s wall timeout the
    simulator stops waiting for it (the winch's commands pace the ticks), holds the last
    command for the first 4 missed ticks, and from the 5th (watchdog_ticks) holds the joint
    at zero; it reaches the end of the run and reports the loss on /diagnostics and
    /revolt_sim/watchdog.  A joint state stamped t carries the rate applied over the tick
    before t."""
    sim, crane = run(ros_context, lambda t: (0.05, 0.0, 0.0) if t < 0.5 else None, 2.0,
                     command_timeout=0.2, watchdog_ticks=5)
    assert sim.sim.time >= 2.0 - 1e-9
    rates = {round(t, 2): js.velocity[0] for t, js in crane.joints}
    assert rates[0.5] == 0.05                     # the command answering t = 0.48 s
    assert rates[0.58] == 0.05                    # held over the missed ticks 0.50 .. 0.56
    assert all(v == 0.0 for t, v in rates.items() if t >= 0.6)   # 5th miss (0.58): the joint is held
    assert lost_time(crane) == 0.58
    assert any(m.startswith("crane_control_node commands stopped") for _, m in crane.diag)


def test_a_controller_slow_to_answer_its_first_tick_is_waited_for(ros_context):
    """Start-up grace: the fake crane's first answer comes 0.8 s of wall time after tick 0
    (a cold numba cache compiles for seconds); with command_timeout 0.2 s and no grace that
    tick would be missed, the simulator would stop waiting and lose the crane after
    watchdog_ticks ticks.  With start_timeout 5 s tick 0 waits for it: nothing is missed,
    nothing is lost, and every tick carries the crane's command."""
    import time as _time
    first = []

    def slow_first(t):
        if not first:
            first.append(t)
            _time.sleep(0.8)
        return (0.05, 0.0, 0.0)
    sim, crane = run(ros_context, slow_first, 0.5, command_timeout=0.2, watchdog_ticks=2, start_timeout=5.0)
    assert sim.sim.time >= 0.5 - 1e-9
    assert not any(e.lost for entries in crane.watchdog for e in entries)
    assert sim.lockstep.slots["crane"].missed == 0
    rates = [js.velocity[0] for t, js in crane.joints if t > 0.0]
    assert rates and all(v == 0.05 for v in rates)


def lost_time(crane) -> float:
    lost = [e for entries in crane.watchdog for e in entries if e.lost]
    assert lost and lost[0].name == "crane"
    return round(lost[0].since, 9)


@pytest.mark.slow
def test_start_grace_is_one_wait_not_every_tick(ros_context):
    """A crane that never answers, and nothing else to pace the ticks: only tick 0 waits the
    start_timeout (1 s); later ticks wait command_timeout (0.2 s) each, and the input is lost
    after watchdog_ticks (2).  10 ticks then take ~1 + 9 × 0.2 = 2.8 s of wall time, not
    10 × 1 s."""
    import time as _time
    t0 = _time.monotonic()
    sim, crane = run(ros_context, lambda t: None, 0.2, command_timeout=0.2, watchdog_ticks=2, start_timeout=1.0,
                     lockstep_inputs=["crane"])
    wall = _time.monotonic() - t0
    assert sim.sim.time >= 0.2 - 1e-9
    assert sim.lockstep.slots["crane"].lost
    assert wall < 6.0, wall      # 2.8 s expected (+ node start-up); 10 s without the fix


def test_a_controller_that_missed_tick_0_gets_it_again(ros_context):
    """Discovery is not symmetric: a controller may match the state topics only after tick 0
    went out.  The fake crane drops the first state it sees; the simulator repeats the
    tick's state while an input has not answered its first tick (every START_REPUBLISH =
    0.5 s), the crane answers the repeat, and nothing is missed or lost."""
    seen = []

    def drop_first(t):
        seen.append(t)
        return None if len(seen) == 1 else (0.05, 0.0, 0.0)
    sim, crane = run(ros_context, drop_first, 0.5, command_timeout=0.2, watchdog_ticks=2, start_timeout=5.0)
    assert seen[:2] == [0.0, 0.0]                       # tick 0 twice: the original and a repeat
    assert sim.lockstep.slots["crane"].missed == 0
    assert not any(e.lost for entries in crane.watchdog for e in entries)
    rates = [js.velocity[0] for t, js in crane.joints if t > 0.0]
    assert rates and all(v == 0.05 for v in rates)


@pytest.mark.slow
@pytest.mark.parametrize("realtime", [False, True], ids=["lockstep", "realtime"])
def test_a_controller_that_joins_3_s_late_is_waited_for(ros_context, realtime):
    """The fake crane ignores every state for 3 s of wall time (a node whose subscriptions
    matched late, or that starts slowly), then answers.  Tick 0 waits for it (start_timeout
    5 s; its state is repeated every 0.5 s) and, in real-time mode, the wall clock starts only
    then: nothing is missed, late or lost, and every tick carries the crane's command.
    (Before the real-time start wait, the real-time timer ran from the start and the crane
    was lost at t = 0.18 s.)"""
    import time as _time
    since = []

    def joins_late(t):
        since.append(_time.monotonic()) if not since else None
        return None if _time.monotonic() - since[0] < 3.0 else (0.05, 0.0, 0.0)
    t0 = _time.monotonic()
    sim, crane = run(ros_context, joins_late, 1.0, command_timeout=0.2, watchdog_ticks=2, start_timeout=5.0,
                     realtime=realtime)
    assert _time.monotonic() - t0 > 3.0
    assert not any(e.lost for entries in crane.watchdog for e in entries)
    assert sim.lockstep.slots["crane"].missed == 0
    rates = [js.velocity[0] for t, js in crane.joints if t > 0.0]
    assert len(rates) == 50 and all(v == 0.05 for v in rates)
    if realtime:
        st = sim.pacer.stats()
        assert st["steps"] == 51 and 0.9 < st["pace"] <= 1.01, st     # ticks 0 .. 50 closed
        assert sim.lockstep.late_counts()["crane"] <= 2, sim.lockstep.late_counts()
    else:
        assert sim.pacer is None and sim.lockstep.late_counts() == {"crane": 0, "winch": 0}
