"""bag_info output and bag_replay against an independent subscriber."""

from __future__ import annotations

import subprocess
import sys

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from bags import info
from bags.reader import BagReader
from msgs_py import cdr, ros_env
from msgs_py import topics as tp
from msgs_py.ros import message_class, qos_profile

from helpers.ros import spin_until


def test_bag_info_lists_topics_counts_rates(synthetic_bag, capsys):
    assert info.main([str(synthetic_bag)]) == 0
    out = capsys.readouterr().out
    assert "Status:            complete" in out
    assert "Duration:          1.000000000 s" in out
    assert "ROS Distro:        jazzy" in out  # from serialized_metadata, as rosbag2 stores it
    line = next(l for l in out.splitlines() if l.strip().startswith("/revolt/odom "))
    assert "nav_msgs/msg/Odometry" in line and "count      51" in line and "50.00 Hz" in line


def test_bag_info_truncated_and_recover(synthetic_bag, tmp_path, capsys):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(synthetic_bag.read_bytes()[: synthetic_bag.stat().st_size * 2 // 3])
    assert info.main([str(cut), "--recover", str(tmp_path / "fixed.mcap")]) == 0
    out = capsys.readouterr().out
    assert "INCOMPLETE" in out and "unreadable from offset" in out
    assert BagReader(tmp_path / "fixed.mcap").summary().complete


def test_bag_info_bad_input_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x00" * 100)
    assert info.main([str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "bad.mcap" in err and "not an MCAP file" in err


@pytest.mark.slow
@pytest.mark.graph
def test_replay_reaches_independent_subscriber_in_order(synthetic_bag, ros_context, domain_id):
    """A subscriber in this process receives, from a bag_replay child process, every recorded
    message of every topic, byte for byte (canonical CDR), in recorded log-time order."""
    recorded: dict[str, list] = {}
    for m in BagReader(synthetic_bag).messages():
        recorded.setdefault(m.topic, []).append(m)
    ex = SingleThreadedExecutor(context=ros_context)
    node = Node("listener", context=ros_context, start_parameter_services=False)
    ex.add_node(node)
    received: list[tuple[str, bytes]] = []
    for name, msgs in recorded.items():
        spec = tp.TOPICS[name]
        qos = tp.Qos(depth=10000, reliable=True, transient_local=spec.qos.transient_local)
        node.create_subscription(message_class(spec), name,
                                 lambda d, n=name: received.append((n, d)), qos_profile(qos),
                                 raw=True)
    total = sum(len(v) for v in recorded.values())
    proc = subprocess.Popen([sys.executable, "-m", "bags.replay", str(synthetic_bag), "--rate", "2",
                             "--wait-subscribers", "1"], env=ros_env.isolated_ros_env(domain_id),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert spin_until(ex, lambda: len(received) >= total, timeout_s=30), \
            f"received {len(received)} of {total}"
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    got: dict[str, list[bytes]] = {}
    for name, data in received:
        got.setdefault(name, []).append(cdr.normalize(tp.TOPICS[name].type_name, data))
    assert got == {n: [m.data for m in v] for n, v in recorded.items()}
    # Across topics DDS promises no order (one reader per topic): a message can be taken
    # after a later one of another topic only if the listener lagged.  At rate 2 ticks are
    # 10 ms apart; allow 10 ticks (100 ms) of listener lag on this 2-core machine.
    index = {n: 0 for n in recorded}
    latest = 0
    for name, _ in received:
        t = recorded[name][index[name]].log_time_ns
        index[name] += 1
        assert t >= latest - 100_000_000, f"{name} at {t} ns after {latest} ns"
        latest = max(latest, t)


@pytest.mark.graph
def test_replay_rejects_unknown_topic(synthetic_bag, capsys):
    from bags import replay
    assert replay.main([str(synthetic_bag), "--topics", "/nope"]) == 1
    assert "/nope" in capsys.readouterr().err
