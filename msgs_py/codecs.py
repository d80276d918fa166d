"""Serialized (CDR) bytes of the per-tick messages, written and read directly with ``struct``.

rclpy turns a Python message object into CDR field by field (``convert_from_py``) and a
received one back into nested Python objects (one generated ``__init__`` per sub-message,
numpy arrays for covariances); for the small messages of a lockstep tick that costs more than
the transport itself (measured on the project's 2-core machine, EventsExecutor in one
process: Odometry to one subscriber ~49 µs one way as objects, ~10 µs as bytes; an FSM status
~48 µs vs ~2 µs).  The nodes therefore publish the bytes built here
(``Publisher.publish(bytes)``) and read their inputs from raw subscriptions with the decoders
below.  Topic types are unchanged: on the wire it is the same CDR any ROS 2 node reads.

* Encoders write **canonical** CDR (little endian, zeroed padding, no trailing slack:
  exactly :func:`msgs_py.cdr.normalize` of rclpy's serialization of the message the
  :mod:`msgs_py.convert` builder makes from the same arguments), so recorded bags are byte
  for byte what they were with message objects.  The message types with fixed strings
  (frames, joint names) use a template filled in place with ``struct.pack_into``.
* Decoders read any CDR of the type (any string lengths) and return the same
  records as the ``*_to_numpy`` functions of :mod:`msgs_py.convert` (shared code, so the
  checks, e.g. missing joint names, are the same); big-endian CDR is read too, malformed
  data raises :class:`CodecError`.

Pure Python (no rclpy, no generated message classes), so it is usable without a ROS graph.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Mapping, Sequence
import numpy as np

from msgs_py import records as R
from msgs_py.errors import CodecError
from msgs_py.timing import NS_PER_S, sec_nanosec
from msgs_py.topics import CRANE_JOINTS, SHIP_FRAME, WINCH_JOINT, WORLD_FRAME
from revolt_sim_node.model.rotations import quaternion_from_euler
_HEADER = b"\x00\x01\x00\x00"           # CDR little endian, options 0
_STAMP = struct.Struct("<iI")
_U32 = struct.Struct("<I")
_D3 = struct.Struct("<3d")
_D4 = struct.Struct("<4d")
_D6 = struct.Struct("<6d")
_D7 = struct.Struct("<7d")


_stamp = sec_nanosec


# --- writing ---------------------------------------------------------------------------------


class _Writer:
    """Append-only CDR body with alignment relative to the body start (after the header)."""

    __slots__ = ("buf",)

    def __init__(self) -> None:
        self.buf = bytearray(_HEADER)

    @property
    def off(self) -> int:
        return len(self.buf)

    def align(self, n: int) -> None:
        pad = (-(len(self.buf) - 4)) % n
        if pad:
            self.buf += bytes(pad)

    def u32(self, v: int) -> None:
        self.align(4)
        self.buf += _U32.pack(v)

    def stamp(self, sec: int, nanosec: int) -> int:
        self.align(4)
        at = len(self.buf)
        self.buf += _STAMP.pack(sec, nanosec)
        return at

    def string(self, s: str) -> None:
        data = s.split("\x00", 1)[0].encode()     # rclpy (a C string) ends it at the first NUL
        self.u32(len(data) + 1)
        self.buf += data
        self.buf += b"\x00"

    def strings(self, items: Sequence[str]) -> None:
        self.u32(len(items))
        for s in items:
            self.string(s)

    def f64(self, values: Sequence[float]) -> int:
        """Fixed float64 block (a sub-message of doubles or a fixed array)."""
        self.align(8)
        at = len(self.buf)
        self.buf += struct.pack(f"<{len(values)}d", *values)
        return at

    def seq_f64(self, values: Sequence[float]) -> int:
        """float64[] (aligned to 8 only when non-empty); returns the data offset."""
        self.u32(len(values))
        if not values:
            return len(self.buf)
        return self.f64(values)

    def u8(self, v: int) -> None:
        self.buf.append(v)

    def done(self) -> bytes:
        return bytes(self.buf)


def _header(w: _Writer, t: float, frame_id: str) -> int:
    at = w.stamp(*_stamp(t))
    w.string(frame_id)
    return at


def encode_clock(t: float) -> bytes:
    """``rosgraph_msgs/Clock`` at ``t`` (s)."""
    return _HEADER + _STAMP.pack(*_stamp(t))


class _Template:
    """Bytes of one fixed layout; :meth:`fill` packs numbers at recorded offsets."""

    __slots__ = ("data", "stamp_at")

    def __init__(self, data: bytes, stamp_at: int) -> None:
        self.data = data
        self.stamp_at = stamp_at

    def start(self, t: float) -> bytearray:
        buf = bytearray(self.data)
        _STAMP.pack_into(buf, self.stamp_at, *_stamp(t))
        return buf


class _PointEncoder:
    """``geometry_msgs/PointStamped`` or ``Vector3Stamped`` (same layout) in ``frame_id``."""

    def __init__(self, frame_id: str = WORLD_FRAME) -> None:
        w = _Writer()
        stamp_at = _header(w, 0.0, frame_id)
        self._xyz_at = w.f64((0.0, 0.0, 0.0))
        self._t = _Template(w.done(), stamp_at)

    def __call__(self, t: float, xyz) -> bytes:
        x, y, z = _three(xyz, "point")
        buf = self._t.start(t)
        _D3.pack_into(buf, self._xyz_at, x, y, z)
        return bytes(buf)


class _WrenchEncoder:
    """``geometry_msgs/WrenchStamped`` in ``frame_id``: force (N), torque (N·m)."""

    def __init__(self, frame_id: str = WORLD_FRAME) -> None:
        w = _Writer()
        stamp_at = _header(w, 0.0, frame_id)
        self._at = w.f64((0.0,) * 6)
        self._t = _Template(w.done(), stamp_at)

    def __call__(self, t: float, force, torque) -> bytes:
        buf = self._t.start(t)
        _D6.pack_into(buf, self._at, *_three(force, "force"), *_three(torque, "torque"))
        return bytes(buf)


class _OdometryEncoder:
    """``nav_msgs/Odometry`` of ``child_frame_id`` in ``frame_id`` (zero covariances), as
    :func:`msgs_py.convert.odometry`: orientation from roll/pitch/yaw, twist as given."""

    def __init__(self, frame_id: str = WORLD_FRAME, child_frame_id: str = SHIP_FRAME) -> None:
        w = _Writer()
        stamp_at = _header(w, 0.0, frame_id)
        w.string(child_frame_id)
        self._pose_at = w.f64((0.0,) * 7)
        w.f64((0.0,) * 36)
        self._twist_at = w.f64((0.0,) * 6)
        w.f64((0.0,) * 36)
        self._t = _Template(w.done(), stamp_at)

    def __call__(self, t: float, position, rpy, linear, angular) -> bytes:
        px, py, pz = _three(position, "position")
        qx, qy, qz, qw = quaternion_from_euler(_three(rpy, "rpy")).tolist()
        buf = self._t.start(t)
        _D7.pack_into(buf, self._pose_at, px, py, pz, qx, qy, qz, qw)
        _D6.pack_into(buf, self._twist_at, *_three(linear, "linear velocity"),
                      *_three(angular, "angular velocity"))
        return bytes(buf)


class _JointStateEncoder:
    """``sensor_msgs/JointState`` with fixed ``names`` and a fixed set of filled ``fields``
    (each of position / velocity / effort has one value per name, the others are empty),
    frame_id "" as :func:`msgs_py.convert.joint_state`."""

    def __init__(self, names: Sequence[str], fields: Sequence[str], frame_id: str = "") -> None:
        unknown = set(fields) - {"position", "velocity", "effort"}
        if unknown:
            raise ValueError(f"JointState has no field(s) {sorted(unknown)}")
        self.n = len(names)
        self.fields = tuple(f for f in ("position", "velocity", "effort") if f in fields)
        w = _Writer()
        stamp_at = _header(w, 0.0, frame_id)
        w.strings([str(n) for n in names])
        self._at = []
        for f in ("position", "velocity", "effort"):
            at = w.seq_f64((0.0,) * self.n if f in self.fields else ())
            if f in self.fields:
                self._at.append(at)
        self._pack = struct.Struct(f"<{self.n}d")
        self._t = _Template(w.done(), stamp_at)

    def __call__(self, t: float, *values) -> bytes:
        """``values``: one sequence of ``n`` floats per filled field, in the order
        position, velocity, effort."""
        if len(values) != len(self.fields):
            raise ValueError(f"expected {len(self.fields)} value arrays ({', '.join(self.fields)}), got {len(values)}")
        buf = self._t.start(t)
        for at, v, f in zip(self._at, values, self.fields):
            arr = np.asarray(v, dtype=float).ravel()
            if arr.size != self.n:
                raise ValueError(f"{f}: expected {self.n} values (one per joint), got {arr.size}")
            self._pack.pack_into(buf, at, *arr.tolist())
        return bytes(buf)


def _three(v, what: str) -> tuple[float, float, float]:
    if isinstance(v, np.ndarray):
        if v.shape != (3,):
            raise ValueError(f"{what}: expected shape (3,), got {v.shape}")
        return tuple(v.astype(float).tolist())
    x, y, z = v
    return float(x), float(y), float(z)


_crane_joint_state = _JointStateEncoder(CRANE_JOINTS, ("position", "velocity"))
_joint_rate_cmd = _JointStateEncoder(CRANE_JOINTS, ("velocity",))
_winch_state = _JointStateEncoder((WINCH_JOINT,), ("position", "velocity", "effort"))
_winch_speed_cmd = _JointStateEncoder((WINCH_JOINT,), ("velocity",))
_winch_pair = _JointStateEncoder((WINCH_JOINT,), ("position", "velocity"))
_odometry: dict = {}
_point: dict = {}
_wrench: dict = {}


def encode_crane_joint_state(t: float, q, qd) -> bytes:
    return _crane_joint_state(t, q, qd)


def encode_joint_rate_cmd(t: float, qd_cmd) -> bytes:
    return _joint_rate_cmd(t, qd_cmd)


def encode_winch_state(t: float, length: float, payout: float, tension: float) -> bytes:
    return _winch_state(t, [length], [payout], [tension])


def encode_winch_speed_cmd(t: float, rate: float) -> bytes:
    return _winch_speed_cmd(t, [rate])


def encode_winch_length_ref(t: float, length: float, rate: float) -> bytes:
    return _winch_pair(t, [length], [rate])


def encode_winch_length_error(t: float, error: float, rate_error: float) -> bytes:
    return _winch_pair(t, [error], [rate_error])


def encode_odometry(t: float, position, rpy, linear, angular, frame_id: str = WORLD_FRAME,
                    child_frame_id: str = SHIP_FRAME) -> bytes:
    enc = _odometry.get((frame_id, child_frame_id))
    if enc is None:
        enc = _odometry[frame_id, child_frame_id] = _OdometryEncoder(frame_id, child_frame_id)
    return enc(t, position, rpy, linear, angular)


def encode_point_stamped(t: float, xyz, frame_id: str = WORLD_FRAME) -> bytes:
    enc = _point.get(frame_id)
    if enc is None:
        enc = _point[frame_id] = _PointEncoder(frame_id)
    return enc(t, xyz)


encode_vector3_stamped = encode_point_stamped


def encode_wrench_stamped(t: float, force, torque, frame_id: str = WORLD_FRAME) -> bytes:
    enc = _wrench.get(frame_id)
    if enc is None:
        enc = _wrench[frame_id] = _WrenchEncoder(frame_id)
    return enc(t, force, torque)


def encode_joint_reference(t: float, q, qd, qdd, names: Sequence[str] = CRANE_JOINTS) -> bytes:
    """``trajectory_msgs/JointTrajectory`` with one point (effort empty, time_from_start 0)
    as :func:`msgs_py.convert.joint_reference` builds it."""
    n = len(names)
    w = _Writer()
    _header(w, t, "")
    w.strings([str(x) for x in names])
    w.u32(1)
    for what, v in (("q", q), ("qd", qd), ("qdd", qdd)):
        arr = np.asarray(v, dtype=float)
        if arr.shape != (n,):
            raise ValueError(f"{what}: expected shape ({n},), got {arr.shape}")
        w.seq_f64(arr.tolist())
    w.seq_f64(())
    w.stamp(0, 0)            # time_from_start: Duration 0
    return w.done()


_MARKER_ADD, _MARKER_CUBE, _MARKER_LINE_STRIP = 0, 1, 4
_I3 = struct.Struct("<3i")
_F4 = struct.Struct("<4f")


def encode_marker_array(t: float, primitives, frame_id: str = WORLD_FRAME) -> bytes:
    """``visualization_msgs/MarkerArray`` of the scene primitives of
    :mod:`revolt_sim_node.visualization` (``Box``: CUBE, ``Lines``: LINE_STRIP), as
    :func:`msgs_py.convert.marker_array` builds it (every other Marker field at its default)."""
    sec, nanosec = _stamp(t)
    w = _Writer()
    w.u32(len(primitives))
    for prim in primitives:
        w.stamp(sec, nanosec)
        w.string(frame_id)
        w.string(prim.ns)
        box = hasattr(prim, "size")
        w.align(4)
        w.buf += _I3.pack(int(prim.id), _MARKER_CUBE if box else _MARKER_LINE_STRIP, _MARKER_ADD)
        if box:
            w.f64([float(v) for v in prim.centre] + [float(v) for v in prim.quaternion]
                  + [float(v) for v in prim.size])
        else:
            w.f64((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, float(prim.width), 0.0, 0.0))
        w.align(4)
        w.buf += _F4.pack(*(float(c) for c in prim.colour[:4]))
        w.stamp(0, 0)                      # lifetime
        w.u8(0)                            # frame_locked
        points = () if box else prim.points
        w.u32(len(points))
        if points:
            w.f64([float(c) for p in points for c in (p[0], p[1], p[2])])
        w.u32(0)                           # colors
        w.string("")                       # texture_resource
        w.stamp(0, 0)                      # texture: header, format, data
        w.string("")
        w.string("")
        w.u32(0)
        w.u32(0)                           # uv_coordinates
        w.string("")                       # text
        w.string("")                       # mesh_resource
        w.string("")                       # mesh_file: filename, data
        w.u32(0)
        w.u8(0)                            # mesh_use_embedded_materials
    return w.done()


def encode_diagnostic_array(t: float, statuses, frame_id: str = "") -> bytes:
    w = _Writer()
    _header(w, t, frame_id)
    statuses = list(statuses)
    w.u32(len(statuses))
    for level, name, message, values in statuses:
        w.u8(R.DIAGNOSTIC_LEVELS[level])
        w.string(name)
        w.string(message)
        w.string("")
        w.u32(len(values))
        for k, v in values.items():
            w.string(str(k))
            w.string(str(v))
    return w.done()


def encode_fsm_status(t: float, state: str, reason: str, since: float, enabled: Mapping[str, bool]) -> bytes:
    return encode_diagnostic_array(t, R.fsm_status_diagnostics(state, reason, since, enabled))


# --- reading ---------------------------------------------------------------------------------


def _decoder(fn):
    """Short or garbled data raises :class:`CodecError` (not struct/unicode errors)."""
    @functools.wraps(fn)
    def wrapped(data, *args):
        if not isinstance(data, bytes):
            data = bytes(data)
        try:
            return fn(data, *args)
        except (struct.error, UnicodeDecodeError, IndexError) as exc:
            raise CodecError(f"{fn.__name__}: malformed CDR data ({exc})") from None
    return wrapped


_ORDER = {b"\x00\x01": "<", b"\x00\x00": ">"}     # CDR_LE, CDR_BE encapsulations
_STAMPS = {e: struct.Struct(e + "iI") for e in "<>"}
_U32S = {e: struct.Struct(e + "I") for e in "<>"}


def _order(data: bytes, need: int) -> str:
    """Byte order prefix of CDR ``data`` of at least ``need`` bytes."""
    e = _ORDER.get(bytes(data[:2]))
    if e is None or len(data) < need:
        raise CodecError(f"not CDR data of at least {need} bytes (got {len(data)}, "
                        f"encapsulation {bytes(data[:4]).hex()!r})")
    return e


@_decoder
def decode_stamp_ns(data: bytes) -> int:
    """Stamp (ns) of a message whose first field is a Header (or a Time)."""
    sec, nanosec = _STAMPS[_order(data, 12)].unpack_from(data, 4)
    return sec * NS_PER_S + nanosec


def _u32(data: bytes, at: int, e: str) -> tuple[int, int]:
    """(uint32 at the next 4-aligned offset from ``at``, offset after it)."""
    at += (-(at - 4)) % 4
    return _U32S[e].unpack_from(data, at)[0], at + 4


def _string(data: bytes, at: int, e: str) -> tuple[str, int]:
    """(string, offset after it) for a CDR string whose length sits at or after ``at``."""
    n, at = _u32(data, at, e)
    end = at + n
    if n == 0 or end > len(data):
        raise CodecError(f"string of {n} bytes at {at} beyond the data ({len(data)} bytes)")
    return data[at:end - 1].decode(), end


def _skip_header(data: bytes) -> tuple[str, int, str, int]:
    """(byte order, stamp ns, frame_id, offset after the header)."""
    e = _order(data, 16)
    sec, nanosec = _STAMPS[e].unpack_from(data, 4)
    frame, at = _string(data, 12, e)
    return e, sec * NS_PER_S + nanosec, frame, at


def _f64(data: bytes, at: int, n: int, e: str) -> tuple[tuple, int]:
    at += (-(at - 4)) % 8
    if at + 8 * n > len(data):
        raise CodecError(f"{n} doubles at {at} beyond the data ({len(data)} bytes)")
    return struct.unpack_from(f"{e}{n}d", data, at), at + 8 * n


def _seq_f64(data: bytes, at: int, e: str) -> tuple[tuple, int]:
    n, at = _u32(data, at, e)
    if not n:
        return (), at
    return _f64(data, at, n, e)


def _count(data: bytes, at: int, e: str, what: str) -> tuple[int, int]:
    n, at = _u32(data, at, e)
    if n > len(data):        # every element takes at least one byte
        raise CodecError(f"{n} {what} in {len(data)} bytes")
    return n, at


@_decoder
def decode_point_stamped(data: bytes):
    """``PointStamped`` / ``Vector3Stamped`` bytes -> :class:`msgs_py.convert.Stamped`."""
    e, ns, frame, at = _skip_header(data)
    xyz, _ = _f64(data, at, 3, e)
    return R.Stamped(ns / NS_PER_S, np.array(xyz), frame)


@_decoder
def decode_odometry(data: bytes):
    """``Odometry`` bytes -> :class:`msgs_py.convert.OdometryArrays`."""
    e, ns, frame, at = _skip_header(data)
    child, at = _string(data, at, e)
    pose, at = _f64(data, at, 7, e)
    _, at = _f64(data, at, 36, e)
    twist, _ = _f64(data, at, 6, e)
    return R.odometry_arrays(ns / NS_PER_S, pose[0:3], pose[3:7], twist[0:3], twist[3:6], frame, child)


@_decoder
def decode_joint_state(data: bytes, names: Sequence[str] | None = None):
    """``JointState`` bytes -> :class:`msgs_py.convert.JointStateArrays`, reordered to
    ``names`` if given (ConversionError if one is missing)."""
    e, ns, _, at = _skip_header(data)
    count, at = _count(data, at, e, "joint names")
    have = []
    for _ in range(count):
        s, at = _string(data, at, e)
        have.append(s)
    position, at = _seq_f64(data, at, e)
    velocity, at = _seq_f64(data, at, e)
    effort, _ = _seq_f64(data, at, e)
    return R.joint_state_arrays(ns / NS_PER_S, have, position, velocity, effort, names)


@_decoder
def decode_diagnostic_array(data: bytes) -> tuple[int, list[tuple[int, str, str, str, list[tuple[str, str]]]]]:
    """``DiagnosticArray`` bytes -> (stamp ns, [(level, name, message, hardware_id, [(key, value)])])."""
    e, ns, _, at = _skip_header(data)
    count, at = _count(data, at, e, "statuses")
    out = []
    for _ in range(count):
        level = data[at]
        name, at = _string(data, at + 1, e)
        message, at = _string(data, at, e)
        hardware_id, at = _string(data, at, e)
        nv, at = _count(data, at, e, "key/values")
        values = []
        for _ in range(nv):
            k, at = _string(data, at, e)
            v, at = _string(data, at, e)
            values.append((k, v))
        out.append((level, name, message, hardware_id, values))
    return ns, out


@_decoder
def decode_fsm_status(data: bytes):
    """``/fsm/status`` bytes -> :class:`msgs_py.convert.FsmStatus` (ConversionError if it is
    not an FSM status)."""
    ns, statuses = decode_diagnostic_array(data)
    return R.fsm_status_record(ns / NS_PER_S, [(name, message, values) for _, name, message, _, values in statuses])
