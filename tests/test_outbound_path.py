"""The one outbound path: a node's :class:`msgs_py.ros.outlets.Outlets` hand the bytes
they publish to an in-process recorder without DDS, and the bag's writing runs in a child
process (:class:`bags.recording_process.SessionProcess`) that writes the very file the
in-process session writes."""
from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from bags.errors import BagWriteError
from bags.reader import BagReader
from bags.recorder import Recorder
from bags.recording import RecordingSession
from bags.recording_process import SessionProcess
from bags.writer import BagWriter
from msgs_py import topics as T
from msgs_py.codecs import encode_point_stamped
from msgs_py.ros import message_class, qos_profile
from msgs_py.ros.outlets import Outlets
from loading_runs.closed_loop import ClosedLoop
from loading_runs.scenario import load_scenario

from helpers.ros import spin_until


def _headless_messages(ticks: int) -> list[tuple[T.TopicSpec, bytes]]:
    """Every message the graph publishes over ``ticks`` ticks of ``integrated`` (headless)."""
    out: list = []
    loop = ClosedLoop(load_scenario("integrated"), record=lambda spec, data: out.append((spec, data)))
    for _ in range(ticks):
        loop.step()
    return out


def _write(session, messages) -> None:
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    for spec, data in messages:
        session.on_message(spec.name, data)
    session.close()


@pytest.mark.slow      # a headless run through the session's writer process (~3-8 s)
def test_session_process_writes_the_in_process_sessions_file(tmp_path):
    """Same messages, same settings: the child's bag equals the in-process session's byte for
    byte (the file is the session's, only where it runs differs), and the counters agree."""
    messages = _headless_messages(300)
    (tmp_path / "inline").mkdir()
    inline = RecordingSession(BagWriter(tmp_path / "inline" / "run.mcap"))
    _write(inline, messages)
    remote = SessionProcess(tmp_path / "remote" / "run.mcap")   # the metadata names the file
    _write(remote, messages)
    assert (tmp_path / "remote" / "run.mcap").read_bytes() == (tmp_path / "inline" / "run.mcap").read_bytes()
    assert {t: c.received for t, c in remote.counters().items()} == \
        {t: c.received for t, c in inline.counters().items()}
    assert sum(c.received for c in remote.counters().values()) == len(messages)


def test_session_process_bad_path_names_the_file(tmp_path):
    (tmp_path / "file").write_text("not a directory")
    with pytest.raises(BagWriteError, match="file"):
        session = SessionProcess(tmp_path / "file" / "run.mcap")
        while not session.ready():
            pass


def test_a_dead_writer_is_a_clear_error_and_keeps_its_chunks(tmp_path):
    """The child killed mid-run: the next send (or close) raises naming the bag."""
    session = SessionProcess(tmp_path / "run.mcap")
    spec = T.CRANE_TIP
    session.add_topic(spec.name, spec.type_name, [spec.qos])
    while not session.ready():
        pass
    session.proc.kill()
    session.proc.wait()
    with pytest.raises(BagWriteError, match="run.mcap"):
        for k in range(10 * SessionProcess.BATCH):
            session.on_message(spec.name, encode_point_stamped(k * 0.02, (0.0, 0.0, float(k))))
        session.close()


def test_a_dead_parent_leaves_a_finalised_bag(tmp_path):
    """The run's process dies (os._exit, as a SIGKILL would): the writer sees EOF and finalises
    the bag with every message sent (what a crash loses is the batch not yet sent: at most
    BATCH messages or MAX_HOLD_S of wall time)."""
    path = tmp_path / "run.mcap"
    code = textwrap.dedent(f"""
        import os
        from bags.recording_process import SessionProcess
        from msgs_py import topics as T
        from msgs_py.codecs import encode_point_stamped
        s = SessionProcess({str(path)!r})
        s.add_topic(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos])
        for k in range(2 * SessionProcess.BATCH + 17):
            s.on_message(T.CRANE_TIP.name, encode_point_stamped(k * 0.02, (0.0, 0.0, float(k))))
        s.flush()          # what the run had handed over when it died
        os._exit(0)
    """)
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    deadline = 50
    import time
    while deadline and not (path.exists() and BagReader(path).summary().complete):
        time.sleep(0.1)
        deadline -= 1
    summary = BagReader(path).summary()
    assert summary.complete
    assert sum(t.count for t in summary.topics) == 2 * SessionProcess.BATCH + 17


@pytest.mark.graph
def test_outlets_feed_a_local_sink_without_dds(ros_context):
    """A sink takes every published message; a volatile topic nobody subscribes to over DDS is
    not handed to DDS; a latched one is (a late joiner gets it); live() counts the sink."""
    node = Node("revolt_sim_node", context=ros_context, start_parameter_services=False)
    out = Outlets(node, (T.CRANE_TIP, T.LOADING_TARGET))
    got = []
    assert not out.live(T.CRANE_TIP)
    out.connect(T.CRANE_TIP.name, got.append)
    out.connect(T.LOADING_TARGET.name, got.append)
    assert out.live(T.CRANE_TIP)
    dds_calls = []
    for name, pub in out.pubs.items():
        real = pub.publish
        pub.publish = lambda data, name=name, real=real: (dds_calls.append(name), real(data))
    tip = encode_point_stamped(0.02, (1.0, 2.0, 3.0))
    target = encode_point_stamped(0.0, (0.0, 20.0, 7.69))
    out.publish([(T.CRANE_TIP, tip), (T.LOADING_TARGET, target)])
    assert got == [tip, target]
    assert dds_calls == [T.LOADING_TARGET.name]
    with pytest.raises(KeyError, match="/winch/state"):
        out.connect(T.WINCH_STATE.name, got.append)
    node.destroy_node()


@pytest.mark.graph
def test_recorder_takes_its_owners_topics_locally_and_the_rest_over_dds(ros_context, tmp_path):
    """connect_local takes the volatile topics the node owns; /diagnostics (any node) and the
    latched target stay subscribed; an external subscriber still gets the DDS copy."""
    ex = SingleThreadedExecutor(context=ros_context)
    node = Node("revolt_sim_node", context=ros_context, start_parameter_services=False)
    out = Outlets(node, (T.CRANE_TIP, T.DIAGNOSTICS, T.LOADING_TARGET))
    rec_node = Node("monitor", context=ros_context, start_parameter_services=False)
    recorder = Recorder(rec_node, tmp_path / "run.mcap", topics=[T.CRANE_TIP, T.DIAGNOSTICS, T.LOADING_TARGET],
                        writer="process")
    assert recorder.connect_local(out) == [T.CRANE_TIP.name]
    seen = []
    listener = Node("listener", context=ros_context, start_parameter_services=False)
    sub = listener.create_subscription(message_class(T.CRANE_TIP), T.CRANE_TIP.name, seen.append, qos_profile(T.CRANE_TIP),
                                 raw=True)
    for n in (node, rec_node, listener):
        ex.add_node(n)
    assert spin_until(ex, lambda: out.pubs[T.CRANE_TIP.name].get_subscription_count() == 1
                      and sub.get_publisher_count() == 1)   # matched both ways
    assert spin_until(ex, recorder.ready)
    tips = [encode_point_stamped(0.02 * k, (float(k), 0.0, 0.0)) for k in range(1, 21)]
    for k, data in enumerate(tips, 1):   # lockstep: the listener's queue keeps 10
        out.publish([(T.CRANE_TIP, data)])
        assert spin_until(ex, lambda: len(seen) == k), k
    recorder.close()
    ex.shutdown()
    bag = [m.data for m in BagReader(tmp_path / "run.mcap").messages() if m.topic == T.CRANE_TIP.name]
    assert bag == tips
    for n in (node, rec_node, listener):
        n.destroy_node()
