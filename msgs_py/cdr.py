"""Canonical CDR bytes: zeroed alignment padding, no trailing slack.

The rule (measured with rclpy 7.1 / rosidl_typesupport_fastrtps on this machine):

* rclpy's serializer (and therefore every ``publish``) leaves **alignment padding bytes
  uninitialised** — after strings, before 8-byte fields — so the same message serializes to
  different bytes in different processes.
* after an **empty trailing float64/int64 sequence** (e.g. ``JointState.effort = []``) it
  appends 4 bytes of alignment slack past the last field; rosbags rejects such data
  (``CDR message size mismatch``).

:func:`normalize` rewrites serialized bytes into the canonical form — padding zeroed, length
cut at the end of the last field — which is what rosbags' own serializer produces and what
rclpy deserializes unchanged.  Anything that leaves the process as bytes to be kept (bag
files, golden test data) goes through :func:`normalize` (or
:func:`msgs_py.ros.messages.serialize` for a message object); the recorder does this for every
message it writes.  Publishing ordinary message objects is fine (the
receiver decodes them correctly, padding is never read).

Layout (XCDR1 / plain CDR as used by ROS 2): offsets are relative to the end of the 4-byte
encapsulation header; a primitive of size s is aligned to s (max 8); strings and sequence
lengths are uint32 (aligned to 4); a sequence of primitives is aligned to its element size
only when it is non-empty; a message with no fields carries one uint8.
"""

from __future__ import annotations

import functools
from typing import Any, Union

from msgs_py.errors import CdrError
from msgs_py.msgdef import PRIMITIVE_SIZES, load_msgdef, normalize_type_name

# Op codes of a compiled layout.
_PRIM = 0      # (code, size, count): `count` aligned primitives of `size` bytes
_STR = 1       # (code,): one string
_SEQ_PRIM = 2  # (code, size): uint32 n, then n primitives
_SEQ_STR = 3   # (code,): uint32 n, then n strings
_SEQ_MSG = 4   # (code, ops): uint32 n, then n messages
_ARR_STR = 5   # (code, n): n strings

Op = tuple[Any, ...]

_ENCAPSULATIONS = {b"\x00\x00": "big", b"\x00\x01": "little"}


def _merge(ops: list[Op]) -> tuple[Op, ...]:
    """Fuse consecutive primitive blocks of the same size (no padding can sit between)."""
    out: list[Op] = []
    for op in ops:
        if out and op[0] == _PRIM and out[-1][0] == _PRIM and out[-1][1] == op[1]:
            out[-1] = (_PRIM, op[1], out[-1][2] + op[2])
        else:
            out.append(op)
    return tuple(out)


@functools.lru_cache(maxsize=None)
def layout(type_name: str) -> tuple[Op, ...]:
    """Compiled CDR layout of ``type_name`` (a flat tuple of ops, nested messages inlined)."""
    return _merge(_compile(normalize_type_name(type_name), ()))


def _compile(type_name: str, stack: tuple[str, ...]) -> list[Op]:
    if type_name in stack:
        raise CdrError(f"recursive message definition: {' -> '.join(stack + (type_name,))}")
    msgdef = load_msgdef(type_name)
    if not msgdef.fields:
        return [(_PRIM, 1, 1)]
    ops: list[Op] = []
    for field in msgdef.fields:
        ft = field.type
        if ft.base == "wstring":
            raise CdrError(f"{type_name}.{field.name}: wstring is not supported")
        if ft.is_primitive:
            size = PRIMITIVE_SIZES[ft.base]
            if ft.array == "sequence":
                ops.append((_SEQ_STR,) if size == 0 else (_SEQ_PRIM, size))
            elif ft.array == "fixed":
                if size == 0:
                    ops.append((_ARR_STR, ft.size))
                elif ft.size:
                    ops.append((_PRIM, size, ft.size))
            else:
                ops.append((_STR,) if size == 0 else (_PRIM, size, 1))
        else:
            inner = _compile(ft.base, stack + (type_name,))
            if ft.array == "sequence":
                ops.append((_SEQ_MSG, _merge(inner)))
            elif ft.array == "fixed":
                ops.extend(inner * ft.size)
            else:
                ops.extend(inner)
    return ops


def _walk(ops: tuple[Op, ...], buf: bytearray, off: int, end: int, order: str, trace: _Trace) -> int:
    """Zero the padding of ``buf`` from body offset ``off``; return the offset after the data.
    Every length read and every padding range is recorded in ``trace``."""
    base = 4  # the body starts after the encapsulation header
    for op in ops:
        code = op[0]
        if code == _PRIM:
            size = op[1]
            rem = off % size
            if rem:
                pad = size - rem
                trace.pad(base + off, base + off + pad, buf)
                off += pad
            off += size * op[2]
        elif code == _STR or code == _ARR_STR:
            for _ in range(1 if code == _STR else op[1]):
                off = _string(buf, off, end, order, trace)
        else:
            rem = off & 3
            if rem:
                trace.pad(base + off, base + off + 4 - rem, buf)
                off += 4 - rem
            if off + 4 > end:
                raise CdrError(f"sequence length at body offset {off} beyond end {end}")
            n = int.from_bytes(buf[base + off:base + off + 4], order)
            trace.length(base + off, buf)
            off += 4
            if code == _SEQ_PRIM:
                size = op[1]
                if n:
                    rem = off % size
                    if rem:
                        trace.pad(base + off, base + off + size - rem, buf)
                        off += size - rem
                    off += size * n
            elif code == _SEQ_STR:
                for _ in range(n):
                    off = _string(buf, off, end, order, trace)
            else:
                if n > end:  # each element takes at least one byte
                    raise CdrError(f"sequence of {n} at body offset {off - 4} beyond end {end}")
                for _ in range(n):
                    off = _walk(op[1], buf, off, end, order, trace)
        if off > end:
            raise CdrError(f"data runs to body offset {off}, beyond end {end}")
    return off


def _string(buf: bytearray, off: int, end: int, order: str, trace: _Trace) -> int:
    rem = off & 3
    if rem:
        trace.pad(4 + off, 4 + off + 4 - rem, buf)
        off += 4 - rem
    if off + 4 > end:
        raise CdrError(f"string length at body offset {off} beyond end {end}")
    n = int.from_bytes(buf[4 + off:8 + off], order)
    trace.length(4 + off, buf)
    return off + 4 + n


class _Trace:
    """What one walk read and zeroed: the offsets and bytes of every length field, the
    padding ranges.  The walk is a function of the layout, the data length, the byte order
    and the length values it reads (each one fixes where the next field starts), so data of
    the same type, length and order whose length fields hold the same bytes at the same
    offsets has the same padding ranges and the same end: the walk need not run again."""

    __slots__ = ("lengths", "pads")

    def __init__(self) -> None:
        self.lengths: list[tuple[int, bytes]] = []
        self.pads: list[tuple[int, int]] = []

    def length(self, at: int, buf: bytearray) -> None:
        self.lengths.append((at, bytes(buf[at:at + 4])))

    def pad(self, start: int, stop: int, buf: bytearray) -> None:
        buf[start:stop] = bytes(stop - start)
        self.pads.append((start, stop))


class _Plan:
    """A replayable walk (see :class:`_Trace`) for one (type, data length, byte order)."""

    __slots__ = ("lengths", "pads", "end")

    def __init__(self, trace: _Trace, end: int) -> None:
        self.lengths = tuple(trace.lengths)
        self.pads = tuple((a, b, bytes(b - a)) for a, b in trace.pads)
        self.end = end

    def apply(self, data: Union[bytes, bytearray, memoryview]) -> Union[bytes, None]:
        """Canonical bytes of ``data``, or None if its length fields differ from the plan's."""
        for at, raw in self.lengths:
            if data[at:at + 4] != raw:
                return None
        if data[2:4] == b"\x00\x00" and len(data) == self.end and all(data[a:b] == z for a, b, z in self.pads):
            return bytes(data)          # already canonical (the project's own publishers)
        buf = bytearray(data)
        buf[2:4] = b"\x00\x00"
        for a, b, z in self.pads:
            buf[a:b] = z
        del buf[self.end:]
        return bytes(buf)


#: (type name, data length, encapsulation) -> the plan of the last walk of such data.
_PLANS: dict[tuple[str, int, bytes], _Plan] = {}
_MAX_PLANS = 4096


def message_end(type_name: str, data: Union[bytes, bytearray, memoryview]) -> int:
    """Return the byte length of the CDR data of ``type_name`` in ``data`` (header included)."""
    return len(normalize(type_name, data))


def normalize(type_name: str, data: Union[bytes, bytearray, memoryview]) -> bytes:
    """Return canonical CDR bytes of ``data``: padding zeroed, trailing slack removed.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` of the serialized message.
    data : bytes
        CDR with its 4-byte encapsulation header (as from ``serialize_message`` or a raw
        subscription).

    Raises
    ------
    CdrError
        ``data`` is shorter than its definition requires, or has an unknown encapsulation.
    """
    key = (type_name, len(data), bytes(data[:2]))
    plan = _PLANS.get(key)
    if plan is not None:
        out = plan.apply(data)
        if out is not None:
            return out
    buf = bytearray(data)
    order = _ENCAPSULATIONS.get(bytes(buf[:2]))
    if len(buf) < 4 or order is None:
        raise CdrError(f"{type_name}: not CDR data (encapsulation {bytes(buf[:4]).hex()!r})")
    buf[2:4] = b"\x00\x00"
    trace = _Trace()
    end = _walk(layout(type_name), buf, 0, len(buf) - 4, order, trace)
    del buf[4 + end:]
    if len(_PLANS) >= _MAX_PLANS:
        _PLANS.clear()
    _PLANS[key] = _Plan(trace, 4 + end)
    return bytes(buf)
