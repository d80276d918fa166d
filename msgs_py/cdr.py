"""CDR layouts compiled from the installed ``.msg`` files, and what is built on them:
canonical bytes (:func:`normalize`) and compiled writers/readers (:class:`Writer`,
:class:`Reader`, the machinery of the raw codecs in :mod:`msgs_py.codecs`).

Layout (XCDR1 / plain CDR as used by ROS 2): offsets are relative to the end of the 4-byte
encapsulation header; a primitive of size s is aligned to s (max 8); strings and sequence
lengths are uint32 (aligned to 4); a sequence of primitives is aligned to its element size
only when it is non-empty; a message with no fields carries one uint8.  :func:`leaves` is a
type's flattened, named layout (compiled once per type from :mod:`msgs_py.msgdef`);
:func:`layout` the unnamed op list the canonicalizer walks.  These are the only places that
know the alignment rules.

The canonical-bytes rule (measured with rclpy 7.1 / rosidl_typesupport_fastrtps on this
machine):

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
message it writes.  Publishing ordinary message objects is fine (the receiver decodes them
correctly, padding is never read).  A :class:`Writer` writes canonical bytes directly.

No rclpy, no generated message classes.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple, Union

from msgs_py.errors import CdrError, CodecError
from msgs_py.msgdef import PRIMITIVE_FORMATS, PRIMITIVE_SIZES, load_msgdef, normalize_type_name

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


class Leaf(NamedTuple):
    """One field of a message's flattened layout (nested messages inlined, arrays of messages
    unrolled): ``path`` from the message root (``"header.stamp.sec"``, ``"pose.covariance"``,
    ``"markers"``), op ``code``, primitive ``size`` in bytes (0: string), ``count`` (elements of
    a fixed primitive array, 1 for a scalar; strings of a fixed string array), ``struct``
    format character ``fmt`` ("" for strings) and, for a sequence of messages, the element's
    leaves ``inner`` (paths relative to the element)."""

    path: str
    code: int
    size: int
    count: int
    fmt: str
    inner: tuple = ()
    default: tuple = ()       # a scalar primitive's default value from the .msg file, if any


@functools.lru_cache(maxsize=None)
def leaves(type_name: str) -> tuple[Leaf, ...]:
    """The flattened, named layout of ``type_name``, in wire order (compiled once per type
    from the installed ``.msg`` files); :func:`layout` and the :class:`Writer` /
    :class:`Reader` shapes are derived from it."""
    return tuple(_compile(normalize_type_name(type_name), "", ()))


@functools.lru_cache(maxsize=None)
def layout(type_name: str) -> tuple[Op, ...]:
    """Compiled CDR layout of ``type_name`` (a flat tuple of ops, nested messages inlined)."""
    return _ops(leaves(type_name))


def _ops(fields: tuple[Leaf, ...]) -> tuple[Op, ...]:
    ops: list[Op] = []
    for f in fields:
        if f.code == _PRIM:
            ops.append((_PRIM, f.size, f.count))
        elif f.code == _SEQ_PRIM:
            ops.append((_SEQ_PRIM, f.size))
        elif f.code == _SEQ_MSG:
            ops.append((_SEQ_MSG, _ops(f.inner)))
        elif f.code == _ARR_STR:
            ops.append((_ARR_STR, f.count))
        else:
            ops.append((f.code,))
    return _merge(ops)


def _default(text: str, fmt: str, path: str) -> tuple:
    """The default of a scalar number field (``float64 w 1``) as a 1-tuple, or ``()``."""
    if not text:
        return ()
    try:
        if fmt in "fd":
            return (float(text),)
        if fmt == "?":
            return ({"true": True, "false": False}[text.lower()],)
        return (int(text, 0),)
    except (ValueError, KeyError):
        raise CdrError(f"{path}: cannot read the default value {text!r}") from None


def _compile(type_name: str, prefix: str, stack: tuple[str, ...]) -> list[Leaf]:
    if type_name in stack:
        raise CdrError(f"recursive message definition: {' -> '.join(stack + (type_name,))}")
    msgdef = load_msgdef(type_name)
    if not msgdef.fields:     # rosidl gives an empty message one uint8 member
        return [Leaf(prefix + "structure_needs_at_least_one_member", _PRIM, 1, 1, "B")]
    out: list[Leaf] = []
    for field in msgdef.fields:
        ft = field.type
        path = prefix + field.name
        if ft.base == "wstring":
            raise CdrError(f"{type_name}.{field.name}: wstring is not supported")
        if ft.is_primitive:
            size, fmt = PRIMITIVE_SIZES[ft.base], PRIMITIVE_FORMATS.get(ft.base, "")
            if ft.array == "sequence":
                out.append(Leaf(path, _SEQ_STR, 0, 0, "") if size == 0 else Leaf(path, _SEQ_PRIM, size, 0, fmt))
            elif ft.array == "fixed":
                if size == 0:
                    out.append(Leaf(path, _ARR_STR, 0, ft.size, ""))
                elif ft.size:
                    out.append(Leaf(path, _PRIM, size, ft.size, fmt))
            else:
                out.append(Leaf(path, _STR, 0, 1, "") if size == 0
                           else Leaf(path, _PRIM, size, 1, fmt, default=_default(field.default, fmt, path)))
        elif ft.array == "sequence":
            out.append(Leaf(path, _SEQ_MSG, 0, 0, "", tuple(_compile(ft.base, "", stack + (type_name,)))))
        elif ft.array == "fixed":
            for k in range(ft.size):
                out.extend(_compile(ft.base, f"{path}.{k}.", stack + (type_name,)))
        else:
            out.extend(_compile(ft.base, path + ".", stack + (type_name,)))
    return out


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


# --- writers and readers compiled from the layout ----------------------------------------------
#
# The raw codecs of :mod:`msgs_py.codecs` are built from :func:`leaves`, not written by hand:
# a :class:`Writer` is one message *shape* (type, every string and every sequence length
# fixed) compiled into one ``struct`` format for the whole message; a :class:`Reader`
# compiles, per data shape it meets (length, byte order, the string/sequence lengths), one
# ``struct`` format that picks the wanted fields and skips the rest, and replays it while the
# length fields stay the same.

_HEADER_LE = b"\x00\x01\x00\x00"     # CDR little endian, options 0
_ORDERS = {b"\x00\x01": "<", b"\x00\x00": ">"}
_MISSING = object()


class Var:
    """A variable part of a :class:`Writer` shape: its numbers are given to every
    :meth:`Writer.pack` call.  ``VAR`` marks a number, a fixed array or a whole (nested)
    message of numbers; ``Var(n)`` a sequence of ``n`` primitives."""

    __slots__ = ("n",)

    def __init__(self, n: Union[int, None] = None) -> None:
        self.n = n

    def __repr__(self) -> str:
        return "VAR" if self.n is None else f"Var({self.n})"


VAR = Var()


class Text:
    """A variable string of a :class:`Writer` shape: its text is given to every
    :meth:`Writer.pack` call, in wire order among the variable numbers (a status message,
    a diagnostic value that changes every tick), so one compiled writer serves every text.
    The bytes are those of the same string fixed in the shape."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "TEXT"


TEXT = Text()


def _paths(fields: tuple[Leaf, ...]) -> set[str]:
    """Every leaf path and every prefix of one (the nested messages) of ``fields``."""
    out: set[str] = set()
    for f in fields:
        parts = f.path.split(".")
        out.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return out


def _lookup(spec: Any, path: str) -> Any:
    """The value a Writer spec gives leaf ``path``: its own entry, or VAR from a prefix."""
    if isinstance(spec, Var):
        return spec
    v = spec.get(path, _MISSING)
    if v is not _MISSING:
        return v
    parts = path.split(".")
    for k in range(len(parts) - 1, 0, -1):
        v = spec.get(".".join(parts[:k]), _MISSING)
        if v is not _MISSING:
            if v is VAR:
                return VAR
            raise CdrError(f"{'.'.join(parts[:k])} is a message: give VAR or values of its fields")
    return _MISSING


def _string_bytes(s: Any, where: str) -> bytes:
    """A CDR string's characters and its NUL (the uint32 length before them is len of this)."""
    if not isinstance(s, str):
        raise CdrError(f"{where}: a string field needs a str, got {type(s).__name__}")
    return s.split("\x00", 1)[0].encode() + b"\x00"     # rclpy (a C string) ends it at the first NUL


class _Out:
    """Canonical CDR being built: template bytes and the variable numbers' places.

    A variable string (:data:`TEXT`) cuts the template into chunks: after it the offset is
    known only at pack time, so the next alignment the chunk cannot prove (one to more than
    the chunk start is known to be aligned to) is a cut too, done when packing.  ``chunks``:
    (template, places) of each chunk; ``cuts``: between two chunks, ``("text", where)`` or
    ``("align", n)``.  ``texts_as``: a string instead (the constant shape of the same message,
    the writer's self-check)."""

    __slots__ = ("buf", "places", "base", "known", "chunks", "cuts", "texts_as")

    def __init__(self, texts_as: Union[str, None] = None) -> None:
        self.buf = bytearray(_HEADER_LE)
        self.places: list[tuple[int, str, int]] = []   # (offset in buf, struct char, count)
        self.base = len(_HEADER_LE)      # where the chunk's offsets count from (the body's start)
        self.known = 8                   # the chunk's start is a multiple of this (the body start: of any)
        self.chunks: list[tuple[bytes, list]] = []
        self.cuts: list[tuple] = []
        self.texts_as = texts_as

    def align(self, n: int) -> None:
        if n > self.known:
            self._cut(("align", n))
            self.known = n
            return
        self.buf += bytes((-(len(self.buf) - self.base)) % n)

    def u32(self, n: int) -> None:
        self.align(4)
        self.buf += struct.pack("<I", n)

    def string(self, s: Any, where: str) -> None:
        if isinstance(s, Text):
            if self.texts_as is None:
                self._cut(("text", where))
                self.known = 1           # it ends anywhere
                return
            s = self.texts_as
        data = _string_bytes(s, where)
        self.u32(len(data))
        self.buf += data

    def _cut(self, op: tuple) -> None:
        self.chunks.append((bytes(self.buf), self.places))
        self.cuts.append(op)
        self.buf, self.places, self.base = bytearray(), [], 0

    def numbers(self, fmt: str, size: int, values: Any, count: int, where: str) -> None:
        if isinstance(values, Var):
            self.places.append((len(self.buf), fmt, count))
            self.buf += bytes(size * count)
            return
        if len(values) != count:
            raise CdrError(f"{where}: expected {count} values, got {len(values)}")
        self.buf += struct.pack(f"<{count}{fmt}", *values)

    def finish(self) -> tuple[list[tuple[bytes, list]], list[tuple]]:
        """The chunks (the last one included) and the cuts between them."""
        return self.chunks + [(bytes(self.buf), self.places)], self.cuts


def _write(fields: tuple[Leaf, ...], spec: Any, out: _Out, where: str) -> None:
    for f in fields:
        v = _lookup(spec, f.path)
        name = where + f.path
        if f.code == _PRIM:
            out.align(f.size)
            if isinstance(v, Var) and v.n is not None:
                raise CdrError(f"{name}: Var(n) is for a sequence of primitives, this is not one")
            if v is _MISSING:
                v = f.default or (0,) * f.count
            elif not isinstance(v, Var) and f.count == 1:
                v = (v,)
            out.numbers(f.fmt, f.size, v, f.count, name)
        elif f.code in (_STR, _ARR_STR):
            if isinstance(v, Var):
                raise CdrError(f"{name}: strings are part of the shape, not variable (TEXT is a variable string)")
            if isinstance(v, Text) and f.code == _ARR_STR:
                raise CdrError(f"{name}: a string array takes one TEXT per element, not one for the array")
            items = ([""] * f.count if v is _MISSING else list(v)) if f.code == _ARR_STR else ["" if v is _MISSING else v]
            if len(items) != f.count:
                raise CdrError(f"{name}: expected {f.count} strings, got {len(items)}")
            for item in items:
                out.string(item, name)
        elif f.code == _SEQ_PRIM:
            if isinstance(v, Var) and v.n is None:
                raise CdrError(f"{name}: a variable sequence needs its length, Var(n)")
            n = v.n if isinstance(v, Var) else (0 if v is _MISSING else len(v))
            out.u32(n)
            if n:
                out.align(f.size)
                out.numbers(f.fmt, f.size, v, n, name)
        elif f.code == _SEQ_STR:
            if isinstance(v, Var):
                raise CdrError(f"{name}: strings are part of the shape, not variable (TEXT is a variable string)")
            if isinstance(v, Text):
                raise CdrError(f"{name}: the count of a string sequence is part of the shape (give its items)")
            items = [] if v is _MISSING else list(v)
            out.u32(len(items))
            for item in items:
                out.string(item, name)
        else:   # _SEQ_MSG: a list of element specs (mappings of relative paths, or VAR)
            if isinstance(v, Var):
                raise CdrError(f"{name}: give one spec per element (the count is part of the shape)")
            items = [] if v is _MISSING else list(v)
            out.u32(len(items))
            for k, item in enumerate(items):
                if not isinstance(item, (Mapping, Var)):
                    raise CdrError(f"{name}[{k}]: an element spec is a mapping or VAR")
                _check_spec(f.inner, item, f"{name}[{k}].")
                _write(f.inner, item, out, f"{name}[{k}].")


def _check_spec(fields: tuple[Leaf, ...], spec: Any, where: str) -> None:
    if isinstance(spec, Var):
        if spec.n is not None:
            raise CdrError(f"{where or 'message'}: Var(n) is for a sequence of primitives")
        return
    unknown = set(spec) - _paths(fields)
    if unknown:
        raise CdrError(f"{where}: no field(s) {sorted(unknown)}")


def _chunk_format(template: bytes, places: list, nvar: int, consts: dict[str, bytes]) -> tuple[str, list[str], int]:
    """One chunk's ``struct`` format (without the byte order), the pack call's arguments
    (``v<k>`` variables from ``nvar`` on, ``c<k>`` constants, added to ``consts``) and the
    next variable's number: the variable numbers in wire order, zero stretches as pad bytes,
    every other constant stretch as one bytes argument."""
    fmt: list[str] = []
    args: list[str] = []
    at = 0
    for where, char, count in places + [(len(template), "", 0)]:
        gap = template[at:where]          # constant bytes before this variable run
        if gap and not any(gap):
            fmt.append(f"{len(gap)}x")
        elif gap:
            consts[f"c{len(consts)}"] = gap
            fmt.append(f"{len(gap)}s")
            args.append(f"c{len(consts) - 1}")
        if count:
            fmt.append(f"{count}{char}")
            args += [f"v{k}" for k in range(nvar, nvar + count)]
            nvar += count
            where += count * struct.calcsize("<" + char)
        at = where
    return "".join(fmt), args, nvar


_ZEROS = tuple(bytes(k) for k in range(8))


def _bad_text(values: tuple, wheres: tuple[str, ...]) -> None:
    """CdrError naming the first variable string that is no str (a writer's pack failed)."""
    for value, where in zip(values, wheres):
        if not isinstance(value, str):
            raise CdrError(f"{where}: a string field needs a str, got {type(value).__name__}")


class Writer:
    """Canonical CDR (little endian, zero padding, no trailing slack) of one message shape.

    ``spec`` maps field paths (``"header.frame_id"``, ``"pose.pose"``, ``"position"``) to
    constants (numbers, strings, lists; a list of element specs for a sequence of messages)
    or to :data:`VAR` / :class:`Var` (n) for the variable numbers and :data:`TEXT` for a
    variable string; unnamed fields get their ``.msg`` default if it is a number
    (``Quaternion.w`` 1), else zero, empty or ``""``.
    The shape is compiled once into one ``struct`` format for the whole message: the
    variable numbers in wire order, zero stretches (padding, zero fields) as pad bytes,
    every other constant stretch (encapsulation header, strings, lengths) as one bytes
    argument; :meth:`pack` is a single ``struct.pack`` call.  With variable strings, one
    such format per stretch between them, joined with each string (its length, characters,
    NUL) and the padding its length asks for.
    """

    __slots__ = ("type_name", "template", "size", "format", "texts", "_pack")

    def __init__(self, type_name: str, spec: Mapping[str, Any]) -> None:
        self.type_name = normalize_type_name(type_name)
        fields = leaves(self.type_name)
        _check_spec(fields, spec, self.type_name)
        out = _Out()
        _write(fields, spec, out, "")
        chunks, cuts = out.finish()
        consts: dict[str, bytes] = {}
        if not cuts:
            self.template = chunks[0][0]
            fmt, args, nvar = _chunk_format(self.template, chunks[0][1], 0, consts)
            self.format = "<" + fmt
            self.size, self.texts = nvar, ()
            src = [f"def pack({', '.join(f'v{k}' for k in range(nvar))}):", f"    return _pack({', '.join(args)})"]
            ns = {"_pack": struct.Struct(self.format).pack, **consts}
        else:
            # The parts in a list joined at the end, one tuple of them added per string (its
            # padding, length, characters, NUL, then the stretch after it; each part its own
            # name); L: the bytes so far (the header's 4 included: the padding of a body offset
            # to n is (4 - L) % n).
            ns = {"_z": _ZEROS, "_u32": struct.Struct("<I").pack, "_bad": _bad_text}
            body: list[str] = []
            parts: list[str] = []
            nvar, texts, formats = 0, [], []

            def pad(n: int) -> str:
                return f"-L & {n - 1}" if n in (1, 2, 4) else f"(4 - L) % {n}"

            def flush() -> None:
                if parts:
                    body.append(f"        o += ({', '.join(parts)},)")
                    parts.clear()

            for k, (template, places) in enumerate(chunks):
                if k:
                    op = cuts[k - 1]
                    if op[0] == "align":
                        body += [f"        a{k} = {pad(op[1])}", f"        L += a{k}"]
                        parts.append(f"_z[a{k}]")
                    else:
                        flush()
                        v = f"v{nvar}"
                        texts.append(nvar)
                        nvar += 1
                        body += [f"        d{k} = ({v} if '\\x00' not in {v} else {v}.split('\\x00', 1)[0]).encode()",
                                 f"        p{k} = -L & 3", f"        n{k} = len(d{k}) + 1", f"        L += p{k} + 4 + n{k}"]
                        parts += [f"_z[p{k}]", f"_u32(n{k})", f"d{k}", "b'\\x00'"]
                if not template:
                    continue
                fmt, args, nvar = _chunk_format(template, places, nvar, consts)
                if any(c.startswith("v") for c in args):
                    formats.append("<" + fmt)
                    ns[f"_p{k}"] = struct.Struct("<" + fmt).pack
                    part = f"_p{k}({', '.join(args)})"
                else:                       # constant: the bytes themselves
                    ns[f"t{k}"] = template
                    part = f"t{k}"
                if k == 0:
                    body += [f"        o = [{part}]", f"        L = {len(template)}"]
                else:
                    parts.append(part)
                    body.append(f"        L += {len(template)}")
            flush()
            ns.update(consts)
            self.format = " ".join(formats)
            self.size, self.texts = nvar, tuple(texts)
            params = ", ".join(f"v{k}" for k in range(nvar))
            wheres = [op[1] for op in cuts if op[0] == "text"]
            ns["_wheres"] = tuple(wheres)
            src = [f"def pack({params}):", "    try:", *body, "    except (TypeError, AttributeError):",
                   f"        _bad(({', '.join(f'v{k}' for k in texts)},), _wheres)", "        raise",
                   "    return b''.join(o)"]
            ref = _Out(texts_as="")      # the same shape, its strings empty
            _write(fields, spec, ref, "")
            self.template = bytes(ref.buf)
        exec("\n".join(src), ns)      # source generated above from the layout (no outside text)
        self._pack = ns["pack"]
        zeros = ["" if k in self.texts else 0 for k in range(self.size)]
        if self._pack(*zeros) != self.template:      # the format is the template
            raise CdrError(f"{self.type_name}: compiled writer disagrees with its template")

    def pack(self, *values: Any) -> bytes:
        """The message with these variable numbers and strings (wire order); ``struct.error``
        if their number or the numbers' types do not fit, CdrError for a string that is no str."""
        if len(values) != self.size:
            raise struct.error(f"{self.type_name}: {self.size} variable numbers, got {len(values)}")
        return self._pack(*values)

    @property
    def packer(self):
        """The compiled function itself (positional variable numbers and strings, no count
        check: the per-tick encoders call it directly)."""
        return self._pack


class Reader:
    """Picks fields of ``type_name`` out of CDR data (either byte order, any string and
    sequence lengths); :meth:`read` returns one value per ``wanted`` path.

    A leaf's value: a number (scalar primitive), a tuple (fixed array, sequence of
    primitives), a str (string), a tuple of str, or, for a sequence of messages, a tuple of
    elements, each the tuple of its leaves' values.  A prefix (a nested message such as
    ``"header.stamp"`` or ``"pose.pose.position"``) gives the tuple of its leaves' values.
    Wanted paths must be leaves or prefixes of the message's own layout (not inside a
    sequence of messages).  Fields after the last wanted one are not read.

    Per data shape (length, byte order, the values of the length fields met on the way) the
    first read walks the layout and compiles one ``struct`` format and one function that
    checks the length fields and builds the result; later reads of data of the same length
    and byte order replay the first of the plans kept for that length whose length fields
    match (several shapes of one length: one type on several topics).  Malformed data raises
    :class:`~msgs_py.errors.CodecError`.
    """

    __slots__ = ("type_name", "wanted", "_fields", "_plans", "_count")

    _MAX_PLANS = 256                # data lengths kept: a status whose texts carry numbers (the job's
                                    # /fsm/status over a moving deck) meets ~100 lengths, and a
                                    # smaller cache recompiled ~4x as often
    _MAX_SHAPES_PER_LENGTH = 32     # shapes kept per length: messages of one type on several topics
                                    # (JointState of one joint with position only / velocity only)
                                    # can have one length and different length fields, and texts of
                                    # different lengths can add up to one length
    _MAX_TOTAL = 2048               # plans kept in all (bounds the memory of a stream of new shapes)

    def __init__(self, type_name: str, wanted: Sequence[str]) -> None:
        self.type_name = normalize_type_name(type_name)
        self.wanted = tuple(wanted)
        fields = leaves(self.type_name)
        unknown = [w for w in self.wanted if w not in _paths(fields)]
        if unknown:
            raise CdrError(f"{self.type_name}: no field(s) {unknown}")
        picked = [i for i, f in enumerate(fields) if any(_under(f.path, w) for w in self.wanted)]
        self._fields = fields[:max(picked) + 1] if picked else ()
        self._plans: dict[tuple[int, bytes], list] = {}
        self._count = 0                        # plans in self._plans

    def read(self, data: Union[bytes, bytearray, memoryview]) -> tuple:
        """The wanted values of ``data`` (CDR with its 4-byte encapsulation header)."""
        if not isinstance(data, bytes):
            data = bytes(data)
        key = (len(data), data[:2])
        plans = self._plans.get(key)
        try:
            if plans is not None:
                for plan in plans:
                    out = plan(data)
                    if out is not None:
                        return out
            plan = self._compile(data)
            if plans is None:
                if len(self._plans) >= self._MAX_PLANS or self._count >= self._MAX_TOTAL:
                    self._plans.clear()
                    self._count = 0
                plans = self._plans[key] = []
            elif len(plans) >= self._MAX_SHAPES_PER_LENGTH:
                plans.pop(0)
                self._count -= 1
            plans.append(plan)
            self._count += 1
            return plan(data)
        except UnicodeDecodeError as exc:
            raise CodecError(f"{self.type_name}: a string is not UTF-8 ({exc})") from None

    def _compile(self, data: bytes):
        order = _ORDERS.get(data[:2])
        if order is None or len(data) < 4:
            raise CodecError(f"{self.type_name}: not CDR data (got {len(data)} bytes, "
                             f"encapsulation {data[:4].hex()!r})")
        walk = _ReadWalk(data, order, self.type_name)
        exprs = walk.fields(self._fields)
        by_path = dict(zip((f.path for f in self._fields), exprs))
        result = []
        for w in self.wanted:
            if w in by_path:
                result.append(by_path[w])
            else:
                result.append(_tuple([by_path[f.path] for f in self._fields if _under(f.path, w)]))
        checks = " or ".join(f"v[{i}] != {n}" for i, n in walk.checks)
        src = ["def plan(data):", "    v = unpack(data)"]
        if checks:
            src.append(f"    if {checks}: return None")
        src.append(f"    return {_tuple(result)}")
        ns = {"unpack": struct.Struct("".join(walk.fmt)).unpack_from}
        exec("\n".join(src), ns)     # source generated above from the layout (no outside text)
        return ns["plan"]


def _under(path: str, prefix: str) -> bool:
    return path == prefix or path.startswith(prefix + ".")


def _tuple(items: list[str]) -> str:
    return "(" + "".join(i + ", " for i in items) + ")" if items else "()"


class _ReadWalk:
    """One walk of a Reader over concrete data: the ``struct`` format (with the byte order),
    the (index, value) of every length field, and a Python expression per field read."""

    def __init__(self, data: bytes, order: str, type_name: str) -> None:
        self.data, self.order, self.type_name = data, order, type_name
        self.end = len(data)
        self.off = 4                           # absolute offset; the body starts at 4
        self.fmt = [order, "4x"]
        self.n = 0                             # values in the unpacked tuple so far
        self.checks: list[tuple[int, int]] = []

    def _fail(self, what: str) -> None:
        raise CodecError(f"{self.type_name}: {what} beyond the data ({self.end} bytes)")

    def _skip_to(self, align: int) -> None:
        pad = (-(self.off - 4)) % align
        if pad:
            self.fmt.append(f"{pad}x")
            self.off += pad

    def _take(self, fmt: str, count: int, size: int) -> int:
        """Unpack ``count`` primitives here; return the index of the first."""
        if self.off + size * count > self.end:
            self._fail(f"{count} x {size} bytes at {self.off}")
        self.fmt.append(f"{count}{fmt}")
        self.off += size * count
        i, self.n = self.n, self.n + count
        return i

    def _length(self) -> int:
        """A uint32 length (string or sequence), unpacked and checked on replay."""
        self._skip_to(4)
        if self.off + 4 > self.end:
            self._fail(f"length at {self.off}")
        n = struct.unpack_from(self.order + "I", self.data, self.off)[0]
        self.checks.append((self._take("I", 1, 4), n))
        return n

    def _string(self) -> str:
        n = self._length()
        if n == 0 or self.off + n > self.end:
            self._fail(f"string of {n} bytes at {self.off}")
        self.fmt.append(f"{n - 1}sx")
        self.off += n
        i, self.n = self.n, self.n + 1
        return f"v[{i}].decode()"

    def fields(self, fields: tuple[Leaf, ...]) -> list[str]:
        return [self.field(f) for f in fields]

    def field(self, f: Leaf) -> str:
        if f.code == _PRIM:
            self._skip_to(f.size)
            i = self._take(f.fmt, f.count, f.size)
            return f"v[{i}]" if f.count == 1 else f"v[{i}:{i + f.count}]"
        if f.code == _STR:
            return self._string()
        if f.code == _ARR_STR:
            return _tuple([self._string() for _ in range(f.count)])
        n = self._length()
        if f.code == _SEQ_PRIM:
            if not n:
                return "()"
            self._skip_to(f.size)
            i = self._take(f.fmt, n, f.size)
            return f"v[{i}:{i + n}]"
        if n > self.end:             # every element takes at least one byte
            self._fail(f"sequence of {n} elements at {self.off}")
        if f.code == _SEQ_STR:
            return _tuple([self._string() for _ in range(n)])
        return _tuple([_tuple(self.fields(f.inner)) for _ in range(n)])
