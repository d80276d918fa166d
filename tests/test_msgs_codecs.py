"""msgs_py.codecs: the bytes the nodes publish are the canonical CDR of the messages the
msgs_py.ros.messages builders make (so bags do not change), and the raw decoders give the
same records as the message parsers for any CDR rclpy produces."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message

from msgs_py import cdr, codecs, topics as T
from msgs_py.codecs import (decode_diagnostic_array, decode_fsm_status, decode_joint_state, decode_odometry,
                            decode_point_stamped, decode_stamp_ns, encode_clock, encode_crane_joint_state,
                            encode_diagnostic_array, encode_fsm_status, encode_joint_rate_cmd, encode_joint_reference,
                            encode_joint_state, encode_marker_array, encode_odometry, encode_point_stamped,
                            encode_vector3_stamped, encode_winch_length_error, encode_winch_length_ref,
                            encode_winch_speed_cmd, encode_winch_state, encode_wrench_stamped)
from msgs_py.errors import CodecError, ConversionError
from msgs_py.records import (DIAGNOSTIC_LEVELS, FSM_CONTROLLERS, JOB_VALUES, WatchdogEntry, fsm_status_diagnostics,
                             watchdog_diagnostics)
from msgs_py.timing import sec_nanosec
from msgs_py.ros import message_class, messages

# finite and non-finite doubles (a diverging controller may publish inf / nan)
doubles = st.floats(width=64)
vec3 = st.tuples(doubles, doubles, doubles)
small = st.floats(-4.0, 4.0)
times = st.integers(0, 10**7).map(lambda k: k * 0.02) | st.floats(0, 1e6)
text = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=40)


def same(a: bytes, msg) -> None:
    assert a == messages.serialize(msg)


@settings(max_examples=200, deadline=None)
@given(times, vec3, st.tuples(small, small, small), vec3, vec3)
def test_odometry_bytes_are_the_canonical_message(t, p, rpy, v, w):
    same(encode_odometry(t, p, rpy, v, w), messages.odometry(t, p, rpy, v, w))
    same(encode_odometry(t, np.array(p), np.array(rpy), v, w, child_frame_id=T.SPREADER_FRAME),
         messages.odometry(t, p, rpy, v, w, child_frame_id=T.SPREADER_FRAME))


@settings(max_examples=200, deadline=None)
@given(times, vec3, vec3, doubles, doubles, doubles)
def test_joint_state_point_wrench_clock_bytes(t, a, b, x, y, z):
    same(encode_crane_joint_state(t, a, b), messages.crane_joint_state(t, a, b))
    same(encode_joint_rate_cmd(t, np.array(a)), messages.joint_rate_cmd(t, a))
    same(encode_winch_state(t, x, y, z), messages.winch_state(t, x, y, z))
    same(encode_winch_speed_cmd(t, x), messages.winch_speed_cmd(t, x))
    same(encode_winch_length_ref(t, x, y), messages.winch_length_ref(t, x, y))
    same(encode_winch_length_error(t, x, y), messages.winch_length_error(t, x, y))
    same(encode_point_stamped(t, a), messages.point_stamped(t, a))
    same(encode_vector3_stamped(t, np.array(b)), messages.vector3_stamped(t, b))
    same(encode_wrench_stamped(t, a, b), messages.wrench_stamped(t, a, b))
    same(encode_clock(t), messages.clock(t))
    same(encode_joint_reference(t, a, b, np.array(b)), messages.joint_reference(t, a, b, b))


@settings(max_examples=150, deadline=None)
@given(times, st.sampled_from(T.FSM_STATES), text, doubles,
       st.fixed_dictionaries({k: st.booleans() for k in FSM_CONTROLLERS}))
def test_fsm_status_bytes_and_decoding(t, state, reason, since, enabled):
    data = encode_fsm_status(t, state, reason, since, enabled)
    msg = messages.fsm_status(t, state, reason, since, enabled)
    same(data, msg)
    got = decode_fsm_status(serialize_message(msg))     # rclpy's bytes (padding not zeroed)
    want = messages.fsm_status_to_numpy(msg)
    assert (got.t, got.state, got.reason, got.enabled) == (want.t, want.state, want.reason, want.enabled)
    assert got.since == want.since or (math.isnan(got.since) and math.isnan(want.since))


job_values = st.fixed_dictionaries({k: st.one_of(text, doubles.map(repr)) for k in JOB_VALUES})


@settings(max_examples=150, deadline=None)
@given(times, st.sampled_from(T.FSM_STATES), text, doubles,
       st.fixed_dictionaries({k: st.booleans() for k in FSM_CONTROLLERS}), job_values)
@pytest.mark.slow      # 150 examples through rclpy (~3-8 s)
def test_job_status_bytes_are_those_of_its_strings_fixed_and_decode_back(t, state, reason, since, enabled, job):
    """A job's ``/fsm/status`` (values that change every tick: the leg's target, the reason's
    numbers) is written by one writer per structure; its bytes are rclpy's canonical bytes of
    the message and those of a writer with every string fixed in its shape (the encoding
    before), and they decode back to the same state, reason and job values."""
    data = encode_fsm_status(t, state, reason, since, enabled, job)
    statuses = fsm_status_diagnostics(state, reason, since, enabled, job)
    same(data, messages.diagnostic_array(t, statuses))
    ((_, name, message, values),) = statuses
    fixed = cdr.Writer("diagnostic_msgs/msg/DiagnosticArray", {
        "header.stamp": cdr.VAR, "status": [{"level": DIAGNOSTIC_LEVELS["OK"], "name": name, "message": message,
                                             "values": [{"key": k, "value": v} for k, v in values.items()]}]})
    assert data == fixed.pack(*sec_nanosec(t))
    got = decode_fsm_status(data)
    assert (got.state, got.reason, got.enabled, got.job) == (state, reason, enabled, job)


def test_a_status_whose_values_change_every_tick_compiles_one_writer(monkeypatch):
    """A job over a moving deck: the target and the reason's numbers change every tick.  The
    encoder compiles one writer for the run's structure, not one per tick, and keeps at most
    one per structure."""
    compiled = []
    writer = codecs.Writer
    monkeypatch.setattr(codecs, "Writer", lambda *a: compiled.append(a[0]) or writer(*a))
    codecs._diagnostics.clear()
    enabled = {k: True for k in FSM_CONTROLLERS}
    job = dict.fromkeys(JOB_VALUES, "")
    for k in range(300):
        t = 60.0 + 0.02 * k
        job.update(target_x=repr(12.3 + 0.001 * k), target_z=repr(1.5 + 0.3 * math.sin(t)), move=str(k // 100))
        reason = f"deck {0.3 * math.sin(t):+.3f} m from the landing height, waiting {k * 0.02:.2f} s"
        data = encode_fsm_status(t, "LANDING", reason, 59.0, enabled, job)
        assert decode_fsm_status(data).job == job and decode_fsm_status(data).reason == reason
        encode_fsm_status(t, "TRANSPORT", reason, 59.0, enabled)       # the structure without a job
    assert compiled == ["diagnostic_msgs/msg/DiagnosticArray"] * 2
    assert len(codecs._diagnostics) == 2


@given(times, st.sampled_from(T.FSM_STATES), st.text(st.characters(codec="utf-8"), max_size=20), doubles)
def test_strings_with_a_nul_end_there_as_in_rclpy(t, state, reason, since):
    """rclpy serializes a str as a C string: it ends at the first NUL (an exception text in
    an FSM reason could carry one).  The codecs do the same, so the bytes stay rclpy's."""
    reason = reason + "\x00tail"
    enabled = {k: True for k in FSM_CONTROLLERS}
    same(encode_fsm_status(t, state, reason, since, enabled), messages.fsm_status(t, state, reason, since, enabled))


@settings(max_examples=150, deadline=None)
@given(times, vec3, st.tuples(small, small, small), vec3, vec3, text, text)
@pytest.mark.slow      # 150 examples, a compiled shape each (~3-7 s)
def test_encoders_in_any_frame(t, p, rpy, v, w, frame, child):
    """Every frame is its own compiled shape: the bytes are still the builders'."""
    same(encode_odometry(t, p, rpy, v, w, frame_id=frame, child_frame_id=child),
         messages.odometry(t, p, rpy, v, w, frame_id=frame, child_frame_id=child))
    same(encode_point_stamped(t, p, frame_id=frame), messages.point_stamped(t, p, frame_id=frame))
    same(encode_vector3_stamped(t, v, frame_id=child), messages.vector3_stamped(t, v, frame_id=child))
    same(encode_wrench_stamped(t, v, w, frame_id=frame), messages.wrench_stamped(t, v, w, frame_id=frame))


@settings(max_examples=200, deadline=None)
@given(times, st.lists(text, max_size=4), st.data(), text)
def test_joint_state_and_reference_bytes_for_any_names(t, names, data, frame):
    n = len(names)
    field = lambda: data.draw(st.one_of(st.none(), st.just([]), st.lists(doubles, min_size=n, max_size=n)))  # noqa: E731
    arrays = [field(), field(), field()]
    same(encode_joint_state(t, names, *arrays, frame_id=frame), messages.joint_state(t, names, *arrays, frame_id=frame))
    q, qd, qdd = (data.draw(st.lists(doubles, min_size=n, max_size=n)) for _ in range(3))
    same(encode_joint_reference(t, q, qd, qdd, names), messages.joint_reference(t, q, qd, qdd, names))
    if n:
        with pytest.raises(ConversionError):
            encode_joint_state(t, names, position=[0.0] * (n + 1))


statuses = st.lists(st.tuples(st.sampled_from(list(DIAGNOSTIC_LEVELS)), text, text,
                              st.dictionaries(text, st.one_of(text, st.integers(), doubles), max_size=3)),
                    max_size=3)


@settings(max_examples=150, deadline=None)
@given(times, statuses)
def test_diagnostic_array_bytes_and_decoding(t, sts):
    msg = messages.diagnostic_array(t, sts)
    same(encode_diagnostic_array(t, sts), msg)
    for raw in (serialize_message(msg), messages.serialize(msg)):
        ns, got = decode_diagnostic_array(raw)
        assert ns == messages.time_to_ns(msg.header.stamp)
        assert got == tuple((DIAGNOSTIC_LEVELS[level], name, message, "", tuple((str(k), str(v)) for k, v in values.items()))
                            for level, name, message, values in sts)
    with pytest.raises(ConversionError):
        encode_diagnostic_array(t, [("LOUD", "x", "y", {})])


def _spoiled(data: bytes, rng) -> bytes:
    """``data`` cut short, with a few bytes changed, or with bytes added at its end."""
    b = bytearray(data)
    how = rng.random()
    if how < 0.3:
        return bytes(b[:rng.randrange(len(b))])
    if how < 0.7:
        for _ in range(rng.randint(1, 4)):
            b[rng.randrange(4, len(b))] = rng.randrange(256)
        return bytes(b)
    return bytes(b) + bytes(rng.randrange(256) for _ in range(rng.randint(1, 9)))


def test_diagnostic_arrays_decode_as_the_compiled_reader_reads_them():
    """DiagnosticArray decoding walks its strings (no read plan compiled per length of the
    status texts) and gives what the compiled Reader gives: job statuses whose texts have many
    lengths, and the same cut short, changed or extended (the Reader's CodecError where it
    raises one)."""
    import random
    reader = cdr.Reader("diagnostic_msgs/msg/DiagnosticArray", ("header.stamp", "status"))
    rng = random.Random(7)
    walked = 0
    for _ in range(150):
        job = {name: repr(rng.uniform(-50.0, 50.0)) if rng.random() < 0.7 else "" for name in JOB_VALUES}
        status = encode_fsm_status(rng.uniform(0.0, 1e4), rng.choice(["STANDBY", "WIRE_CONTROL", "ÆØÅ"]),
                                   "reason " * rng.randint(0, 5) + "é" * rng.randint(0, 3), rng.uniform(0.0, 900.0),
                                   {"transport": True}, job if rng.random() < 0.8 else None)
        for data in [status] + [_spoiled(status, rng) for _ in range(20)]:
            try:
                (sec, nanosec), want = reader.read(data)
            except CodecError:
                with pytest.raises(CodecError):
                    decode_diagnostic_array(data)
                continue
            assert decode_diagnostic_array(data) == (sec * 10**9 + nanosec, want)
            walked += codecs._walk_diagnostic_array(data) is not None
    assert walked > 150          # the statuses themselves and the extended ones were walked


@settings(max_examples=100, deadline=None)
@given(times, st.lists(st.tuples(st.sampled_from(["crane", "winch"]), text, st.booleans(), st.integers(0, 10**6),
                                 doubles), max_size=2))
def test_watchdog_bytes_through_the_one_protocol(t, entries):
    entries = [WatchdogEntry(*e) for e in entries]
    same(encode_diagnostic_array(t, watchdog_diagnostics(entries)), messages.command_watchdog(t, entries))


def test_replayed_plans_check_every_length_field():
    """Same type and total length, names 'ab','c' then 'a','bc': the second read must not
    reuse the first one's compiled plan."""
    a = serialize_message(messages.joint_state(0.0, ["ab", "c"], [1.0, 2.0]))
    b = serialize_message(messages.joint_state(0.0, ["a", "bc"], [1.0, 2.0]))
    assert len(a) == len(b)
    for _ in range(2):
        assert decode_joint_state(a).names == ("ab", "c")
        assert decode_joint_state(b).names == ("a", "bc")
        assert decode_joint_state(b, ["bc"]).position.tolist() == [2.0]


def test_two_shapes_of_one_length_are_compiled_once_each(monkeypatch):
    """One type on two topics with one length and different length fields (a joint's position
    only / velocity only): alternating reads replay both plans, they do not recompile each
    time (that thrash cost a job run 20 % of its time)."""
    from msgs_py import cdr
    compiles = []
    compile_ = cdr.Reader._compile
    monkeypatch.setattr(cdr.Reader, "_compile", lambda self, data: compiles.append(1) or compile_(self, data))
    reader = cdr.Reader("sensor_msgs/msg/JointState", ("name", "position", "velocity"))
    a = serialize_message(messages.joint_state(0.0, ["j"], [1.0]))
    b = serialize_message(messages.joint_state(0.0, ["j"], [], [2.0]))
    assert len(a) == len(b)
    for _ in range(10):
        assert reader.read(a)[1:] == ((1.0,), ())
        assert reader.read(b)[1:] == ((), (2.0,))
    assert len(compiles) == 2


def test_strings_that_are_not_utf8_raise_codec_error():
    raw = bytearray(messages.serialize(messages.point_stamped(1.0, [1, 2, 3], frame_id="wxyz")))
    at = raw.index(b"wxyz")
    raw[at] = 0xFF
    with pytest.raises(CodecError, match="UTF-8"):
        decode_point_stamped(bytes(raw))


def arrays_equal(a, b) -> None:
    assert type(a) is type(b)
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


@settings(max_examples=200, deadline=None)
@given(times, st.lists(text, max_size=4), st.data(), st.text(max_size=8))
@pytest.mark.slow      # 200 examples through rclpy (~4-11 s)
def test_joint_state_decoding_matches_the_converter(t, names, data, frame):
    n = len(names)
    field = lambda: data.draw(st.one_of(st.just([]), st.lists(doubles, min_size=n, max_size=n)))  # noqa: E731
    msg = messages.joint_state(t, names, field(), field(), field(), frame_id=frame)
    raw = serialize_message(msg)
    arrays_equal(decode_joint_state(raw), messages.joint_state_to_numpy(msg))
    want = data.draw(st.lists(st.sampled_from(names + ["slew"]), max_size=3))
    try:
        expected = messages.joint_state_to_numpy(msg, want)
    except ConversionError:
        with pytest.raises(ConversionError):
            decode_joint_state(raw, want)
    else:
        arrays_equal(decode_joint_state(raw, want), expected)


@settings(max_examples=200, deadline=None)
@given(times, vec3, st.tuples(small, small, small), vec3, vec3, text, text)
@pytest.mark.slow      # 200 examples through rclpy (~3-7 s)
def test_odometry_and_point_decoding_match_the_converters(t, p, rpy, v, w, frame, child):
    msg = messages.odometry(t, p, rpy, v, w, frame_id=frame, child_frame_id=child)
    arrays_equal(decode_odometry(serialize_message(msg)), messages.odometry_to_numpy(msg))
    pt = messages.point_stamped(t, p, frame_id=frame)
    arrays_equal(decode_point_stamped(serialize_message(pt)), messages.point_to_numpy(pt))
    assert decode_stamp_ns(serialize_message(pt)) == messages.time_to_ns(pt.header.stamp)
    back = deserialize_message(encode_odometry(t, p, rpy, v, w), message_class(T.SHIP_ODOM))
    arrays_equal(messages.odometry_to_numpy(back), messages.odometry_to_numpy(messages.odometry(t, p, rpy, v, w)))


def test_bad_data_raises_codec_error():
    good = serialize_message(messages.crane_joint_state(1.0, [1, 2, 3], [0, 0, 0]))
    for data in (b"", b"\x00\x01\x00\x00", good[:20], b"\x00\x00\x00\x00" + good[4:], good[:-8]):
        with pytest.raises(CodecError):
            decode_joint_state(data, T.CRANE_JOINTS)
    with pytest.raises(CodecError):
        decode_odometry(serialize_message(messages.odometry(0.0, [0] * 3, [0] * 3, [0] * 3, [0] * 3))[:100])
    short = cdr.Writer("sensor_msgs/msg/JointState", {"name": list(T.CRANE_JOINTS), "velocity": [1.0, 2.0]}).pack()
    with pytest.raises(CodecError, match="2 velocities"):
        decode_joint_state(short, T.CRANE_JOINTS)
    with pytest.raises(ValueError):
        encode_joint_rate_cmd(1.0, [1.0, 2.0])
    with pytest.raises(ValueError):
        encode_point_stamped(1.0, np.zeros(2))


def test_big_endian_cdr_is_read_too():
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    for spec, msg, decode in (
            (T.CRANE_JOINT_STATES, messages.crane_joint_state(2.04, [1.0, -2.0, 3.5], [0.1, 0.2, 0.3]),
             lambda d: decode_joint_state(d, T.CRANE_JOINTS)),
            (T.SPREADER_ODOM, messages.odometry(2.04, [1, 2, 3], [0.1, -0.2, 0.3], [4, 5, 6], [7, 8, 9],
                                          child_frame_id=T.SPREADER_FRAME), decode_odometry),
            (T.CRANE_TIP, messages.point_stamped(2.04, [1.5, -2.0, 3.25]), decode_point_stamped),
            (T.FSM_STATUS, messages.fsm_status(2.04, "WIRE_CONTROL", "sway timer", 30.0, {"wire_control": True}),
             decode_fsm_status)):
        le = messages.serialize(msg)
        be = store.serialize_cdr(store.deserialize_cdr(le, spec.type_name), spec.type_name, little_endian=False)
        assert be[:2] == b"\x00\x00" and be != le
        arrays_equal(decode(be), decode(le))
    with pytest.raises(CodecError):
        decode_stamp_ns(b"\x00\x02\x00\x00" + bytes(12))


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(times, st.lists(st.floats(-0.3, 0.3), min_size=6, max_size=6), st.floats(5.0, 30.0))
def test_marker_array_bytes_are_the_canonical_message(t, offsets, wire_length):
    """The simulator's scene at random states, and a line with no points."""
    from revolt_model import Simulation, load_params
    from loading_runs.scenario import load_scenario
    from revolt_sim_node.visualization import Lines, scene
    sc = load_scenario("integrated")
    sim = Simulation(load_params(sc.params_file), joints=np.asarray(sc.joints) + offsets[:3],
                     wire_length=wire_length, ship_pose=[0.0, 0.0, 0.0, *offsets[3:]])
    prims = scene(sim) + [Lines(9, "empty", (), 0.1, (1.0, 0.5, 0.25, 1.0))]
    same(encode_marker_array(t, prims), messages.marker_array(t, prims))
