"""msgs_py.cdr: canonical bytes that rosbags decodes and rclpy round-trips."""

import struct
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore

from msgs_py import cdr, topics
from msgs_py.ros import message_class, messages
from msgs_py.errors import CdrError

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

floats = st.floats(allow_nan=False, width=64)
names = st.lists(st.text(st.characters(codec="utf-8", exclude_characters="\x00"),
                         max_size=9), max_size=4)


def sample_messages():
    """One realistic message per topic type (what the nodes will publish)."""
    return [
        messages.clock(1.02),
        messages.odometry(1.02, [1, 2, 3], [0.01, -0.02, 1.5], [0.5, 0, 0], [0, 0, 0.01]),
        messages.crane_joint_state(1.02, [np.pi, 0.663, -0.995], [0, 0, 0]),
        messages.point_stamped(1.02, [10.0, 5.0, 20.0]),
        messages.winch_state(1.02, 2.5, 0.0, 14715.0),
        messages.fsm_state("STANDBY"),
        messages.joint_rate_cmd(1.02, [0.1, 0.0, -0.1]),
        messages.winch_speed_cmd(1.02, 0.2),
        messages.vector3_stamped(1.02, [0.1, 0.2, 0.0]),
        messages.wrench_stamped(1.02, [1e5, 0, 0], [0, 0, 0]),
        messages.joint_reference(1.02, [1, 2, 3], [0, 0, 0], [0.1, 0.1, 0.1]),
        messages.p2p_goal(0.0, [0, 0.663, -0.995], [0] * 3, [0.1] * 3, [1.326, 0.702, -1.006],
                    [0] * 3, [-0.1] * 3, 10.0),
        messages.diagnostic_array(1.02, [("WARN", "sim", "late", {"n": 1})]),
    ] + [message_class(spec)() for spec in topics.TOPICS.values()]  # defaults: empty everything


@pytest.mark.parametrize("msg", sample_messages(), ids=lambda m: type(m).__name__)
def test_normalized_bytes_are_canonical(msg):
    type_name = messages.type_name_of(msg)
    raw = serialize_message(msg)
    canon = cdr.normalize(type_name, raw)
    # rclpy reads the canonical bytes back to the same message ...
    assert deserialize_message(canon, type(msg)) == msg
    # ... rosbags accepts them and its own (zero-padding) serializer gives the same bytes.
    decoded = TYPESTORE.deserialize_cdr(canon, type_name)
    assert TYPESTORE.serialize_cdr(decoded, type_name) == canon
    assert len(canon) <= len(raw)
    assert cdr.normalize(type_name, canon) == canon  # idempotent


@settings(max_examples=150, deadline=None)
@given(names, st.data())
@pytest.mark.slow      # 150 examples through rclpy's serializer (~10-25 s)
def test_joint_states_any_shape(joint_names, data):
    n = len(joint_names)
    arrays = [data.draw(st.one_of(st.just([]), st.lists(floats, min_size=n, max_size=n)))
              for _ in range(3)]
    msg = messages.joint_state(data.draw(st.integers(0, 10**6)) * 0.02, joint_names, *arrays,
                         frame_id=data.draw(st.text(max_size=5).filter(lambda s: "\0" not in s)))
    canon = messages.serialize(msg)
    assert deserialize_message(canon, type(msg)) == msg
    decoded = TYPESTORE.deserialize_cdr(canon, "sensor_msgs/msg/JointState")
    assert list(decoded.name) == joint_names
    for got, want in zip((decoded.position, decoded.velocity, decoded.effort), arrays):
        np.testing.assert_array_equal(got, want)  # float64 carried bit for bit
    assert TYPESTORE.serialize_cdr(decoded, "sensor_msgs/msg/JointState") == canon


def test_measured_rclpy_defect_that_normalize_fixes():
    """rclpy leaves 4 slack bytes after an empty trailing float64[]: rosbags rejects them."""
    msg = messages.crane_joint_state(0.0, [1, 2, 3], [0, 0, 0])  # effort = []
    raw = serialize_message(msg)
    with pytest.raises(Exception, match="size mismatch"):
        TYPESTORE.deserialize_cdr(raw, "sensor_msgs/msg/JointState")
    assert len(raw) - len(messages.serialize(msg)) == 4


_CHILD = """
import msgs_py, sys
from msgs_py.ros import messages
from rclpy.serialization import serialize_message
m = messages.crane_joint_state(0.0, [1, 2, 3], [0, 0, 0])
sys.stdout.write(serialize_message(m).hex() + " " + messages.serialize(m).hex())
"""


@pytest.mark.slow      # two child processes with rclpy (~5-15 s)
def test_canonical_bytes_identical_across_processes():
    outs = [subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]
    assert outs[0][1] == outs[1][1]  # canonical: identical
    # rclpy's own bytes differ only where padding is (decoded content is equal).
    raw = [bytes.fromhex(o[0]) for o in outs]
    assert cdr.normalize("sensor_msgs/msg/JointState", raw[0]) == bytes.fromhex(outs[0][1])


def test_truncated_and_foreign_data_raise_cdr_error():
    canon = messages.serialize(messages.odometry(0.0, [1, 2, 3], [0, 0, 0], [0, 0, 0], [0, 0, 0]))
    for cut in (0, 3, 5, 20, len(canon) - 1):
        with pytest.raises(CdrError):
            cdr.normalize("nav_msgs/msg/Odometry", canon[:cut])
    with pytest.raises(CdrError, match="encapsulation"):
        cdr.normalize("nav_msgs/msg/Odometry", b"\x07\x07" + canon[2:])


def _normalize_fresh(type_name, data):
    """normalize without the replay cache (the reference walk)."""
    saved = dict(cdr._PLANS)
    cdr._PLANS.clear()
    try:
        return cdr.normalize(type_name, data)
    finally:
        cdr._PLANS.clear()
        cdr._PLANS.update(saved)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(names, st.integers(0, 2), st.binary(min_size=0, max_size=64)), min_size=1, max_size=6))
@pytest.mark.slow      # 300 examples (~5-13 s)
def test_replayed_walks_equal_fresh_walks(runs):
    """normalize replays the last walk of data of the same type and length: data whose
    strings/sequences are laid out differently but have the same total length (names 'ab','c'
    vs 'a','bc'), dirty padding (random bytes) and truncated data must still come out as the
    reference walk gives them (or raise as it does)."""
    tn = "sensor_msgs/msg/JointState"
    for joint_names, nfields, noise in runs:
        n = len(joint_names)
        msg = messages.joint_state(0.02, joint_names, *([[0.5] * n] * nfields + [[]] * (3 - nfields)))
        canon = messages.serialize(msg)
        dirty = bytearray(canon)
        for i, b in enumerate(noise):       # scribble over bytes: padding, lengths, values alike
            dirty[(i * 7) % len(dirty)] = b
        for data in (canon, bytes(dirty), canon + b"\x00" * 4, canon[:-3]):
            try:
                want = _normalize_fresh(tn, data)
            except CdrError:
                with pytest.raises(CdrError):
                    cdr.normalize(tn, data)
                continue
            assert cdr.normalize(tn, data) == want
            assert cdr.normalize(tn, data) == want      # second call: from the plan


def test_replay_checks_every_length_field():
    """Same type and length, names 'ab','c' vs 'a','bc': the second must not reuse the first's plan."""
    tn = "sensor_msgs/msg/JointState"
    a = serialize_message(messages.joint_state(0.0, ["ab", "c"], [1.0, 2.0]))
    b = bytearray(serialize_message(messages.joint_state(0.0, ["a", "bc"], [1.0, 2.0])))
    assert len(a) == len(b)
    cdr._PLANS.clear()
    want_b = cdr.normalize(tn, bytes(b))
    for start, stop, _ in cdr._PLANS[(tn, len(b), b"\x00\x01")].pads:   # dirty b's padding
        b[start:stop] = b"\xff" * (stop - start)
    b = bytes(b)
    cdr._PLANS.clear()
    ca = cdr.normalize(tn, a)                 # a's plan is cached
    cb = cdr.normalize(tn, b)
    assert cb == want_b and ca == _normalize_fresh(tn, a)
    assert deserialize_message(cb, type(messages.joint_state(0.0, []))).name == ["a", "bc"]


# --- layouts, writers and readers compiled from the .msg files --------------------------------

def _all_types():
    from msgs_py import msgdef
    names = set()
    for spec in topics.TOPICS.values():
        names.add(spec.type_name)
        names.update(msgdef.dependency_closure(spec.type_name))
    return sorted(names)


@pytest.mark.parametrize("type_name", _all_types())
def test_writer_of_the_default_message_is_rclpys_canonical_bytes(type_name):
    """Every type the project uses (and every nested one): a Writer with nothing given
    writes the default message as rclpy serializes it (canonical), and a Reader of every
    top-level field reads it back without error."""
    msg = message_class(type_name)()
    data = cdr.Writer(type_name, {}).pack()
    assert data == messages.serialize(msg)
    assert deserialize_message(data, type(msg)) == msg
    paths = [f.path for f in cdr.leaves(type_name)]
    assert len(cdr.Reader(type_name, paths).read(serialize_message(msg))) == len(paths)


def test_leaves_name_the_fields_in_wire_order():
    paths = [f.path for f in cdr.leaves("nav_msgs/msg/Odometry")]
    assert paths[:4] == ["header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "child_frame_id"]
    assert paths[4:8] == ["pose.pose.position.x", "pose.pose.position.y", "pose.pose.position.z",
                          "pose.pose.orientation.x"]
    assert "pose.covariance" in paths and paths[-1] == "twist.covariance"
    status = {f.path: f for f in cdr.leaves("diagnostic_msgs/msg/DiagnosticArray")}["status"]
    assert [f.path for f in status.inner] == ["level", "name", "message", "hardware_id", "values"]


def test_writer_specs_are_checked():
    with pytest.raises(CdrError, match="no field"):
        cdr.Writer("geometry_msgs/msg/PointStamped", {"header.frame": "world"})
    with pytest.raises(CdrError, match="is a message"):
        cdr.Writer("geometry_msgs/msg/PointStamped", {"point": 1.0})
    with pytest.raises(CdrError, match="needs its length"):
        cdr.Writer("sensor_msgs/msg/JointState", {"position": cdr.VAR})
    with pytest.raises(CdrError, match="not variable"):
        cdr.Writer("sensor_msgs/msg/JointState", {"name": cdr.VAR})
    w = cdr.Writer("geometry_msgs/msg/PointStamped", {"header.stamp": cdr.VAR, "point": cdr.VAR})
    assert w.size == 5
    with pytest.raises(struct.error):
        w.pack(1, 2, 3.0)
    with pytest.raises(CdrError, match="no field"):
        cdr.Reader("geometry_msgs/msg/PointStamped", ["point.w"])


@settings(max_examples=150, deadline=None)
@given(names, st.data())
@pytest.mark.slow      # 150 examples through rclpy (~3-8 s)
def test_writer_and_reader_agree_with_rclpy_for_any_joint_state(joint_names, data):
    n = len(joint_names)
    arrays = [data.draw(st.one_of(st.just([]), st.lists(floats, min_size=n, max_size=n))) for _ in range(3)]
    frame = data.draw(st.text(max_size=5).filter(lambda s: "\0" not in s))
    msg = messages.joint_state(0.02, joint_names, *arrays, frame_id=frame)
    spec = {"header.stamp": cdr.VAR, "header.frame_id": frame, "name": joint_names}
    spec.update({f: cdr.Var(len(a)) for f, a in zip(("position", "velocity", "effort"), arrays)})
    w = cdr.Writer("sensor_msgs/msg/JointState", spec)
    data_ = w.pack(0, 20_000_000, *arrays[0], *arrays[1], *arrays[2])
    assert data_ == messages.serialize(msg)
    r = cdr.Reader("sensor_msgs/msg/JointState", ["header", "name", "position", "velocity", "effort"])
    for raw in (data_, serialize_message(msg)):
        header, got_names, *got = r.read(raw)
        assert header == (0, 20_000_000, frame) and list(got_names) == joint_names
        for g, a in zip(got, arrays):
            np.testing.assert_array_equal(g, a)


any_text = st.text(st.characters(codec="utf-8"), max_size=9)     # NULs and multi-byte characters too


@settings(max_examples=200, deadline=None)
@given(names, st.data())
@pytest.mark.slow      # 200 examples through rclpy (~4-10 s)
def test_variable_strings_write_the_bytes_of_the_same_strings_fixed(joint_names, data):
    """A writer with variable strings (TEXT: the frame, every joint name) writes, for any texts,
    the bytes of the writer with those strings fixed in its shape (rclpy's canonical bytes):
    the padding after a string of any length, before the float64 arrays, is the same."""
    n = len(joint_names)
    arrays = [data.draw(st.one_of(st.just([]), st.lists(floats, min_size=n, max_size=n))) for _ in range(3)]
    frame = data.draw(any_text)
    texts = data.draw(st.lists(any_text, min_size=n, max_size=n))
    sized = {f: cdr.Var(len(a)) for f, a in zip(("position", "velocity", "effort"), arrays)}
    variable = cdr.Writer("sensor_msgs/msg/JointState", {"header.stamp": cdr.VAR, "header.frame_id": cdr.TEXT,
                                                         "name": [cdr.TEXT] * n, **sized})
    fixed = cdr.Writer("sensor_msgs/msg/JointState", {"header.stamp": cdr.VAR, "header.frame_id": frame,
                                                      "name": texts, **sized})
    numbers = [*arrays[0], *arrays[1], *arrays[2]]
    got = variable.pack(0, 20_000_000, frame, *texts, *numbers)
    assert got == fixed.pack(0, 20_000_000, *numbers)
    msg = messages.joint_state(0.02, [t.split("\0")[0] for t in texts], *arrays, frame_id=frame.split("\0")[0])
    assert got == messages.serialize(msg)
    # the stamp, then a string, then numbers that need 8-byte alignment
    point = cdr.Writer("geometry_msgs/msg/PointStamped", {"header.stamp": cdr.VAR, "header.frame_id": cdr.TEXT,
                                                          "point": cdr.VAR})
    assert point.pack(1, 2, frame, 0.5, -1.0, 3.0) == messages.serialize(
        messages.point_stamped(1.000000002, [0.5, -1.0, 3.0], frame_id=frame.split("\0")[0]))


def test_a_variable_string_is_a_str_and_is_given_per_element():
    w = cdr.Writer("geometry_msgs/msg/PointStamped", {"header.frame_id": cdr.TEXT})
    assert w.size == 1 and w.texts == (0,)
    with pytest.raises(CdrError, match="header.frame_id: a string field needs a str, got bytes"):
        w.pack(b"world")
    with pytest.raises(CdrError, match="count of a string sequence is part of the shape"):
        cdr.Writer("sensor_msgs/msg/JointState", {"name": cdr.TEXT})
