"""No way into a run's bag but its own processes (docs/safety.md, "Security"): the writer's
stream socket is a file in a directory only the run's user can enter, the writer refuses a peer
of another uid (``SO_PEERCRED``), nothing it reads is unpickled, and every frame is checked
field by field — a malformed one is named and cut, and the bag keeps exactly what the run sent.
Also the other ways in: the Foxglove server's bind address and the run directory."""
from __future__ import annotations

import os
import pickle
import socket
import stat
import struct
import sys
import time
from pathlib import Path

import pytest

from bags.compare import topic_messages
from bags.recording import RecordingSession
from bags.recording_process import SessionProcess
from bags.writer import BagWriter
from msgs_py import stream as S
from msgs_py import topics as T
from msgs_py.codecs import encode_point_stamped
from msgs_py.errors import StreamFrameError

from helpers.streams import FakeOutlets, wait_for

#: the uid a foreign local user runs as in these tests (``nobody``)
FOREIGN_UID = 65534


def _tip(k: int) -> bytes:
    return encode_point_stamped(0.02 * k, (float(k), 0.0, 0.0))


def _writer(tmp_path, name="run.mcap"):
    address = S.new_address()
    session = SessionProcess(tmp_path / name, listen=address)
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    assert wait_for(session.ready)
    return address, session


def _events(session, n: int) -> list:
    got: list = []
    assert wait_for(lambda: got.extend(session.stream_events()) or len(got) >= n), got
    return got


def _raw(address: str) -> socket.socket:
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.connect(address)
    return sock


class _Payload:
    """A pickle that, were it loaded, would create the file ``marker`` (code run by the reader)."""

    def __init__(self, marker: str):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


# --- the socket ----------------------------------------------------------------------------------

@pytest.mark.slow      # a writer process's socket life (~5-13 s)
def test_the_socket_is_a_file_in_a_directory_of_mode_0700_removed_at_the_end(tmp_path):
    address, session = _writer(tmp_path)
    directory = Path(address).parent
    st = directory.stat()
    assert stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.geteuid()
    assert stat.S_ISSOCK(Path(address).stat().st_mode)
    with open("/proc/net/unix") as fh:          # a path, not an @abstract name
        names = [line.split()[-1] for line in fh.read().splitlines()[1:] if len(line.split()) > 7]
    assert address in names and "@" + address not in names
    session.close()
    assert not directory.exists()


def test_the_writer_will_not_listen_in_the_abstract_namespace_or_a_shared_directory(tmp_path):
    with pytest.raises(OSError, match="abstract socket namespace, which any local user can reach"):
        S.listen_socket("@revolt-bag-abstract")
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o777)
    shared.chmod(0o777)
    with pytest.raises(OSError, match=r"mode 0777 .* it must be this user's .* with mode 0700"):
        S.listen_socket(str(shared / "bag.sock"))
    assert not (shared / "bag.sock").exists()


def test_the_peer_check_refuses_another_uid_and_names_it():
    assert S.peer_refusal((4242, 1000, 1000), uid=1000) is None
    why = S.peer_refusal((4242, FOREIGN_UID, FOREIGN_UID), uid=1000)
    assert why == f"pid 4242 runs as uid {FOREIGN_UID} (gid {FOREIGN_UID}), not as this run's uid 1000"
    a, b = socket.socketpair(socket.AF_UNIX)
    with a, b:                                   # the kernel's record of the peer: this process
        assert S.peer_credentials(a) == (os.getpid(), os.geteuid(), os.getegid())
        assert S.peer_refusal(S.peer_credentials(a)) is None


def _as_foreign_user(action) -> int:
    """Run ``action()`` in a forked child as uid/gid :data:`FOREIGN_UID`; its exit code."""
    pid = os.fork()
    if pid == 0:                                  # the child: never returns into pytest
        code = 99
        try:
            os.setgid(FOREIGN_UID)
            os.setuid(FOREIGN_UID)
            code = action()
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


@pytest.mark.skipif(os.geteuid() != 0, reason="becoming another uid (os.setuid) needs root; "
                                              "test_the_peer_check_refuses_another_uid_and_names_it covers the check")
@pytest.mark.slow      # a process of another uid against the writer process (~3-8 s)
def test_a_process_of_another_uid_is_kept_out_and_the_bag_is_unchanged(tmp_path):
    """A foreign local user finds the socket (its path is in /proc/net/unix): the directory's
    mode stops its connect; with the directory opened to everyone (a misconfiguration) it
    connects, and the writer refuses it by its SO_PEERCRED uid before reading a byte — its fake
    ticks and its pickle never reach the bag, nothing runs.  The run's own stream is recorded
    exactly as without the attempt."""
    marker = tmp_path / "pickle-ran"
    tmp_path.chmod(0o777)                         # the child (nobody) may create the marker if it ran
    fake = S.encode_stream("revolt_sim_node", [(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos])]) \
        + S.encode_msgs([(0, _tip(k)) for k in range(500, 510)])
    old = pickle.dumps(_Payload(str(marker)))
    attack = fake + struct.pack("<I", len(old)) + old

    address, session = _writer(tmp_path)
    own = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,))
    stream = S.BagStream(address)
    stream.attach(own)
    _events(session, 1)

    def connect_and_send() -> int:
        try:
            sock = _raw(address)
        except PermissionError:
            return 13                             # EACCES: the directory kept it out
        try:
            sock.sendall(attack)
            time.sleep(0.3)
        except OSError:
            pass
        sock.close()
        return 0

    assert _as_foreign_user(connect_and_send) == 13
    for k in range(5):
        own.publish([(T.CRANE_TIP, _tip(k))])
    Path(address).parent.chmod(0o777)             # a directory anyone may enter, a socket anyone may open
    Path(address).chmod(0o777)
    assert _as_foreign_user(connect_and_send) == 0
    assert wait_for(lambda: session.stream_events() is not None and session.refused)
    for k in range(5, 10):
        own.publish([(T.CRANE_TIP, _tip(k))])
    stream.close()
    session.close()
    assert len(session.refused) == 1
    assert f"runs as uid {FOREIGN_UID}" in session.refused[0]["reason"]
    assert f"this run's uid {os.geteuid()}" in session.refused[0]["reason"]
    assert [d for _, d in topic_messages(tmp_path / "run.mcap")[T.CRANE_TIP.name]] == [_tip(k) for k in range(10)]
    assert session.counters()[T.CRANE_TIP.name].received == 10
    assert not marker.exists()


# --- frames ---------------------------------------------------------------------------------

def _read(data: bytes, **kw) -> S.FrameReader:
    """A reader of ``data`` through a pipe that then ends; its frames in ``.frames``."""
    r, w = os.pipe()
    os.write(w, data)
    os.close(w)
    os.set_blocking(r, False)
    reader = S.FrameReader(r, "stream", **kw)
    reader.frames = reader.read_all()
    os.close(r)
    return reader


SIM_STREAM = S.encode_stream("revolt_sim_node", [(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos]),
                                                 (T.CLOCK_TOPIC.name, T.CLOCK_TOPIC.type_name, [T.CLOCK_TOPIC.qos])])


def test_frames_round_trip_field_for_field():
    payloads = [(0, _tip(1)), (1, b""), (0, bytes(range(256)) * 40)]
    reader = _read(SIM_STREAM + S.encode_msgs(payloads) + S.encode_msgs([]))
    assert reader.error is None and reader.eof
    assert reader.frames[0] == ("stream", "revolt_sim_node",
                                [(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos]),
                                 (T.CLOCK_TOPIC.name, T.CLOCK_TOPIC.type_name, [T.CLOCK_TOPIC.qos])])
    names = [T.CRANE_TIP.name, T.CLOCK_TOPIC.name]
    assert reader.frames[1] == ("msgs", [(names[i], d) for i, d in payloads])
    assert reader.frames[2] == ("msgs", [])
    topic = _read(S.encode_topic("/other/topic", "std_msgs/msg/String", [T.LATCHED, {"depth": 3,
                  "reliability": "best_effort", "durability": "volatile"}]), kinds=S.KIND_TOPIC, known=None)
    assert topic.frames == [("topic", "/other/topic", "std_msgs/msg/String",
                             [T.LATCHED, T.Qos(depth=3, reliable=False, transient_local=False)])]


def test_a_batch_beyond_the_frame_bound_is_split_not_refused(monkeypatch):
    monkeypatch.setattr(S, "MAX_FRAME_BYTES", 1000)
    batch = [(0, bytes([k]) * 300) for k in range(7)]
    data = S.encode_msgs(batch)
    reader = _read(SIM_STREAM + data)
    assert reader.error is None and len(reader.frames) == 1 + 3     # 3 messages a frame at most
    assert [d for f in reader.frames[1:] for _, d in f[1]] == [d for _, d in batch]


def _msgs_body(*messages: tuple[int, int, bytes], count=None, extra=b"") -> bytes:
    """An M frame by hand: (topic index, length said, payload) per message, then ``extra``."""
    body = struct.pack("<I", len(messages) if count is None else count)
    body += b"".join(struct.pack("<H", i) for i, _, _ in messages)
    body += b"".join(struct.pack("<I", n) for _, n, _ in messages)
    body += b"".join(d for _, _, d in messages) + extra
    return struct.pack("<cI", b"M", len(body)) + body


def _stream_frame(node: bytes, topics: list[tuple[bytes, bytes]]) -> bytes:
    def s(raw: bytes) -> bytes:
        return struct.pack("<H", len(raw)) + raw
    body = s(node) + struct.pack("<H", len(topics))
    body += b"".join(s(n) + s(t) + b"\x01" + struct.pack("<IBB", 10, 1, 0) for n, t in topics)
    return struct.pack("<cI", b"S", len(body)) + body


TIP = (T.CRANE_TIP.name.encode(), T.CRANE_TIP.type_name.encode())
GOOD = SIM_STREAM + S.encode_msgs([(0, _tip(0))])

MALFORMED = {
    "a frame longer than the bound": (GOOD + struct.pack("<cI", b"M", S.MAX_FRAME_BYTES + 1),
                                      rf"frame 3: a msgs frame of {S.MAX_FRAME_BYTES + 1} bytes \(at most"),
    "a payload longer than its frame": (GOOD + _msgs_body((0, 3, b"abc"), (1, 1000, _tip(1))),
                                        r"frame 3: message 2 of 2: a payload of 1000 bytes, \d+ left in the frame"),
    "a count larger than the frame holds": (GOOD + _msgs_body((0, 3, b"abc"), count=50),
                                            r"a message count of 50 in \d+ bytes"),
    "a count beyond the bound": (GOOD + _msgs_body((0, 3, b"abc"), count=S.MAX_MESSAGES + 1),
                                 rf"{S.MAX_MESSAGES + 1} messages in one frame \(at most {S.MAX_MESSAGES}\)"),
    "bytes after the last field": (GOOD + _msgs_body((0, 3, b"abc"), extra=b"xyz"),
                                   r"frame 3: 3 bytes after the frame's last field"),
    "a node name that is not UTF-8": (_stream_frame(b"revolt_\xff_node", [TIP]),
                                      r"frame 1: node name is not UTF-8 \(b'revolt_\\xff_node': invalid start byte"),
    "a topic the recorder does not know": (_stream_frame(b"revolt_sim_node", [(b"/evil/ticks", TIP[1])]),
                                           r"topic /evil/ticks is not one the recorder knows"),
    "a topic of another node": (_stream_frame(b"crane_control_node", [TIP]),
                                r"topic /crane/tip is published by revolt_sim_node, not by node crane_control_node"),
    "a topic of the wrong type": (_stream_frame(b"revolt_sim_node", [(TIP[0], b"std_msgs/msg/String")]),
                                  r"topic /crane/tip declared as std_msgs/msg/String, the topic table says "
                                  r"geometry_msgs/msg/PointStamped"),
    "a topic index never declared": (GOOD + _msgs_body((0, 3, b"abc"), (5, 3, b"abc")),
                                     r"message 2 of 2: topic index 5, but the source declared 2 topic\(s\)"),
    "messages before the stream frame": (S.encode_msgs([(0, _tip(0))]),
                                         r"frame 1: messages before the stream's stream frame"),
    "a second stream frame": (GOOD + SIM_STREAM, r"frame 3: a second stream frame"),
    "a frame cut short at the stream's end": (GOOD + S.encode_msgs([(0, _tip(1))])[:-7],
                                              r"the stream ended inside a frame \(\d+ bytes of it\)"),
    "losses of a topic index never declared": (GOOD + S.encode_losses({5: 3}),
                                               r"frame 3: losses of topic index 5, but the source declared 2 topic\(s\)"),
    "losses before the stream frame": (S.encode_losses({0: 1}), r"frame 1: losses before the stream's stream frame"),
    "a loss frame cut short": (GOOD + struct.pack("<cIH", b"L", 2, 1),
                               r"frame 3: a topic's losses: cut short \(0 of 10 bytes\)"),
    "the former pickle frames": (struct.pack("<I", 40) + pickle.dumps(("msgs", [])),
                                 r"frame 1: an unknown frame kind b'\(' \(not a bag stream\)"),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_a_malformed_frame_is_named_and_nothing_of_it_is_taken(case):
    data, said = MALFORMED[case]
    reader = _read(data)
    assert reader.error is not None and reader.eof
    assert reader.error.startswith("bag stream stream")
    import re
    assert re.search(said, reader.error), reader.error
    good = [f for f in reader.frames if f[0] == "msgs"]       # only the frames before the bad one
    assert all(f == ("msgs", [(T.CRANE_TIP.name, _tip(0))]) for f in good)


def test_the_encoder_refuses_what_a_reader_would():
    with pytest.raises(StreamFrameError, match="topic name '/x+'... is 300 bytes"):
        S.encode_topic("/" + "x" * 299, "std_msgs/msg/String")
    with pytest.raises(StreamFrameError, match="a message of topic index 0 is"):
        S.encode_msgs([(0, b"\0" * (S.MAX_MESSAGE_BYTES + 1))])


@pytest.mark.slow      # writer processes fed malformed streams (~3-6 s)
def test_malformed_streams_are_cut_and_the_bag_keeps_exactly_what_the_run_sent(tmp_path, capsys):
    """Through the writer: two streams of garbage (a truncated frame, an unknown topic) between
    the run's own ticks.  Each is reported once with what was wrong; the bag holds the run's
    ticks once (the garbage stream's valid first tick repeats tick 0 byte for byte, and the recorder
    keeps a repeated tick once), nothing else; the writer goes on."""
    address, session = _writer(tmp_path)
    own = FakeOutlets("revolt_sim_node", (T.CRANE_TIP,))
    stream = S.BagStream(address)
    stream.attach(own)
    _events(session, 1)
    for k in range(5):
        own.publish([(T.CRANE_TIP, _tip(k))])
    for data in (MALFORMED["a frame cut short at the stream's end"][0],
                 MALFORMED["a topic the recorder does not know"][0]):
        sock = _raw(address)
        sock.sendall(data)
        sock.close()
    assert wait_for(lambda: session.stream_events() is not None and len(session.malformed) == 2)
    for k in range(5, 10):
        own.publish([(T.CRANE_TIP, _tip(k))])
    stream.close()
    session.close()
    errors = sorted(m["error"] for m in session.malformed)
    assert "ended inside a frame" in errors[0] and "of revolt_sim_node" in errors[0]
    assert "topic /evil/ticks is not one the recorder knows" in errors[1]
    err = capsys.readouterr().err
    assert err.count("that stream is cut, the bag keeps what it sent before") == 2
    tips = sorted(d for _, d in topic_messages(tmp_path / "run.mcap")[T.CRANE_TIP.name])
    assert tips == sorted(_tip(k) for k in range(10))     # the cut stream's tick 0 was a repeat: kept once
    assert set(topic_messages(tmp_path / "run.mcap")) == {T.CRANE_TIP.name}


def test_a_malformed_frame_of_the_recorders_own_pipe_fails_the_writer_with_the_reason(tmp_path):
    from bags.errors import BagWriteError
    session = SessionProcess(tmp_path / "run.mcap")
    session.add_topic(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos])
    session.on_message(T.CRANE_TIP.name, _tip(0))
    session.flush()
    session._send(_msgs_body((3, 3, b"abc")))
    with pytest.raises(BagWriteError, match=r"bag stream stdin: frame 3: message 1 of 1: topic index 3, "
                                            r"but the source declared 1 topic\(s\) \(the bag keeps what came before\)"):
        session.close()
    assert [d for _, d in topic_messages(tmp_path / "run.mcap")[T.CRANE_TIP.name]] == [_tip(0)]


@pytest.mark.slow      # a headless run's ticks through a writer process (~5-15 s)
def test_a_stream_of_real_ticks_writes_the_in_process_sessions_file(tmp_path):
    """The plain frames carry every byte: a node's ticks of the headless integrated run through
    a stream give the very file the in-process session writes from the same messages."""
    from loading_runs.closed_loop import ClosedLoop
    from loading_runs.scenario import load_scenario
    ticks: list = [[]]                  # the start-up messages, then one list per tick
    loop = ClosedLoop(load_scenario("integrated"), record=lambda spec, data: ticks[-1].append((spec, data)))
    for _ in range(150):
        ticks.append([])
        loop.step()
    sim = FakeOutlets("revolt_sim_node", tuple(T.TOPICS.values()))
    taken = set(S.streamed_topics(sim))
    ticks = [[(spec, d) for spec, d in tick if spec.name in taken] for tick in ticks]
    assert sum(map(len, ticks)) > 1000 and len({s.name for tick in ticks for s, _ in tick}) >= 5

    (tmp_path / "inline").mkdir()
    inline = RecordingSession(BagWriter(tmp_path / "inline" / "run.mcap"))
    for spec in T.TOPICS.values():
        inline.add_topic(spec.name, spec.type_name, [spec.qos])
    for tick in ticks:
        for spec, data in tick:
            inline.on_message(spec.name, data)
    inline.close()

    (tmp_path / "streamed").mkdir()
    address, session = _writer(tmp_path / "streamed")
    stream = S.BagStream(address)
    stream.attach(sim)
    for tick in ticks:
        sim.publish(tick)
    stream.close()
    _events(session, 2)
    session.close()
    assert (tmp_path / "streamed" / "run.mcap").read_bytes() == (tmp_path / "inline" / "run.mcap").read_bytes()


# --- the other ways in ------------------------------------------------------------------------

def test_the_foxglove_server_warns_when_bound_beyond_loopback(capsys):
    from bags.live import LiveServer, exposure_warning
    for host in ("127.0.0.1", "127.0.0.2", "::1", "localhost"):
        assert exposure_warning(host, 8765) is None, host
    for host in ("0.0.0.0", "::", "192.168.1.20"):
        assert "not only on this machine" in exposure_warning(host, 8765), host
    live = LiveServer(port=0)
    live.close()
    assert "warning" not in capsys.readouterr().err
    live = LiveServer(host="0.0.0.0", port=0)
    try:
        err = capsys.readouterr().err
        assert f"warning: the Foxglove server listens on 0.0.0.0:{live.port}, not only on this machine" in err
        assert "anyone who can reach that address sees every topic of the run live" in err
    finally:
        live.close()


def test_a_run_directory_others_may_write_is_warned_about(tmp_path, capsys):
    from loading_runs.launcher import warn_shared_run_dir
    own, shared = tmp_path / "own", tmp_path / "shared"
    own.mkdir(mode=0o700)
    shared.mkdir()
    shared.chmod(0o777)
    assert not warn_shared_run_dir(own)
    assert warn_shared_run_dir(shared)
    assert f"run directory {shared} is writable by others (mode 0777)" in capsys.readouterr().err
