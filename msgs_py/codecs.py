"""Raw CDR codecs of the per-tick messages: ``encode_*`` (arguments -> serialized bytes) and
``decode_*`` (serialized bytes -> the records of :mod:`msgs_py.records`).

rclpy turns a Python message object into CDR field by field (``convert_from_py``) and a
received one back into nested Python objects (one generated ``__init__`` per sub-message,
numpy arrays for covariances); for the small messages of a lockstep tick that costs more than
the transport itself (measured on the project's 2-core machine, EventsExecutor in one
process: Odometry to one subscriber ~49 µs one way as objects, ~10 µs as bytes; an FSM status
~48 µs vs ~2 µs).  The nodes therefore publish the bytes built here
(``Publisher.publish(bytes)``) and read their inputs from raw subscriptions with the decoders
below.  Topic types are unchanged: on the wire it is the same CDR any ROS 2 node reads.

Nothing here spells a byte offset or an alignment rule: every codec is a
:class:`msgs_py.cdr.Writer` or :class:`msgs_py.cdr.Reader` compiled from the installed
``.msg`` layouts (:func:`msgs_py.cdr.leaves`); this module only says which fields are fixed
(frames, joint names), which are variable, and how arguments map to them.

* Encoders write **canonical** CDR (little endian, zeroed padding, no trailing slack:
  exactly :func:`msgs_py.cdr.normalize` of rclpy's serialization of the message the
  :mod:`msgs_py.ros.messages` builder of the same name makes from the same arguments), so
  recorded bags are byte for byte what they were with message objects.  Each message shape
  (type, frames, names, filled fields, fixed strings) is compiled once and kept; a
  diagnostic's texts (messages, values) are variables of its shape, so a status whose values
  change every tick does not make a new one.
* Decoders read any CDR of the type (any string lengths, either byte order) and return the
  same records as the ``*_to_numpy`` parsers of :mod:`msgs_py.ros.messages` (both go
  through the constructors of :mod:`msgs_py.records`, so the checks, e.g. missing joint
  names, are the same); malformed data raises :class:`~msgs_py.errors.CodecError`.

No rclpy, no generated message classes: usable without a ROS graph.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Callable

import numpy as np

from msgs_py import records as R
from msgs_py.cdr import TEXT, VAR, Reader, Var, Writer
from msgs_py.errors import CodecError, ConversionError
from msgs_py.timing import NS_PER_S, sec_nanosec
from msgs_py.topics import (BALLAST_JOINT, CRANE_JOINTS, ROTATOR_JOINT, SHIP_FRAME, TWISTLOCK_JOINT,
                            TWISTLOCK_PHASES, TWISTLOCK_REQUESTS, WINCH_JOINT, WORLD_FRAME)
from revolt_model.rotations import quaternion_from_rpy

_MAX_SHAPES = 64


class _Shapes(dict):
    """Compiled writers by shape key (bounded: cleared when full)."""

    def get_or_make(self, key: Any, make: Callable[[], Callable]) -> Callable:
        pack = self.get(key)
        if pack is None:
            if len(self) >= _MAX_SHAPES:
                self.clear()
            pack = self[key] = make()
        return pack


def _three(v, what: str) -> tuple[float, float, float]:
    """A 3-vector as three floats; ValueError unless it has exactly three components."""
    if isinstance(v, np.ndarray):
        if v.shape != (3,):
            raise ConversionError(f"{what}: expected shape (3,), got {v.shape}")
        return tuple(v.astype(float).tolist())
    x, y, z = v
    return float(x), float(y), float(z)


def _values(v, n: int, what: str) -> list[float]:
    """``n`` floats (one per joint)."""
    arr = np.asarray(v, dtype=float)
    if arr.shape != (n,):
        raise ConversionError(f"{what}: expected shape ({n},), got {arr.shape}")
    return arr.tolist()


# --- encoders: clock, points, vectors, wrenches, odometry --------------------------------------

_clock = Writer("rosgraph_msgs/msg/Clock", {"clock": VAR}).packer


def encode_clock(t: float) -> bytes:
    """``rosgraph_msgs/Clock`` at ``t`` (s)."""
    return _clock(*sec_nanosec(t))


def _stamped(type_name: str, frame_id: str, body: str, **fixed: Any) -> Callable:
    return Writer(type_name, {"header.stamp": VAR, "header.frame_id": frame_id, body: VAR, **fixed}).packer


_points, _vectors, _wrenches, _odometries = _Shapes(), _Shapes(), _Shapes(), _Shapes()


def encode_point_stamped(t: float, xyz, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/PointStamped`` at ``xyz`` (m) stamped ``t`` (s) in ``frame_id``."""
    pack = _points.get(frame_id) or _points.get_or_make(
        frame_id, lambda: _stamped("geometry_msgs/msg/PointStamped", frame_id, "point"))
    return pack(*sec_nanosec(t), *_three(xyz, "point"))


def encode_vector3_stamped(t: float, xyz, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/Vector3Stamped`` of ``xyz`` stamped ``t`` (s) in ``frame_id``."""
    pack = _vectors.get(frame_id) or _vectors.get_or_make(
        frame_id, lambda: _stamped("geometry_msgs/msg/Vector3Stamped", frame_id, "vector"))
    return pack(*sec_nanosec(t), *_three(xyz, "vector"))


def encode_wrench_stamped(t: float, force, torque, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/WrenchStamped``: ``force`` (N), ``torque`` (N·m) in ``frame_id``."""
    pack = _wrenches.get(frame_id) or _wrenches.get_or_make(
        frame_id, lambda: _stamped("geometry_msgs/msg/WrenchStamped", frame_id, "wrench"))
    return pack(*sec_nanosec(t), *_three(force, "force"), *_three(torque, "torque"))


def encode_odometry(t: float, position, rpy, linear, angular, frame_id: str = WORLD_FRAME,
                    child_frame_id: str = SHIP_FRAME) -> bytes:
    """``nav_msgs/Odometry`` of ``child_frame_id`` in ``frame_id`` (zero covariances):
    position (m), orientation from roll/pitch/yaw (rad, zyx), body twist as given."""
    key = (frame_id, child_frame_id)
    pack = _odometries.get(key) or _odometries.get_or_make(key, lambda: Writer("nav_msgs/msg/Odometry", {
        "header.stamp": VAR, "header.frame_id": frame_id, "child_frame_id": child_frame_id,
        "pose.pose": VAR, "twist.twist": VAR}).packer)
    return pack(*sec_nanosec(t), *_three(position, "position"), *quaternion_from_rpy(*_three(rpy, "rpy")),
                *_three(linear, "linear velocity"), *_three(angular, "angular velocity"))


# --- encoders: joint states ----------------------------------------------------------------------

_JOINT_FIELDS = ("position", "velocity", "effort")
_joint_states = _Shapes()


def _joint_state_writer(names: tuple[str, ...], filled: tuple[str, ...], frame_id: str = "") -> Callable:
    key = (names, filled, frame_id)
    return _joint_states.get(key) or _joint_states.get_or_make(key, lambda: Writer("sensor_msgs/msg/JointState", {
        "header.stamp": VAR, "header.frame_id": frame_id, "name": list(names),
        **{f: Var(len(names)) for f in filled}}).packer)


def encode_joint_state(t: float, names: Iterable[str], position=None, velocity=None, effort=None,
                       frame_id: str = "") -> bytes:
    """``sensor_msgs/JointState`` with one entry per name; each array has one value per
    name or is empty/None (as :func:`msgs_py.ros.messages.joint_state`)."""
    names = tuple(str(n) for n in names)
    filled, values = [], []
    for field, v in zip(_JOINT_FIELDS, (position, velocity, effort)):
        arr = np.asarray([] if v is None else v, dtype=float).ravel()
        if arr.size not in (0, len(names)):
            raise ConversionError(f"{field}: expected {len(names)} values (one per joint) or none, got {arr.size}")
        if arr.size:
            filled.append(field)
            values += arr.tolist()
    return _joint_state_writer(names, tuple(filled), frame_id)(*sec_nanosec(t), *values)


_crane_joint_state = _joint_state_writer(CRANE_JOINTS, ("position", "velocity"))
_joint_rate_cmd = _joint_state_writer(CRANE_JOINTS, ("velocity",))
_winch_state = _joint_state_writer((WINCH_JOINT,), _JOINT_FIELDS)
_winch_velocity = _joint_state_writer((WINCH_JOINT,), ("velocity",))
_winch_pair = _joint_state_writer((WINCH_JOINT,), ("position", "velocity"))


def encode_crane_joint_state(t: float, q, qd) -> bytes:
    """``/crane/joint_states``: q (rad) and q̇ (rad/s) of slew, luff, knuckle."""
    return _crane_joint_state(*sec_nanosec(t), *_three(q, "q"), *_three(qd, "qd"))


_joint_rate_rotator_cmd = _joint_state_writer(CRANE_JOINTS + (ROTATOR_JOINT,), ("velocity", "effort"))


def encode_joint_rate_cmd(t: float, qd_cmd, rotator_torque: float | None = None) -> bytes:
    """``/crane/joint_rate_cmd``: commanded joint rates (rad/s) of slew, luff, knuckle.

    ``rotator_torque`` (N m, only in a run with the spreader rotator): a fourth name
    ``spreader_rotator`` whose effort is the torque command; its velocity entry and the crane
    joints' efforts are 0 and mean nothing.  None: the three-joint message, byte for byte."""
    if rotator_torque is None:
        return _joint_rate_cmd(*sec_nanosec(t), *_three(qd_cmd, "qd_cmd"))
    torque = float(rotator_torque)
    return _joint_rate_rotator_cmd(*sec_nanosec(t), *_three(qd_cmd, "qd_cmd"), 0.0, 0.0, 0.0, 0.0, torque)


def decode_rotator_torque(data: bytes) -> float | None:
    """The rotator's torque command (N m) of a ``/crane/joint_rate_cmd``, or None if the
    message has no ``spreader_rotator`` (a run without the rotator) or no effort for it
    (CodecError if the message is no JointState)."""
    js = decode_joint_state(data)
    if ROTATOR_JOINT not in js.names:
        return None
    i = js.names.index(ROTATOR_JOINT)
    return float(js.effort[i]) if js.effort.size > i else None


def encode_winch_state(t: float, length: float, payout: float, tension: float) -> bytes:
    """``/winch/state``: unstretched length (m), payout rate (m/s), wire tension (N)."""
    return _winch_state(*sec_nanosec(t), float(length), float(payout), float(tension))


def encode_winch_speed_cmd(t: float, rate: float) -> bytes:
    """``/winch/speed_cmd``: commanded payout rate (m/s)."""
    return _winch_velocity(*sec_nanosec(t), float(rate))


_ballast_state = _joint_state_writer((BALLAST_JOINT,), _JOINT_FIELDS)
_ballast_flow = _joint_state_writer((BALLAST_JOINT,), ("velocity",))


def encode_ballast_state(t: float, transfer: float, flow: float, moment: float) -> bytes:
    """``/ballast/state``: water moved to port (kg), pump flow (kg/s, + to port), heeling moment (N m)."""
    return _ballast_state(*sec_nanosec(t), float(transfer), float(flow), float(moment))


def encode_ballast_pump_cmd(t: float, flow: float) -> bytes:
    """``/ballast/pump_cmd``: commanded pump flow (kg/s, + to port)."""
    return _ballast_flow(*sec_nanosec(t), float(flow))


_twistlock_state = _joint_state_writer((TWISTLOCK_JOINT,), ("position", "velocity"))
_twistlock_cmd = _joint_state_writer((TWISTLOCK_JOINT,), ("position",))


def encode_twistlock_state(t: float, phase: str, container_index: int) -> bytes:
    """``/spreader/twistlocks``: the interlock's phase (its code) and the engaged container's index (-1 none)."""
    return _twistlock_state(*sec_nanosec(t), float(TWISTLOCK_PHASES.index(phase)), float(container_index))


def decode_twistlock_state(data: bytes) -> tuple[str, int]:
    """``/spreader/twistlocks`` bytes -> (phase, container index); ConversionError on a bad code."""
    js = decode_joint_state(data, (TWISTLOCK_JOINT,))
    code = float(js.position[0]) if len(js.position) else math.nan
    if not (code in (0.0, 1.0, 2.0, 3.0)):
        raise ConversionError(f"/spreader/twistlocks: phase code {code!r} is not one of 0, 1, 2, 3")
    return TWISTLOCK_PHASES[int(code)], int(js.velocity[0]) if len(js.velocity) else -1


def encode_twistlock_cmd(t: float, request: str | None) -> bytes:
    """``/spreader/twistlock_cmd``: 1 lock, -1 unlock, 0 none."""
    return _twistlock_cmd(*sec_nanosec(t), TWISTLOCK_REQUESTS[request])


def decode_twistlock_cmd(data: bytes) -> str | None:
    """``/spreader/twistlock_cmd`` bytes -> 'lock' | 'unlock' | None (ConversionError on another value)."""
    js = decode_joint_state(data, (TWISTLOCK_JOINT,))
    v = float(js.position[0]) if len(js.position) else 0.0
    for request, code in TWISTLOCK_REQUESTS.items():
        if v == code:
            return request
    raise ConversionError(f"/spreader/twistlock_cmd (JointState of {TWISTLOCK_JOINT!r}): position {v!r} is not "
                          f"1 (lock), -1 (unlock) or 0")


def encode_winch_length_ref(t: float, length: float, rate: float) -> bytes:
    """``/winch/length_ref``: desired unstretched length δ_d (m) and its rate (m/s)."""
    return _winch_pair(*sec_nanosec(t), float(length), float(rate))


def encode_winch_length_error(t: float, error: float, rate_error: float) -> bytes:
    """``/winch/length_error``: e_wire = δ_d - δ_m (m) and its rate (m/s)."""
    return _winch_pair(*sec_nanosec(t), float(error), float(rate_error))


# --- encoders: trajectories, markers, diagnostics -------------------------------------------------

_references = _Shapes()


def encode_joint_reference(t: float, q, qd, qdd, names: Sequence[str] = CRANE_JOINTS) -> bytes:
    """``trajectory_msgs/JointTrajectory`` with one point q_r, q̇_r, q̈_r (effort empty,
    time_from_start 0), as :func:`msgs_py.ros.messages.joint_reference`."""
    names = tuple(str(n) for n in names)
    n = len(names)
    pack = _references.get(names) or _references.get_or_make(names, lambda: Writer(
        "trajectory_msgs/msg/JointTrajectory", {
            "header.stamp": VAR, "header.frame_id": "", "joint_names": list(names),
            "points": [{"positions": Var(n), "velocities": Var(n), "accelerations": Var(n)}]}).packer)
    return pack(*sec_nanosec(t), *_values(q, n, "q"), *_values(qd, n, "qd"), *_values(qdd, n, "qdd"))


_goals = _Shapes()


def encode_p2p_goal(t: float, q_i, qd_i, qdd_i, q_f, qd_f, qdd_f, t_f: float,
                    names: Sequence[str] = CRANE_JOINTS) -> bytes:
    """``/crane_control/p2p_goal``: ``JointTrajectory`` with the initial constraints at time 0
    and the final ones at ``t_f`` (s), as :func:`msgs_py.ros.messages.p2p_goal`."""
    names = tuple(str(n) for n in names)
    n = len(names)
    point = {"positions": Var(n), "velocities": Var(n), "accelerations": Var(n)}
    pack = _goals.get(names) or _goals.get_or_make(names, lambda: Writer(
        "trajectory_msgs/msg/JointTrajectory", {
            "header.stamp": VAR, "header.frame_id": "", "joint_names": list(names),
            "points": [dict(point), dict(point, time_from_start=VAR)]}).packer)
    return pack(*sec_nanosec(t), *_values(q_i, n, "q_i"), *_values(qd_i, n, "qd_i"), *_values(qdd_i, n, "qdd_i"),
                *_values(q_f, n, "q_f"), *_values(qd_f, n, "qd_f"), *_values(qdd_f, n, "qdd_f"),
                *sec_nanosec(t_f))


_MARKER_ADD, _MARKER_CUBE, _MARKER_LINE_STRIP, _MARKER_TRIANGLE_LIST = 0, 1, 4, 11   # visualization_msgs/Marker
_markers = _Shapes()


def _marker_writer(frame_id: str, shape: tuple) -> Callable:
    def spec(ns: str, id_: int, kind: int, points: int) -> dict:
        s = {"header.stamp": VAR, "header.frame_id": frame_id, "ns": ns, "id": id_,
             "type": kind, "action": _MARKER_ADD,
             "pose": VAR, "scale": VAR, "color": VAR}
        if points:
            s["points"] = [VAR] * points
        return s
    return Writer("visualization_msgs/msg/MarkerArray", {"markers": [spec(*m) for m in shape]}).packer


def encode_marker_array(t: float, primitives, frame_id: str = WORLD_FRAME) -> bytes:
    """``visualization_msgs/MarkerArray`` of the scene primitives of
    :mod:`revolt_sim_node.visualization` (``Box``: CUBE, ``Lines``: LINE_STRIP, ``Triangles``:
    TRIANGLE_LIST with scale 1), as :func:`msgs_py.ros.messages.marker_array` builds it (every
    other Marker field at its default)."""
    sec, nanosec = sec_nanosec(t)
    shape, values = [], []
    for prim in primitives:
        box = hasattr(prim, "size")
        triangles = not box and not hasattr(prim, "width")
        points = () if box else prim.points
        kind = _MARKER_CUBE if box else _MARKER_TRIANGLE_LIST if triangles else _MARKER_LINE_STRIP
        shape.append((str(prim.ns), int(prim.id), kind, len(points)))
        values += (sec, nanosec)
        if box:
            values += [float(v) for v in prim.centre] + [float(v) for v in prim.quaternion] \
                + [float(v) for v in prim.size]
        elif triangles:
            values += (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0)
        else:
            values += (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, float(prim.width), 0.0, 0.0)
        values += [float(c) for c in prim.colour[:4]]
        if isinstance(points, np.ndarray):          # (n, 3): the sea surface's corners
            values += points.astype(float).ravel().tolist()
        else:
            for p in points:
                values += (float(p[0]), float(p[1]), float(p[2]))
    key = (frame_id, tuple(shape))
    return _markers.get_or_make(key, lambda: _marker_writer(frame_id, key[1]))(*values)


_diagnostics = _Shapes()


def _diagnostic_writer(shape: tuple[tuple[str, tuple[str, ...]], ...]) -> Callable:
    """The writer of a DiagnosticArray with one status per entry of ``shape`` (that status'
    name and value keys); the stamp, and each status' level, message and values, variable."""
    return Writer("diagnostic_msgs/msg/DiagnosticArray", {
        "header.stamp": VAR, "header.frame_id": "",
        "status": [{"level": VAR, "name": name, "message": TEXT, "values": [{"key": k, "value": TEXT} for k in keys]}
                   for name, keys in shape]}).packer


def encode_diagnostic_array(t: float, statuses: Iterable[R.StatusOut]) -> bytes:
    """``diagnostic_msgs/DiagnosticArray`` from ``(level, name, message, values)`` tuples
    (level one of :data:`msgs_py.records.DIAGNOSTIC_LEVELS`), as
    :func:`msgs_py.ros.messages.diagnostic_array` builds it.  One writer per structure (the
    statuses' names and value keys): levels, messages and values are its variables, so a
    status whose text changes every tick (a target, a reason with numbers) reuses it."""
    shape, variables = [], list(sec_nanosec(t))
    for level, name, message, values in statuses:
        if level not in R.DIAGNOSTIC_LEVELS:
            raise ConversionError(f"diagnostic level {level!r} not in {list(R.DIAGNOSTIC_LEVELS)}")
        shape.append((name, tuple(str(k) for k in values)))
        variables += (R.DIAGNOSTIC_LEVELS[level], message)
        variables += [str(v) for v in values.values()]
    key = tuple(shape)
    pack = _diagnostics.get(key) or _diagnostics.get_or_make(key, lambda: _diagnostic_writer(key))
    return pack(*variables)


def encode_fsm_status(t: float, state: str, reason: str, since: float, enabled: Mapping[str, bool],
                      job: Mapping[str, str] | None = None) -> bytes:
    """``/fsm/status`` (:func:`msgs_py.records.fsm_status_diagnostics`) stamped ``t``;
    ``job``: the loading job's values (a job run).  Two structures (with and without a job),
    so two writers, whatever the state, the reason or the job's targets change to."""
    return encode_diagnostic_array(t, R.fsm_status_diagnostics(state, reason, since, enabled, job))


def encode_command_watchdog(t: float, entries: Iterable[R.WatchdogEntry]) -> bytes:
    """``/revolt_sim/watchdog`` (:func:`msgs_py.records.watchdog_diagnostics`) stamped ``t``."""
    return encode_diagnostic_array(t, R.watchdog_diagnostics(entries))


_strings = _Shapes()
_empty = Writer("std_msgs/msg/Empty", {}).packer
_time = Writer("builtin_interfaces/msg/Time", {"sec": VAR, "nanosec": VAR}).packer


def encode_string(text: str) -> bytes:
    """``std_msgs/String`` (e.g. ``/fsm/state``; a string is part of a writer's shape, so one
    writer is kept per distinct text)."""
    text = str(text)
    return _strings.get_or_make(text, lambda: Writer("std_msgs/msg/String", {"data": text}).packer)()


def encode_empty() -> bytes:
    """``std_msgs/Empty`` (the start gate ``/revolt_sim/start``)."""
    return _empty()


def encode_time(t: float) -> bytes:
    """``builtin_interfaces/Time`` at ``t`` (s) (``/revolt_sim/stop``)."""
    return _time(*sec_nanosec(t))


# --- decoders ----------------------------------------------------------------------------------

_stamp = Reader("std_msgs/msg/Header", ("stamp",)).read
_time_read = Reader("builtin_interfaces/msg/Time", ("sec", "nanosec")).read


def decode_time_ns(data: bytes) -> int:
    """A ``builtin_interfaces/Time`` message (``/revolt_sim/stop``) in integer nanoseconds."""
    sec, nanosec = _time_read(data)
    return int(sec) * NS_PER_S + int(nanosec)


def decode_stamp_ns(data: bytes) -> int:
    """Stamp (ns) of a message whose first field is a Header (or a Time)."""
    (sec, nanosec), = _stamp(data)
    return sec * NS_PER_S + nanosec


_point = Reader("geometry_msgs/msg/PointStamped", ("header.stamp", "header.frame_id", "point")).read


def decode_point_stamped(data: bytes) -> R.Stamped:
    """``PointStamped`` (or ``Vector3Stamped``: same layout) bytes -> :class:`~msgs_py.records.Stamped`."""
    (sec, nanosec), frame, xyz = _point(data)
    return R.Stamped((sec * NS_PER_S + nanosec) / NS_PER_S, np.array(xyz), frame)


_odometry = Reader("nav_msgs/msg/Odometry", ("header.stamp", "header.frame_id", "child_frame_id",
                                             "pose.pose.position", "pose.pose.orientation",
                                             "twist.twist.linear", "twist.twist.angular")).read


def decode_odometry(data: bytes) -> R.OdometryArrays:
    """``Odometry`` bytes -> :class:`~msgs_py.records.OdometryArrays`."""
    (sec, nanosec), frame, child, position, quaternion, linear, angular = _odometry(data)
    return R.odometry_arrays((sec * NS_PER_S + nanosec) / NS_PER_S, position, quaternion, linear, angular,
                             frame, child)


_joint_state = Reader("sensor_msgs/msg/JointState", ("header.stamp", "name", "position", "velocity", "effort")).read


def decode_joint_state(data: bytes, names: Sequence[str] | None = None) -> R.JointStateArrays:
    """``JointState`` bytes -> :class:`~msgs_py.records.JointStateArrays`, reordered to
    ``names`` if given (ConversionError if one is missing)."""
    (sec, nanosec), have, position, velocity, effort = _joint_state(data)
    try:
        return R.joint_state_arrays((sec * NS_PER_S + nanosec) / NS_PER_S, list(have), position, velocity, effort,
                                    names)
    except IndexError:          # fewer values than names
        raise CodecError(f"JointState: names {list(have)} but {len(position)} positions, {len(velocity)} "
                         f"velocities, {len(effort)} efforts") from None


# The nodes' joint-state inputs, one function each: several nodes subscribe to one topic with the
# same decoder, which the headless loop then decodes once per tick (loading_runs.closed_loop).

def decode_crane_joints(data: bytes) -> R.JointStateArrays:
    """``/crane/joint_states`` bytes -> :class:`~msgs_py.records.JointStateArrays` in ``CRANE_JOINTS`` order."""
    return decode_joint_state(data, CRANE_JOINTS)


def decode_winch_joint(data: bytes) -> R.JointStateArrays:
    """``/winch/state`` bytes -> :class:`~msgs_py.records.JointStateArrays` of the winch joint."""
    return decode_joint_state(data, (WINCH_JOINT,))


def decode_ballast_joint(data: bytes) -> R.JointStateArrays:
    """``/ballast/state`` bytes -> :class:`~msgs_py.records.JointStateArrays` of the ballast joint."""
    return decode_joint_state(data, (BALLAST_JOINT,))


def decode_point_xyz(data: bytes) -> np.ndarray:
    """``PointStamped`` bytes -> its point (3,) (m)."""
    return decode_point_stamped(data).xyz


_diagnostic_array_reader = Reader("diagnostic_msgs/msg/DiagnosticArray", ("header.stamp", "status")).read
_LE_STAMP = struct.Struct("<iI").unpack_from
_LE_U32 = struct.Struct("<I").unpack_from


class _Misfit(Exception):
    """The data does not fit the walk (the Reader then says why)."""


def _text(data: bytes, off: int, end: int) -> tuple[str, int]:
    off += -(off - 4) & 3                   # a length is 4-aligned (from the body's start)
    if off + 4 > end:
        raise _Misfit
    n = _LE_U32(data, off)[0]
    off += 4
    if n == 0 or off + n > end:             # n counts the terminating NUL
        raise _Misfit
    return data[off:off + n - 1].decode(), off + n


def _count(data: bytes, off: int, end: int) -> tuple[int, int]:
    off += -(off - 4) & 3
    if off + 4 > end:
        raise _Misfit
    n = _LE_U32(data, off)[0]
    if n > end:                             # every element takes at least one byte
        raise _Misfit
    return n, off + 4


def _walk_diagnostic_array(data: bytes):
    """What the Reader reads of a little-endian ``DiagnosticArray``, walked string by string;
    None where the data does not fit.  Its texts change length with the numbers in them (the
    job's ``/fsm/status`` over a moving deck: nearly every tick a new length), and the Reader
    compiles a read plan per shape of lengths, ~1 ms each."""
    end = len(data)
    if end < 12 or data[:2] != b"\x00\x01":
        return None
    try:
        stamp = _LE_STAMP(data, 4)
        _, off = _text(data, 12, end)       # frame_id
        n, off = _count(data, off, end)
        statuses = []
        for _ in range(n):
            if off + 1 > end:
                raise _Misfit
            level = data[off]
            name, off = _text(data, off + 1, end)
            message, off = _text(data, off, end)
            hardware_id, off = _text(data, off, end)
            m, off = _count(data, off, end)
            values = []
            for _ in range(m):
                key, off = _text(data, off, end)
                value, off = _text(data, off, end)
                values.append((key, value))
            statuses.append((level, name, message, hardware_id, tuple(values)))
        return stamp, tuple(statuses)
    except (_Misfit, UnicodeDecodeError):
        return None


def _diagnostic_array(data) -> tuple:
    """((sec, nanosec), statuses) of ``DiagnosticArray`` bytes (as :class:`~msgs_py.cdr.Reader`
    reads them; its errors for data that does not fit)."""
    if type(data) is not bytes:
        data = bytes(data)
    out = _walk_diagnostic_array(data)
    return out if out is not None else _diagnostic_array_reader(data)


def decode_diagnostic_array(data: bytes) -> tuple[int, tuple]:
    """``DiagnosticArray`` bytes -> (stamp ns, ((level, name, message, hardware_id,
    ((key, value), ...)), ...))."""
    (sec, nanosec), statuses = _diagnostic_array(data)
    return sec * NS_PER_S + nanosec, statuses


def decode_fsm_status(data: bytes) -> R.FsmStatus:
    """``/fsm/status`` bytes -> :class:`~msgs_py.records.FsmStatus` (ConversionError if it is
    not an FSM status)."""
    (sec, nanosec), statuses = _diagnostic_array(data)
    return R.fsm_status_record((sec * NS_PER_S + nanosec) / NS_PER_S,
                               [(name, message, values) for _, name, message, _, values in statuses])


# --- containers (DESIGN §10): /containers/poses ---------------------------------------------------

_pose_arrays = _Shapes()


def encode_pose_array(t: float, positions, quaternions, frame_id: str = WORLD_FRAME) -> bytes:
    """``geometry_msgs/PoseArray`` stamped ``t`` (s) in ``frame_id``: one pose per row of
    ``positions`` (n, 3) m and ``quaternions`` (n, 4) [x, y, z, w]."""
    pos = np.asarray(positions, dtype=float).reshape(-1, 3) if np.size(positions) else np.zeros((0, 3))
    quat = np.asarray(quaternions, dtype=float).reshape(-1, 4) if np.size(quaternions) else np.zeros((0, 4))
    if len(pos) != len(quat):
        raise ConversionError(f"PoseArray: {len(pos)} positions but {len(quat)} orientations")
    key = (frame_id, len(pos))
    pack = _pose_arrays.get(key) or _pose_arrays.get_or_make(key, lambda: Writer("geometry_msgs/msg/PoseArray", {
        "header.stamp": VAR, "header.frame_id": frame_id, "poses": [VAR] * key[1]}).packer)
    return pack(*sec_nanosec(t), *np.hstack([pos, quat]).ravel().tolist())


_pose_array = Reader("geometry_msgs/msg/PoseArray", ("header.stamp", "header.frame_id", "poses")).read


def decode_pose_array(data: bytes) -> R.PoseArrays:
    """``PoseArray`` bytes -> :class:`~msgs_py.records.PoseArrays`."""
    (sec, nanosec), frame, poses = _pose_array(data)
    a = np.array(poses, dtype=float).reshape(-1, 7)
    return R.PoseArrays((sec * NS_PER_S + nanosec) / NS_PER_S, a[:, 0:3], a[:, 3:7], frame)
