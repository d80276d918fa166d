"""Fuzzing the bytes on every subscribed topic: what a node's tick decodes (the ``INPUTS`` tables
of the controller ticks, the simulator's command decoders) from a malformed CDR message — cut
short, a byte changed, a length field made huge, junk inserted or appended — is a value or a
:class:`~msgs_py.errors.MsgsError` naming the message type (the node reports it and the
watchdog does the rest), never another exception; and NaN or huge numbers in well-formed
commands reach the simulator's tick as a reported command issue with the actuator held or
clamped, never an exception.

tests/test_msgs_codecs.py checks the decoders on fixed bad data and round trips of good data;
this fuzzes the bad data.  The budget is fixed (``max_examples``, ``deadline``) and the examples
hypothesis found are kept in ``tests/data/hypothesis`` (tests/helpers/fuzz.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import serialize_message

from ballast_node.tick import JOB_INPUTS as BALLAST_INPUTS
from crane_control_node.tick import INPUTS as CRANE_INPUTS
from fsm_node.tick import INPUTS as FSM_INPUTS
from msgs_py import topics as T
from msgs_py.codecs import (decode_joint_state, decode_rotator_torque, decode_stamp_ns, decode_time_ns,
                            decode_twistlock_cmd, encode_joint_rate_cmd, encode_time, encode_twistlock_cmd, encode_winch_speed_cmd)
from msgs_py.errors import MsgsError
from msgs_py.ros import messages
from winch_node.tick import INPUTS as WINCH_INPUTS

from helpers.fuzz import FUZZ_DATABASE, fuzz_seed

#: 600 malformations over the ~20 decoders: the file in ~10 s on this 2-core box (most of it
#: hypothesis' own generation); 1 s an example is far beyond the ~1 ms one takes
FUZZ = settings(max_examples=600, deadline=1000, database=FUZZ_DATABASE)

#: any float a foreign publisher could send
floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
vec3 = st.lists(floats, min_size=3, max_size=3)
t_s = st.floats(0.0, 1e6)


def _joint_state(names):
    return st.builds(lambda t, p, v, e: serialize_message(messages.joint_state(t, names, p, v, e)), t_s,
                     st.lists(floats, min_size=len(names), max_size=len(names)),
                     st.lists(floats, min_size=len(names), max_size=len(names)),
                     st.lists(floats, min_size=len(names), max_size=len(names)))


quat = st.lists(floats, min_size=4, max_size=4)


def _odometry(t, p, q, v, w) -> bytes:
    """An Odometry with any numbers, the quaternion too (a foreign publisher's need not be a rotation)."""
    msg = messages.odometry(t, p, [0.0, 0.0, 0.0], v, w)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = q
    return serialize_message(msg)


#: well-formed bytes of each topic a tick subscribes to (their numbers anything)
GOOD = {
    T.CRANE_JOINT_STATES.name: _joint_state(T.CRANE_JOINTS),
    T.WINCH_STATE.name: _joint_state((T.WINCH_JOINT,)),
    T.BALLAST_STATE.name: _joint_state((T.BALLAST_JOINT,)),
    T.SHIP_ODOM.name: st.builds(_odometry, t_s, vec3, quat, vec3, vec3),
    T.SPREADER_ODOM.name: st.builds(_odometry, t_s, vec3, quat, vec3, vec3),
    T.CRANE_TIP.name: st.builds(lambda t, p: serialize_message(messages.point_stamped(t, p)), t_s, vec3),
    T.FSM_STATUS.name: st.builds(lambda t, s, r, since, en: serialize_message(messages.fsm_status(t, s, r, since, en)),
                                 t_s, st.sampled_from(T.FSM_STATES), st.text(max_size=30), floats,
                                 st.dictionaries(st.sampled_from(["wire_control", "sway", "station_keeping"]),
                                                 st.booleans())),
    T.JOINT_RATE_CMD.name: st.builds(lambda t, q: encode_joint_rate_cmd(t, q), t_s, vec3),
    T.WINCH_SPEED_CMD.name: st.builds(encode_winch_speed_cmd, t_s, floats),
    T.TWISTLOCK_CMD.name: st.builds(encode_twistlock_cmd, t_s, st.sampled_from(["lock", "unlock", None])),
    T.SIM_STOP.name: st.builds(encode_time, t_s),
}

#: every decoder a node's tick applies to a subscribed topic: (node, input, topic, decoder)
DECODERS = [(node, name, spec.name, decode) for node, table in (("crane_control_node", CRANE_INPUTS),
                                                                  ("winch_node", WINCH_INPUTS),
                                                                  ("fsm_node", FSM_INPUTS),
                                                                  ("ballast_node", BALLAST_INPUTS))
            for name, (spec, decode) in table.items()] + [
    # revolt_sim_node's commands (revolt_sim_node/node.py: _on_*_cmd, the stop tick, every stamp)
    ("revolt_sim_node", "crane", T.JOINT_RATE_CMD.name, lambda d: decode_joint_state(d, T.CRANE_JOINTS)),
    ("revolt_sim_node", "rotator", T.JOINT_RATE_CMD.name, decode_rotator_torque),
    ("revolt_sim_node", "winch", T.WINCH_SPEED_CMD.name, lambda d: decode_joint_state(d, (T.WINCH_JOINT,))),
    ("revolt_sim_node", "twistlock", T.TWISTLOCK_CMD.name, decode_twistlock_cmd),
    ("revolt_sim_node", "stamp", T.JOINT_RATE_CMD.name, decode_stamp_ns),
    ("revolt_sim_node", "stop", T.SIM_STOP.name, decode_time_ns),
]


def _mutate(data: bytes, draw) -> bytes:
    """One malformation of ``data``: cut, a byte changed, a 4-byte length made huge, junk in or after."""
    kind = draw(st.sampled_from(["cut", "byte", "length", "insert", "append", "header"]))
    n = len(data)
    if kind == "cut":
        return data[:draw(st.integers(0, max(0, n - 1)))]
    if kind == "byte":
        i = draw(st.integers(0, n - 1))
        return data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1:]
    if kind == "length":      # CDR sequences and strings: a 4-byte count at an aligned offset
        i = 4 + 4 * draw(st.integers(0, max(0, (n - 8) // 4)))
        big = draw(st.sampled_from([0x7FFFFFFF, 0xFFFFFFFF, 0x10000, n, n + 1]))
        return data[:i] + big.to_bytes(4, "little") + data[i + 4:]
    if kind == "insert":
        i = draw(st.integers(0, n))
        return data[:i] + draw(st.binary(min_size=1, max_size=16)) + data[i:]
    if kind == "append":
        return data + draw(st.binary(min_size=1, max_size=64))
    return draw(st.binary(max_size=4)) + data[4:]        # the encapsulation header


def _names_the_message(exc: MsgsError, topic: str) -> bool:
    """The error says what could not be read: the message type, or (a JointState of other
    joints) the joint names it has and wants."""
    text = str(exc)
    short = T.TOPICS[topic].type_name.rsplit("/", 1)[-1]
    return short in text or T.TOPICS[topic].type_name in text or "std_msgs/msg/Header" in text \
        or "builtin_interfaces/msg/Time" in text or "FSM status" in text \
        or ("joint state" in text and "names" in text)


@fuzz_seed
@FUZZ
@given(data=st.data())
def test_a_malformed_message_is_a_value_or_an_error_naming_its_type(data):
    node, name, topic, decode = data.draw(st.sampled_from(DECODERS))
    good = data.draw(GOOD[topic])
    bad = _mutate(good, data.draw)
    try:
        decode(bad)
    except MsgsError as exc:
        assert _names_the_message(exc, topic), f"{node}'s {name} input ({topic}): {exc}"


@fuzz_seed
@settings(FUZZ, max_examples=200)
@given(data=st.data())
def test_any_numbers_in_a_well_formed_message_decode(data):
    """NaN, inf, 1e308 (and a zero quaternion) are numbers on the wire: decoded as they are (the
    tick decides what they mean: the FSM holds on a non-finite measurement), never an error."""
    node, name, topic, decode = data.draw(st.sampled_from(DECODERS))
    decode(data.draw(GOOD[topic]))


@pytest.fixture(scope="module")
def sim_tick():
    from loading_runs.scenario import load_scenario
    from revolt_model import Simulation, load_params
    from revolt_sim_node.sim_tick import SimTick
    return SimTick(Simulation(load_params()), load_scenario("integrated"))


@fuzz_seed
@settings(FUZZ, max_examples=200)
@given(rates=vec3, speed=floats)
def test_nan_or_huge_commands_reach_the_plant_as_a_reported_issue_never_an_exception(sim_tick, rates, speed):
    """A command's bytes as the simulator decodes them (revolt_sim_node/node.py), stepped by its
    tick: a non-finite value is held at zero, one beyond the actuator's limit clamped, each
    reported (the WARN on /diagnostics names the command), and the state stays finite."""
    crane = decode_joint_state(encode_joint_rate_cmd(sim_tick.sim.time, rates), T.CRANE_JOINTS).velocity
    winch = float(decode_joint_state(encode_winch_speed_cmd(sim_tick.sim.time, speed), (T.WINCH_JOINT,)).velocity[0])
    before = dict(sim_tick.issue_counts)
    sim_tick._issue_kinds = set()          # every issue of this tick is reported as starting
    warned = sim_tick.step(crane, winch)
    counted = {k: n - before.get(k, 0) for k, n in sim_tick.issue_counts.items() if n != before.get(k, 0)}
    bad = not all(math.isfinite(v) for v in [*rates, speed])
    limits = sim_tick.sim.params.actuators
    beyond = any(math.isfinite(v) and abs(v) > m for v, m in zip(rates, limits.joint_rate_max)) or \
        (math.isfinite(speed) and abs(speed) > limits.winch_speed_max)
    if bad or beyond:
        assert counted and warned, (rates, speed, counted)
        assert all(w.startswith("command ") for w in warned)
    if bad:
        assert "invalid" in counted, counted
    assert np.all(np.isfinite(sim_tick.sim.state))


@fuzz_seed
@settings(FUZZ, max_examples=300)
@given(data=st.data())
def test_a_controller_node_ignores_a_malformed_message_and_says_so_never_dies_of_it(data):
    """The controller nodes' input callback (msgs_py.ros.lockstep_node.input_callback, what
    crane_control_node, winch_node, fsm_node and ballast_node subscribe with): a message their
    tick's decoder cannot read is reported with its topic and put nowhere; the tick waits as for
    a lost message.  Without it one foreign message on the domain ended the node's process."""
    from msgs_py.ros.lockstep_node import input_callback
    node, name, topic, decode = data.draw(st.sampled_from(DECODERS[:-6]))      # the controllers' inputs
    bad = _mutate(data.draw(GOOD[topic]), data.draw)
    put, said = [], []
    input_callback(topic, name, decode, lambda *a: put.append(a), lambda *a: said.append(a))(bad)
    assert len(put) + len(said) == 1
    if said:
        t, n, exc = said[0]
        assert (t, n) == (topic, name) and isinstance(exc, MsgsError) and _names_the_message(exc, topic)
    else:
        assert put[0][0] == name and put[0][1] == decode_stamp_ns(bad)
