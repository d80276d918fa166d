"""Node processes stream what they publish straight to the bag writer (the one outbound
path across processes, :mod:`msgs_py.stream`): a multi-process bag is the in-process bag, message
for message and log time for log time; a node that dies has lost nothing it published; a stream
that ends hands its topics back to the recorder's DDS subscriptions; a writer that dies does not
stop the node."""
from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from bags.compare import topic_messages
from bags.reader import BagReader
from bags.recording_process import SessionProcess
from msgs_py.stream import BagStream, new_address, remove_address, streamed_topics
from msgs_py import topics as T
from msgs_py.codecs import encode_point_stamped

from helpers.streams import FakeOutlets, wait_for


def stamp_ns(data: bytes) -> int:
    """The Header stamp of a message (ns), 0 when it has none or it is 0 (both logged at the last /clock)."""
    from msgs_py.codecs import decode_stamp_ns
    try:
        return decode_stamp_ns(data)
    except Exception:
        return 0



def _writer(tmp_path):
    """(address, the writer's session) listening for streams, every table topic registered, open."""
    address = new_address()
    session = SessionProcess(tmp_path / "run.mcap", listen=address)
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    assert wait_for(session.ready)
    return address, session


def _tip(t: float) -> bytes:
    return encode_point_stamped(t, (t, 0.0, 0.0))


def test_streamed_topics_are_the_nodes_own_volatile_ones():
    """The rule of connect_local: the table's owner alone, not latched (/loading/target), not
    /diagnostics (any node)."""
    out = FakeOutlets("revolt_sim_node", (T.CRANE_TIP, T.DIAGNOSTICS, T.LOADING_TARGET, T.CLOCK_TOPIC))
    assert streamed_topics(out) == [T.CRANE_TIP.name, T.CLOCK_TOPIC.name]


@pytest.mark.slow      # a writer process and stream processes (~4-11 s)
def test_two_streams_and_the_parent_make_one_ordered_bag(tmp_path):
    """Two node streams (one publish call per tick each) and the parent's pipe: every message in
    the bag, in log-time order, none late; the writer reports each stream's start and end."""
    address, session = _writer(tmp_path)
    sim = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,))
    crane = FakeOutlets("crane_control_node", (T.TIP_SETPOINT,))
    streams = [BagStream(address), BagStream(address)]
    assert streams[0].attach(sim) == [T.CRANE_TIP.name]
    assert streams[1].attach(crane) == [T.TIP_SETPOINT.name]
    events = []
    assert wait_for(lambda: events.extend(session.stream_events()) or len(events) == 2)
    assert sorted(events) == [("stream", "crane_control_node", [T.TIP_SETPOINT.name]),
                              ("stream", "revolt_sim_node", [T.CRANE_TIP.name])]
    ticks = 300
    for k in range(ticks):                 # lockstep: the sim's tick k, then the crane's answer
        t = 0.02 * k
        sim.publish([(T.CRANE_TIP, _tip(t))])
        crane.publish([(T.TIP_SETPOINT, _tip(t))])
        if k % 50 == 0:
            # a topic no stream takes comes through the parent (its DDS subscription): the
            # streams are merged exactly, the parent's messages within the session's reorder
            # window (10 ticks); a multi-process graph takes ~2.5 ms per tick, so pace at 1 ms
            session.on_message(T.SPREADER_SETPOINT.name, _tip(t))
        time.sleep(0.001)
    for s in streams:
        s.close()
    assert wait_for(lambda: events.extend(session.stream_events()) or len(events) == 4)
    assert sorted(e[:2] for e in events[2:]) == [("end", "crane_control_node"), ("end", "revolt_sim_node")]
    session.close()
    counters = session.counters()
    assert counters[T.CRANE_TIP.name].received == ticks and counters[T.TIP_SETPOINT.name].received == ticks
    assert all(c.late == 0 for c in counters.values()), {t: c for t, c in counters.items() if c.late}
    assert counters[T.SPREADER_SETPOINT.name].received == 6
    logs = [m.log_time_ns for m in BagReader(tmp_path / "run.mcap").messages()]
    assert len(logs) == 2 * ticks + 6 and logs == sorted(logs)
    msgs = topic_messages(tmp_path / "run.mcap")
    assert [d for _, d in msgs[T.CRANE_TIP.name]] == [_tip(0.02 * k) for k in range(ticks)]


def test_a_stream_to_a_dead_writer_says_so_and_hands_its_topics_back(tmp_path, capsys):
    address = new_address()
    session = SessionProcess(tmp_path / "run.mcap", listen=address)
    assert wait_for(session.ready)
    out = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,))
    stream = BagStream(address)
    stream.attach(out)
    assert T.CRANE_TIP.name in out.sinks and out.flushes
    session.proc.kill()
    session.proc.wait()
    for k in range(2000):      # the socket's buffer fills, then the write fails
        out.publish([(T.CRANE_TIP, _tip(0.02 * k))])
        if not out.sinks:
            break
    assert not out.sinks and not out.flushes
    assert "bag stream to" in capsys.readouterr().err
    stream.close()
    remove_address(address)       # the killed writer's socket (SessionProcess.close would)


def test_a_stream_to_no_writer_is_a_clear_error():
    for wait, said in ((0.0, ""), (0.2, r" \(for 0.2 s\)")):
        address = new_address()
        try:
            with pytest.raises(OSError, match=rf"cannot connect to the bag writer at \S+/revolt-bag-\w+/bag.sock{said}"):
                BagStream(address, connect_wait_s=wait)
        finally:
            remove_address(address)


def test_a_node_that_connects_before_the_writer_listens_waits_for_it():
    """The launcher starts the writer and the nodes at once: a node's connect may come first."""
    import threading
    from msgs_py.stream import listen_socket
    address = new_address()
    listener = []
    timer = threading.Timer(0.3, lambda: listener.append(listen_socket(address)))
    timer.start()
    try:
        stream = BagStream(address, connect_wait_s=5.0)
        assert stream.sock is not None
        stream.close()
    finally:
        timer.join()
        for sock in listener:
            sock.close()
        remove_address(address)


def test_a_node_whose_writer_never_listens_goes_on_without_a_stream(monkeypatch, capsys):
    """A writer that is gone (a killed recorder, then a respawned node): no stream, a clear
    line on stderr, the node's topics on DDS."""
    import msgs_py.stream as bag_stream

    class _Node:
        outlets = object()
    address = new_address()
    monkeypatch.setenv(bag_stream.ENV, address)
    monkeypatch.setattr(bag_stream, "CONNECT_WAIT_S", 0.2)
    try:
        assert bag_stream.connect_from_env(_Node()) is None
    finally:
        remove_address(address)
    err = capsys.readouterr().err
    assert f"cannot connect to the bag writer at {address}" in err and "topics go to DDS" in err


@pytest.mark.slow
@pytest.mark.graph
def test_multi_process_bag_is_the_in_process_bag(tmp_path):
    """``loading_run`` with one process per node (streams) and ``--in-process`` (local sinks) give
    the same bag: every stamped message's bytes and log time; the stamp-less ones' bytes."""
    bags = {}
    for name, extra in (("multi", []), ("single", ["--in-process"])):
        bags[name] = tmp_path / f"{name}.mcap"
        out = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(tmp_path), "--quiet", "--duration", "12",
                              "--bag", str(bags[name]), *extra], capture_output=True, text=True, timeout=300)
        assert out.returncode in (0, 1), out.stderr      # 12 s: no touchdown yet, so 1
        assert "late" not in out.stdout + out.stderr
    def once(msgs):
        """Without the simulator's start-up repeats: while a controller has not answered tick 0
        it sends that tick's state again, byte for byte (revolt_sim_node.node START_REPUBLISH),
        which a multi-process start can need and an in-process one does not."""
        return [m for i, m in enumerate(msgs) if i == 0 or m != msgs[i - 1]]

    a, b = ({t: once(m) for t, m in topic_messages(bags[k]).items()} for k in ("multi", "single"))
    assert set(a) == set(b)
    stampless = {T.FSM_STATE.name, T.SIM_START.name}
    for topic in a:
        assert [d for _, d in a[topic]] == [d for _, d in b[topic]], topic
        if topic not in stampless:      # a stamp of 0 is logged as stamp-less (bags.recording): the target, a move planned at t = 0
            assert [lt for (lt, d) in a[topic] if stamp_ns(d)] == [lt for (lt, d) in b[topic] if stamp_ns(d)], topic
    assert len(a[T.CLOCK_TOPIC.name]) == 601
    assert len(a[T.TIP_SETPOINT.name]) == 601         # a topic only the bag takes: streamed, not DDS


@pytest.mark.slow      # node-side streams into a writer process, one killed (~5-13 s)
def test_a_killed_node_has_lost_nothing_it_published(tmp_path):
    """A node process that is SIGKILLed right after its publish calls: every tick it published is
    in the bag (each publish call is written to the socket at once; the kernel keeps it)."""
    address, session = _writer(tmp_path)
    child = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from test_bag_streams import FakeOutlets, _tip
        from msgs_py.stream import BagStream
        from msgs_py import topics as T
        out = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,))
        BagStream({address!r}).attach(out)
        for k in range(250):
            out.publish([(T.CRANE_TIP, _tip(0.02 * k))])
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -9, proc.stderr
    events = []
    assert wait_for(lambda: events.extend(session.stream_events()) or len(events) == 2)
    assert [e[0] for e in events] == ["stream", "end"]
    session.close()
    assert session.counters()[T.CRANE_TIP.name].received == 250
    assert [d for _, d in topic_messages(tmp_path / "run.mcap")[T.CRANE_TIP.name]] == [_tip(0.02 * k) for k in range(250)]


@pytest.mark.slow      # a writer process and stream processes (~4-10 s)
def test_streams_far_out_of_step_are_merged_exactly(tmp_path):
    """One stream 200 ticks (4 s, twenty reorder windows) ahead of the other, then the other
    catching up: the writer holds the first stream's frames until the second has sent as far
    (the low watermark), so the bag is in stamp order with nothing late."""
    address, session = _writer(tmp_path)
    ahead, behind = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,)), FakeOutlets("crane_control_node", (T.TIP_SETPOINT,))
    streams = [BagStream(address), BagStream(address)]
    streams[0].attach(ahead)
    streams[1].attach(behind)
    events = []
    assert wait_for(lambda: events.extend(session.stream_events()) or len(events) == 2)
    for k in range(200):
        ahead.publish([(T.CRANE_TIP, _tip(0.02 * k))])
    time.sleep(0.1)                        # the writer has read all of it by now
    for k in range(200):
        behind.publish([(T.TIP_SETPOINT, _tip(0.02 * k))])
    for s in streams:
        s.close()
    session.close()
    assert all(c.late == 0 for c in session.counters().values())
    msgs = list(BagReader(tmp_path / "run.mcap").messages())
    assert len(msgs) == 400
    assert [m.log_time_ns for m in msgs] == sorted(m.log_time_ns for m in msgs)


@pytest.mark.slow      # a writer process and stream processes (~3-6 s)
def test_a_stream_with_no_topics_does_not_hold_the_merge(tmp_path):
    """A node whose topics are all latched or shared has an empty stream: it never sends a
    frame, and the other streams' frames are written as they come, not held to the end."""
    address, session = _writer(tmp_path)
    sim, quiet = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,)), FakeOutlets("fsm_node", (T.LOADING_TARGET,))
    streams = [BagStream(address), BagStream(address)]
    assert streams[1].attach(quiet) == [] and streams[0].attach(sim) == [T.CRANE_TIP.name]
    events = []
    assert wait_for(lambda: events.extend(session.stream_events()) or len(events) == 2)
    for k in range(100):
        sim.publish([(T.CRANE_TIP, _tip(0.02 * k))])
    # written while both streams are open: the bag's chunks (cut every simulated second) grow
    assert wait_for(lambda: (tmp_path / "run.mcap").stat().st_size > 2000, timeout_s=10)
    for s in streams:
        s.close()
    session.close()
    assert session.counters()[T.CRANE_TIP.name].received == 100


@pytest.mark.parametrize("respawning", [False, True])
@pytest.mark.graph
def test_an_ended_stream_hands_its_topics_back_to_dds_unless_its_node_respawns(tmp_path, ros_context, respawning):
    """The launcher's recorder when a node's stream ends (its process died): the node's topics are
    subscribed on DDS again (a node restarted by hand publishes there), unless the node respawns
    (``loading_run --respawn``): its new process streams again, and the DDS copies of its first
    messages, arriving before the new stream's attach event, were recorded twice (measured: four
    ticks of /crane/joint_rate_cmd doubled in a respawn run).  Either way every tick of both
    processes is in the bag once, in order."""
    from rclpy.node import Node

    from bags.recorder import Recorder

    node = Node("recorder_under_test", context=ros_context)
    address = new_address()
    bag = tmp_path / "run.mcap"
    rec = Recorder(node, bag, topics=[T.TIP_SETPOINT], writer="process", listen=address)
    respawn = ("crane_control_node",) if respawning else ()

    def streaming() -> set:
        rec.poll_streams(respawning=respawn)
        return set(rec.streams)

    def subscribed() -> bool:
        return any(s.topic_name == T.TIP_SETPOINT.name for s in node.subscriptions)

    try:
        assert wait_for(rec.ready)
        for ticks in (range(0, 10), range(10, 20)):       # the first process, then its replacement
            out = FakeOutlets("crane_control_node", (T.TIP_SETPOINT,))
            stream = BagStream(address)
            stream.attach(out)
            assert wait_for(lambda: streaming() == {"crane_control_node"})
            if ticks.start == 0:
                assert rec.drop_streamed() == [T.TIP_SETPOINT.name]      # the start gate
            assert not subscribed() or not respawning
            for k in ticks:
                out.publish([(T.TIP_SETPOINT, _tip(0.02 * k))])
            stream.close()                                # the process dies
            assert wait_for(lambda: streaming() == set())
            assert subscribed() is not respawning
    finally:
        rec.close()
        node.destroy_node()
    assert [d for _, d in topic_messages(bag)[T.TIP_SETPOINT.name]] == [_tip(0.02 * k) for k in range(20)]
