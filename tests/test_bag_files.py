"""bags.writer / recording / reader / schema without a ROS graph.

Messages are serialized with rclpy (as a raw subscription would deliver them, padding
garbage included) and fed to a RecordingSession; the files are read back with our reader,
the mcap reader and rosbags.
"""

from __future__ import annotations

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
from bags.schema import (SEPARATOR, full_text, installed_msg_text, msg_dependencies,
                         parse_ros2msg_schema, ros2msg_schema)
from bags.writer import BagWriter
from msgs_py import topics
from msgs_py.cdr import normalize
from msgs_py.ros import message_class

from helpers.bags import SAMPLES, record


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
            cls = message_class(schema.name)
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
    assert info["ros_distro"] == "jazzy"
    assert {t["topic_metadata"]["name"] for t in info["topics_with_message_count"]} == \
        set(topics.TOPICS)


#: rosbag2 jazzy's BagMetadata as YAML::convert<BagMetadata>::encode writes it
#: (rosbag2_storage/include/rosbag2_storage/yaml.hpp), key for key, in order.
ROSBAG2_KEYS = ["version", "storage_identifier", "duration", "starting_time", "message_count",
                "topics_with_message_count", "compression_format", "compression_mode",
                "relative_file_paths", "files", "custom_data", "ros_distro"]
ROSBAG2_TOPIC_KEYS = ["name", "type", "serialization_format", "offered_qos_profiles",
                      "type_description_hash"]
ROSBAG2_QOS_KEYS = ["history", "depth", "reliability", "durability", "deadline", "lifespan",
                    "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"]


def test_rosbag2_metadata_as_rosbag2_writes_it(bag, tmp_path):
    with open(bag, "rb") as f:
        reader = make_reader(f)
        (record,) = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        channels = reader.get_summary().channels.values()
    assert list(record.metadata) == ["serialized_metadata"]  # jazzy: ros_distro is inside
    text = record.metadata["serialized_metadata"]
    qos_texts = [ch.metadata["offered_qos_profiles"] for ch in channels]
    for t in [text, *qos_texts]:  # yaml-cpp writes no anchors or aliases
        assert "&id" not in t and "*id" not in t and not t.endswith("\n")
    info = yaml.safe_load(text)
    assert list(info) == ROSBAG2_KEYS and info["version"] == 9
    for entry in info["topics_with_message_count"]:
        assert list(entry) == ["topic_metadata", "message_count"]
        assert list(entry["topic_metadata"]) == ROSBAG2_TOPIC_KEYS
        for qos in entry["topic_metadata"]["offered_qos_profiles"]:
            assert list(qos) == ROSBAG2_QOS_KEYS
    assert list(info["files"][0]) == ["path", "starting_time", "duration", "message_count"]
    # yaml-cpp's spelling of empty values, and sequences indented under their key
    assert 'compression_format: ""\n' in text and "\ncustom_data: ~\n" in text
    assert "\nrelative_file_paths:\n  - run.mcap\n" in text
    # a rosbag2 directory: metadata.yaml is that node under rosbag2_bagfile_information, as
    # rosbag2's MetadataIo writes it; rosbags' directory reader parses every key of it
    d = tmp_path / "run"
    d.mkdir()
    (d / "run.mcap").write_bytes(bag.read_bytes())
    (d / "metadata.yaml").write_text("rosbag2_bagfile_information:\n" + "".join(
        f"  {line}\n" for line in text.splitlines()))
    with AnyReader([d]) as r:
        assert r.message_count == len(SAMPLES)
        assert {c.topic for c in r.connections} == set(topics.TOPICS)
        for conn in r.connections:
            assert conn.ext.offered_qos_profiles and conn.digest.startswith("RIHS01_")
        assert sum(1 for _ in r.messages()) == len(SAMPLES)


def test_schemas_are_complete_ros2msg(bag):
    summary = BagReader(bag).summary()
    for t in summary.topics:
        # our parser: every nested type is defined in the text
        defs = parse_ros2msg_schema(t.type_name, t.schema_text)
        assert "builtin_interfaces/msg/Time" in defs or t.type_name in ("std_msgs/msg/String", "std_msgs/msg/Empty")
        # an independent parser (rosbags) accepts the same text
        assert t.type_name in get_types_from_msg(t.schema_text, t.type_name)


def test_schema_text_format():
    """As rosbag2 writes it: file text verbatim, then "\\n", 80 '=', ``MSG: <name as the field
    spells it>`` per dependency, depth-first, a file's dependencies in sorted order."""
    text = ros2msg_schema("geometry_msgs/msg/PointStamped")
    lines = text.splitlines()
    assert lines.count(SEPARATOR) == 3  # Point, Header, Time
    deps = [lines[i + 1] for i, line in enumerate(lines) if line == SEPARATOR]
    # "Point point" (bare: the file's package) sorts before "std_msgs/Header header"
    assert deps == ["MSG: geometry_msgs/Point", "MSG: std_msgs/Header",
                    "MSG: builtin_interfaces/Time"]
    assert "std_msgs/Header header" in lines[: lines.index(SEPARATOR)]
    assert all(lines[i - 1] == "" for i, line in enumerate(lines) if line == SEPARATOR)
    assert text.endswith("uint32 nanosec\n")
    assert text.startswith(installed_msg_text("geometry_msgs/msg/PointStamped"))


#: rcl_interfaces/msg/ParameterEvent as rosbag2's recorder stored it: the schema record of
#: rosbag2's own test bag rosbag2_cpp/test/rosbag2_cpp/bags/topics_and_services.mcap (recorded
#: with rolling in 2023; local_message_definition_source.cpp is the same on the jazzy branch).
ROSBAG2_PARAMETER_EVENT = (
    '# This message contains a parameter event.\n'
    '# Because the parameter event was an atomic update, a specific parameter name\n'
    '# can only be in one of the three sets.\n'
    '\n'
    '# The time stamp when this parameter event occurred.\n'
    'builtin_interfaces/Time stamp\n'
    '\n'
    '# Fully qualified ROS path to node.\n'
    'string node\n'
    '\n'
    '# New parameters that have been set for this node.\n'
    'Parameter[] new_parameters\n'
    '\n'
    '# Parameters that have been changed during this event.\n'
    'Parameter[] changed_parameters\n'
    '\n'
    '# Parameters that have been deleted during this event.\n'
    'Parameter[] deleted_parameters\n'
    '\n'
    '================================================================================\n'
    'MSG: builtin_interfaces/Time\n'
    '# This message communicates ROS Time defined here:\n'
    '# https://design.ros2.org/articles/clock_and_time.html\n'
    '\n'
    '# The seconds component, valid over all int32 values.\n'
    'int32 sec\n'
    '\n'
    '# The nanoseconds component, valid in the range [0, 1e9).\n'
    'uint32 nanosec\n'
    '\n'
    '================================================================================\n'
    'MSG: rcl_interfaces/Parameter\n'
    '# This is the message to communicate a parameter. It is an open struct with an enum in\n'
    '# the descriptor to select which value is active.\n'
    '\n'
    '# The full name of the parameter.\n'
    'string name\n'
    '\n'
    "# The parameter's value which can be one of several types, see\n"
    '# `ParameterValue.msg` and `ParameterType.msg`.\n'
    'ParameterValue value\n'
    '\n'
    '================================================================================\n'
    'MSG: rcl_interfaces/ParameterValue\n'
    '# Used to determine which of the next *_value fields are set.\n'
    '# ParameterType.PARAMETER_NOT_SET indicates that the parameter was not set\n'
    '# (if gotten) or is uninitialized.\n'
    '# Values are enumerated in `ParameterType.msg`.\n'
    '\n'
    '# The type of this parameter, which corresponds to the appropriate field below.\n'
    'uint8 type\n'
    '\n'
    '# "Variant" style storage of the parameter value. Only the value corresponding\n'
    '# the type field will have valid information.\n'
    '\n'
    '# Boolean value, can be either true or false.\n'
    'bool bool_value\n'
    '\n'
    '# Integer value ranging from -9,223,372,036,854,775,808 to\n'
    '# 9,223,372,036,854,775,807.\n'
    'int64 integer_value\n'
    '\n'
    '# A double precision floating point value following IEEE 754.\n'
    'float64 double_value\n'
    '\n'
    '# A textual value with no practical length limit.\n'
    'string string_value\n'
    '\n'
    '# An array of bytes, used for non-textual information.\n'
    'byte[] byte_array_value\n'
    '\n'
    '# An array of boolean values.\n'
    'bool[] bool_array_value\n'
    '\n'
    '# An array of 64-bit integer values.\n'
    'int64[] integer_array_value\n'
    '\n'
    '# An array of 64-bit floating point values.\n'
    'float64[] double_array_value\n'
    '\n'
    '# An array of string values.\n'
    'string[] string_array_value\n'
)


def test_schema_text_is_what_rosbag2_writes():
    """rosbag2's algorithm on rosbag2's files gives rosbag2's bytes: the files are cut back out
    of the text rosbag2 recorded, and full_text must put them together the same way (bare
    names take the file's package, sorted order, each once, a blank line before each block)."""
    blocks = ROSBAG2_PARAMETER_EVENT.split(f"\n{SEPARATOR}\n")
    files = {"rcl_interfaces/msg/ParameterEvent": blocks[0]}
    for b in blocks[1:]:
        header, _, body = b.partition("\n")
        files[header.removeprefix("MSG: ")] = body
    assert list(files)[1:] == ["builtin_interfaces/Time", "rcl_interfaces/Parameter",
                               "rcl_interfaces/ParameterValue"]
    assert full_text("rcl_interfaces/msg/ParameterEvent", files.__getitem__) == \
        ROSBAG2_PARAMETER_EVENT
    # rosbag2_cpp's test_local_message_definition_source.cpp, can_find_msg_deps
    small = {"rosbag2_test_msgdefs/ComplexMsg": "rosbag2_test_msgdefs/BasicMsg b\n",
             "rosbag2_test_msgdefs/BasicMsg": "float32 c\n"}
    assert full_text("rosbag2_test_msgdefs/ComplexMsg", small.__getitem__) == (
        "rosbag2_test_msgdefs/BasicMsg b\n"
        "\n"
        "================================================================================\n"
        "MSG: rosbag2_test_msgdefs/BasicMsg\n"
        "float32 c\n")


def test_dependencies_found_as_rosbag2_finds_them():
    text = ("# Foo[] commented_out\n"
            "uint8 KIND=1\n"
            "string<=8 bounded\n"
            "  Zed[<=3] zs\n"
            "other_pkg/msg/Spelled spelled\n"
            "Bar[4] bars # a comment\n"
            "wstring w\n"
            "float64[] values [1.0, 2.0]\n")
    assert msg_dependencies(text, "pkg") == ["other_pkg/msg/Spelled", "pkg/Bar", "pkg/Zed"]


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


def test_log_times_never_go_back_in_file_order(tmp_path):
    """A message that arrives after the reorder window has passed its stamp (seen in a
    multi-process bag: /visualization/markers stamped 7.30 s written after 7.42 s) is written
    at the last released log time, with its stamp as publish time: log times in file order
    never decrease, and the data is the message's, unchanged."""
    path = tmp_path / "late.mcap"
    session = RecordingSession(BagWriter(path), reorder_window_s=0.2, chunk_period_s=1.0)
    for spec in topics.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    late = next(s for s in SAMPLES if s.spec.name == topics.MARKERS.name and s.t == 1.0)
    late_data = serialize_message(late.msg)
    delivered = False
    for s in SAMPLES:  # the marker of t = 1.00 s arrives after every message up to t = 1.60 s
        if s.t > 1.6 and not delivered:
            session.on_message(late.spec.name, late_data)
            delivered = True
        if s is not late:
            session.on_message(s.spec.name, serialize_message(s.msg))
    assert delivered
    assert session.counters()[topics.MARKERS.name].late == 1
    session.close()
    with open(path, "rb") as f:
        order = [(ch.topic, m.log_time, m.publish_time, m.data)
                 for _, ch, m in make_reader(f).iter_messages(log_time_order=False)]
    times = [t for _, t, _, _ in order]
    assert all(a <= b for a, b in zip(times, times[1:])), "log time went back in file order"
    (marker,) = [o for o in order if o[0] == topics.MARKERS.name and o[2] == 1_000_000_000]
    # released: everything up to the newest stamp minus the window (t = 1.60 s + one tick - 0.2)
    assert 1_000_000_000 < marker[1] <= 1_420_000_000
    assert marker[3] == normalize("visualization_msgs/msg/MarkerArray", late_data)
    assert len(order) == len(SAMPLES)


def test_same_run_twice_gives_identical_files(tmp_path):
    a = record(tmp_path / "a" / "run.mcap", seed=1)
    b = record(tmp_path / "b" / "run.mcap", seed=2)
    assert a.read_bytes() == b.read_bytes()


def test_the_writers_fast_message_path_writes_the_mcap_librarys_bytes(tmp_path, monkeypatch):
    """bags.writer._FastMessages (the Message records written straight into the mcap writer's
    chunk) against the library's own ``Writer.add_message``: the same samples give the same
    file, byte for byte (chunks, message indexes, statistics, summary, CRCs); and the fast path
    was taken (mcap 1.x's internals found)."""
    import bags.writer as W
    taken = []
    real = W._FastMessages.of

    def spy(writer):
        fast = real(writer)
        taken.append(fast is not None)
        return fast
    monkeypatch.setattr(W._FastMessages, "of", staticmethod(spy))
    fast = record(tmp_path / "fast" / "run.mcap", seed=3)
    monkeypatch.setattr(W._FastMessages, "of", staticmethod(lambda writer: None))
    library = record(tmp_path / "library" / "run.mcap", seed=3)
    assert taken == [True]
    assert fast.read_bytes() == library.read_bytes()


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


@pytest.mark.slow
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


@pytest.mark.slow      # a recording abandoned as a killed one is, its chunks recovered and decoded (~3-6 s)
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
