"""bags.writer / recording / reader / schema without a ROS graph.

Messages are serialized with rclpy (as a raw subscription would deliver them, padding
garbage included) and fed to a RecordingSession; the files are read back with our reader,
the mcap reader and rosbags.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_types_from_msg

from bags.errors import BagFormatError
from bags.reader import BagReader, recover
from bags.recording import RecordingSession
from bags.schema import SEPARATOR, parse_ros2msg_schema, ros2msg_schema
from bags.synthetic import synthetic_run
from bags.writer import BagWriter
from msgs_py import topics

SAMPLES = list(synthetic_run(2.5))


def record(path: Path, seed: int | None = None, samples=SAMPLES) -> Path:
    """Record ``samples``; with ``seed``, shuffle the arrival order inside each tick (the
    /clock and /fsm/state messages stay first, as the simulator publishes them)."""
    session = RecordingSession(BagWriter(path), chunk_period_s=1.0)
    for spec in topics.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    ticks: dict[float, list] = {}
    for s in samples:
        ticks.setdefault(s.t, []).append(s)
    rng = random.Random(seed)
    for t in sorted(ticks):
        head = [s for s in ticks[t] if s.spec.name in (topics.CLOCK_TOPIC.name,
                                                      topics.FSM_STATE.name)]
        rest = [s for s in ticks[t] if s.spec.name not in {h.spec.name for h in head}]
        if seed is not None:
            rng.shuffle(rest)
        for s in head + rest:
            session.on_message(s.spec.name, serialize_message(s.msg))
    session.close()
    return path


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    return record(tmp_path_factory.mktemp("bag") / "run.mcap")


def expected_by_topic():
    out: dict[str, list] = {}
    for s in SAMPLES:
        out.setdefault(s.spec.name, []).append(s.msg)
    return out


def test_round_trip_message_for_message(bag):
    got: dict[str, list] = {}
    with open(bag, "rb") as f:  # the plain mcap reader, not ours
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=False):
            cls = topics.message_class(schema.name)
            got.setdefault(channel.topic, []).append(deserialize_message(msg.data, cls))
    assert got == expected_by_topic()


def test_file_layout_is_rosbag2_mcap(bag):
    with open(bag, "rb") as f:
        reader = make_reader(f)
        header, summary = reader.get_header(), reader.get_summary()
        meta = list(reader.iter_metadata())
    assert header.profile == "ros2"
    assert summary.statistics.message_count == len(SAMPLES)
    assert summary.statistics.chunk_count >= 3  # 2.5 s of sim time, one chunk per second
    assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    for ch in summary.channels.values():
        assert ch.message_encoding == "cdr"
        qos = yaml.safe_load(ch.metadata["offered_qos_profiles"])
        assert qos[0]["reliability"] == "reliable" and qos[0]["history"] == "keep_last"
        assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
    assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
    (rosbag2,) = [m for m in meta if m.name == "rosbag2"]
    info = yaml.safe_load(rosbag2.metadata["serialized_metadata"])
    assert info["message_count"] == len(SAMPLES) and info["storage_identifier"] == "mcap"
    assert rosbag2.metadata["ROS_DISTRO"] == "jazzy"
    assert {t["topic_metadata"]["name"] for t in info["topics_with_message_count"]} == \
        set(topics.TOPICS)


def test_schemas_are_complete_ros2msg(bag):
    summary = BagReader(bag).summary()
    for t in summary.topics:
        # our parser: every nested type is defined in the text
        defs = parse_ros2msg_schema(t.type_name, t.schema_text)
        assert "builtin_interfaces/msg/Time" in defs or t.type_name in ("std_msgs/msg/String", "std_msgs/msg/Empty")
        # an independent parser (rosbags) accepts the same text
        assert t.type_name in get_types_from_msg(t.schema_text, t.type_name)


def test_schema_text_format():
    text = ros2msg_schema("geometry_msgs/msg/PointStamped")
    lines = text.splitlines()
    assert lines.count(SEPARATOR) == 3  # Header, Time, Point
    deps = [lines[i + 1] for i, line in enumerate(lines) if line == SEPARATOR]
    assert deps == ["MSG: std_msgs/msg/Header", "MSG: builtin_interfaces/msg/Time",
                    "MSG: geometry_msgs/msg/Point"]
    assert "std_msgs/Header header" in lines[: lines.index(SEPARATOR)]


def test_incomplete_schema_is_rejected():
    blocks = ros2msg_schema("geometry_msgs/msg/PointStamped").split(SEPARATOR + "\n")
    cut = (SEPARATOR + "\n").join(b for b in blocks if not b.startswith("MSG: builtin_"))
    with pytest.raises(Exception, match="builtin_interfaces/msg/Time"):
        parse_ros2msg_schema("geometry_msgs/msg/PointStamped", cut)


def test_rosbags_any_reader_decodes_every_message(bag):
    want = expected_by_topic()
    got: dict[str, int] = {}
    with AnyReader([bag]) as reader:
        assert reader.message_count == len(SAMPLES)
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)  # raises on any mismatch
            got[conn.topic] = got.get(conn.topic, 0) + 1
    assert got == {k: len(v) for k, v in want.items()}


def test_log_time_is_simulation_time(bag):
    reader = BagReader(bag)
    times = [(m.topic, m.log_time_ns) for m in reader.messages()]
    assert [t for _, t in times] == sorted(t for _, t in times)  # released in log-time order
    # stamped messages: log time = header stamp exactly (integer ns of k * 20 ms)
    for m in reader.messages(topics=[topics.SHIP_ODOM.name, topics.MARKERS.name]):
        assert m.log_time_ns % 20_000_000 == 0
    fsm = [m.log_time_ns for m in reader.messages(topics=[topics.FSM_STATE.name])]
    assert fsm[0] == 0 and fsm[1] == 500_000_000  # String: time of the preceding /clock


def test_same_run_twice_gives_identical_files(tmp_path):
    a = record(tmp_path / "a" / "run.mcap", seed=1)
    b = record(tmp_path / "b" / "run.mcap", seed=2)
    assert a.read_bytes() == b.read_bytes()


def test_summary_counts_and_rates(bag):
    s = BagReader(bag).summary()
    assert s.complete and s.error is None
    odom = s.topic(topics.SHIP_ODOM.name)
    assert odom.count == 126 and odom.type_name == "nav_msgs/msg/Odometry"
    assert odom.rate_hz == pytest.approx(50.0, rel=1e-9)  # exact 20 ms stamps
    assert s.topic(topics.MARKERS.name).rate_hz == pytest.approx(10.0, rel=1e-9)
    assert s.duration_ns == 2_500_000_000


def test_time_and_topic_filters(bag):
    r = BagReader(bag)
    msgs = list(r.messages(topics=[topics.CRANE_TIP.name], start_ns=1_000_000_000,
                           end_ns=2_000_000_000))
    assert len(msgs) == 50 and msgs[0].log_time_ns == 1_000_000_000
    with pytest.raises(BagFormatError, match="/nope"):
        list(r.messages(topics=["/nope"]))


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_bag_gives_prefix_or_one_line_error(bag, tmp_path_factory, frac):
    data = bag.read_bytes()
    cut = int(frac * len(data))
    path = tmp_path_factory.mktemp("cut") / "cut.mcap"
    path.write_bytes(data[:cut])
    full = [(m.topic, m.log_time_ns, m.data) for m in BagReader(bag).messages()]
    try:
        reader = BagReader(path)
        s = reader.summary()
    except BagFormatError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)
        assert cut < 8  # only a file without the magic is refused outright
        return
    got = [(m.topic, m.log_time_ns, m.data) for m in reader.messages()]
    if cut == len(data):
        assert s.complete and got == full
        return
    assert not s.complete and "\n" not in s.error and str(path) in s.error
    # the readable prefix: complete chunks only, so a prefix of the full recording
    assert got == full[:len(got)]
    fixed = recover(path, path.with_name("fixed.mcap"))
    assert fixed.complete and fixed.message_count == len(got)


def test_killed_recording_keeps_finished_chunks(tmp_path):
    """What SIGKILL leaves: the writer never closed; finished chunks are on disk."""
    path = tmp_path / "killed.mcap"
    session = RecordingSession(BagWriter(path), chunk_period_s=0.5)
    for spec in topics.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    for s in SAMPLES:
        session.on_message(s.spec.name, serialize_message(s.msg))
    # no close(): the file handle is abandoned as a killed process would
    s = BagReader(path).summary()
    assert not s.complete
    assert s.end_ns >= 1_500_000_000  # chunks up to 2.0 s were cut and flushed
    fixed = recover(path, tmp_path / "fixed.mcap")
    with AnyReader([tmp_path / "fixed.mcap"]) as reader:
        assert reader.message_count == fixed.message_count > 0
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)


def test_not_a_bag_errors_are_one_line(tmp_path):
    p = tmp_path / "x.mcap"
    p.write_bytes(b"hello world, not mcap")
    with pytest.raises(BagFormatError, match=r"x.mcap: not an MCAP file"):
        BagReader(p).summary()
    with pytest.raises(BagFormatError, match="no such bag file"):
        BagReader(tmp_path / "missing.mcap")
