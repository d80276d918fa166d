"""bags.recorder against a live (private, localhost, random-domain) ROS graph."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from bags.fake_graph import SyntheticPublisher
from bags.reader import BagReader, recover
from bags.recorder import Recorder
from bags.synthetic import synthetic_run
from msgs_py import ros_env
from msgs_py import topics as tp
from msgs_py.ros import message_class, qos_profile

from helpers.ros import spin_until

#: every test here starts a ROS graph (tests/conftest.py: run alone by make test)
pytestmark = pytest.mark.graph


def by_topic(samples):
    out: dict[str, list] = {}
    for s in samples:
        out.setdefault(s.spec.name, []).append(s.msg)
    return out


def bag_by_topic(path: Path):
    out: dict[str, list] = {}
    for m in BagReader(path).messages():
        out.setdefault(m.topic, []).append(deserialize_message(m.data,
                                                               message_class(m.type_name)))
    return out


def test_in_process_recorder_round_trip(ros_context, tmp_path):
    """Recorded, read back, decoded with rclpy: equal to what was published, message for
    message, on every topic (lockstep: the test spins until each tick is received)."""
    ex = SingleThreadedExecutor(context=ros_context)
    pub_node = Node("synthetic", context=ros_context, start_parameter_services=False)
    source = SyntheticPublisher(pub_node, synthetic_run(1.0))
    recorder = Recorder(ros_context, tmp_path / "run.mcap")
    ex.add_node(pub_node)
    ex.add_node(recorder.node)
    assert spin_until(ex, lambda: all(c >= 1 for c in source.subscription_counts().values()))
    sent = 0
    for k in range(len(source.ticks)):
        sent += source.publish_tick(k)
        assert spin_until(ex, lambda: recorder.received >= sent), f"tick {k}"
    recorder.close()
    ex.shutdown()
    assert bag_by_topic(tmp_path / "run.mcap") == by_topic(source.published)
    counters = recorder.session.counters()
    assert sum(c.malformed for c in counters.values()) == 0


def test_recorder_on_existing_node_and_late_joiner_latched(ros_context, tmp_path):
    """A transient-local topic published before the recorder exists is still recorded."""
    ex = SingleThreadedExecutor(context=ros_context)
    node = Node("host", context=ros_context, start_parameter_services=False)
    ex.add_node(node)
    from msgs_py.ros import messages
    pub = node.create_publisher(message_class(tp.FSM_STATE), tp.FSM_STATE.name,
                                qos_profile(tp.FSM_STATE))
    pub.publish(messages.fsm_state("STANDBY"))
    recorder = Recorder(node, tmp_path / "late.mcap", [tp.FSM_STATE.name])
    assert spin_until(ex, lambda: recorder.received >= 1)
    recorder.close()
    msgs = list(BagReader(tmp_path / "late.mcap").messages())
    assert [deserialize_message(m.data, message_class(tp.FSM_STATE)).data for m in msgs] == \
        ["STANDBY"]


def _spawn_recorder(path: Path, domain_id: int) -> subprocess.Popen:
    env = ros_env.isolated_ros_env(domain_id)
    proc = subprocess.Popen([sys.executable, "-m", "bags.recorder", "-o", str(path)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()  # blocks until subscribed (or the child died)
    assert line.startswith("recording"), proc.stderr.read()
    return proc


def _publish_run(ros_context, duration_s: float):
    ex = SingleThreadedExecutor(context=ros_context)
    node = Node("synthetic", context=ros_context, start_parameter_services=False)
    ex.add_node(node)
    source = SyntheticPublisher(node, synthetic_run(duration_s))
    assert spin_until(ex, lambda: all(c >= 1 for c in source.subscription_counts().values()),
                      timeout_s=10)
    for k in range(len(source.ticks)):
        source.publish_tick(k)
    # The data goes out at once; the reader acknowledges the tail of a burst only when the
    # writer's next heartbeat asks (Fast DDS' default period is 3 s: measured here, every run
    # of 505 messages took 3.0 s to be acknowledged). 5 s was one lost heartbeat short (a loaded
    # run timed out); the bound is five periods, for all publishers together.
    from rclpy.duration import Duration
    deadline = time.monotonic() + 5 * 3.0
    for name, p in source.pubs.items():
        left = max(deadline - time.monotonic(), 0.0)
        assert p.wait_for_all_acked(Duration(seconds=left)), f"{name} not acknowledged"
    return ex, source


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_recorder_process_finalises_on_signal(ros_context, domain_id, tmp_path, sig):
    path = tmp_path / "proc.mcap"
    proc = _spawn_recorder(path, domain_id)
    try:
        _, source = _publish_run(ros_context, 0.5)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert f"bag written: {path}" in out
    summary = BagReader(path).summary()
    assert summary.complete
    assert bag_by_topic(path) == by_topic(source.published)


@pytest.mark.slow
def test_recorder_process_killed_leaves_readable_chunks(ros_context, domain_id, tmp_path):
    path = tmp_path / "killed.mcap"
    proc = _spawn_recorder(path, domain_id)
    try:
        ex, _ = _publish_run(ros_context, 3.0)
        # chunks are cut per simulated second: wait (bounded) until two are on disk
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            s = BagReader(path).summary()
            if s.chunk_count >= 2:
                break
            ex.spin_once(timeout_sec=0.05)  # bounded wait on a file another process writes
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        proc.kill()
    summary = BagReader(path).summary()
    assert not summary.complete and summary.chunk_count >= 2
    assert summary.end_ns >= 1_000_000_000
    fixed = recover(path, tmp_path / "fixed.mcap")
    assert fixed.complete and fixed.message_count == summary.message_count
