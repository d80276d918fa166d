"""A node process's stream to the bag writer: the one outbound path across processes.

In a multi-process run (``loading_run`` without ``--in-process``) the bag's writer is a child
process of the launcher (:mod:`bags.recording_process`).  Without streams it gets every message
of the run through a DDS subscription in the launcher: one more reader for every publish to
serve, and an executor wake-up, a take and a pipe write in the launcher for every message.
With a stream, each node process connects to the writer (a Unix socket; its path in the
environment variable :data:`ENV`) and its :class:`~msgs_py.ros.outlets.Outlets` hand the bytes
they publish to :class:`BagStream`: one socket write per publish call (a tick), nothing held,
so a node that dies has lost nothing it published.  A volatile topic only the bag wanted is then
not handed to DDS at all (:class:`~msgs_py.ros.outlets.Outlets`).

A stream takes the topics the topic table gives to its node alone, volatile ones (the rule of
:meth:`bags.recorder.Recorder.connect_local`): ``/diagnostics`` (any node) and latched topics
stay on DDS.  If the writer goes away the stream says so once on stderr and hands its topics
back to DDS; the node goes on.

Who can connect (docs/safety.md, "Security"): the socket is a file in a directory of its own
made with mode 0700 (:func:`new_address`), so only its owner (and root) can reach it — an
abstract-namespace socket has no file permissions at all (unix(7)) — and the writer asks the
kernel who the peer is (``SO_PEERCRED``, :func:`peer_refusal`) and refuses a process of
another uid.  Neither end unpickles anything: the frames are plain fields (below), each
checked as it is read (:class:`FrameReader`), and a malformed one ends its stream with a
:class:`~msgs_py.errors.StreamFrameError` that names what was wrong.

Frames (little-endian), each a 1-byte kind, a ``u32`` body length and the body, where a *str*
is a ``u16`` byte length and UTF-8 text and a *topic* is a str name, a str type
(``pkg/msg/Type``), a ``u8`` count of QoS profiles and per profile ``u32`` depth,
``u8`` reliable, ``u8`` transient-local:

* ``S`` (a node's stream, its first frame and only once): str node name, ``u16`` count, topics
  — each must be in the topic table (:data:`msgs_py.topics.TOPICS`) with its type and owned by
  that node;
* ``T`` (the recorder's pipe, :class:`bags.recording_process.SessionProcess`): one topic;
* ``M``: ``u32`` count *n*, *n* ``u16`` topic indices (the order the source declared its topics
  in), *n* ``u32`` payload lengths, then the *n* payloads (CDR, as published) back to back:
  the lengths must fill the frame exactly;
* ``L`` (losses, real time only): ``u16`` count *n*, then *n* pairs of ``u16`` topic index and
  ``u64`` messages of that topic the source could not hand to the writer since it began (a
  running total: the newest ``L`` frame of a source replaces its earlier ones).

**Lockstep never drops, real time counts.**  In a lockstep run (the default,
:data:`MODE_ENV` unset or ``lockstep``) a write blocks until the writer has read the bytes: a
writer that falls behind fills the socket's buffer and then holds the node's publish call, so
the graph runs at the writer's pace and nothing is lost.  In a real-time run
(:data:`MODE_ENV` = ``realtime``) a node may not wait for the recorder: the socket is
non-blocking, at most :data:`MAX_PENDING_BYTES` wait in the node beyond the kernel's buffer,
and a publish call's frame that does not fit is not recorded — whole frames only, so the
framing stays intact — and counted per topic; the running totals follow in an ``L`` frame as
soon as there is room (and at the stream's close, which waits), and the writer writes them into
the bag (``recording_losses`` metadata, :mod:`bags.recording`).

A message's stamps are not in the frame: the writer takes them from the CDR header, as the bag's
log time always was, so a frame cannot claim a time its message does not carry.
"""
from __future__ import annotations

import errno
from collections import deque
from itertools import accumulate
import os
import socket
import stat
import struct
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from typing import Any, Optional

from msgs_py.errors import StreamFrameError
from msgs_py.topics import TOPICS, Qos, TopicSpec

#: The environment variable with the writer's stream socket path (set by the launcher for its
#: children and for the writer).
ENV = "REVOLT_BAG_STREAM"
#: The environment variable with the run's pacing, ``lockstep`` (default: a slow writer holds the
#: graph, nothing is dropped) or ``realtime`` (a node never waits for the writer: what it
#: cannot take is counted, see the module docstring).
MODE_ENV = "REVOLT_BAG_STREAM_MODE"
MODES = ("lockstep", "realtime")

KIND_STREAM, KIND_TOPIC, KIND_MSGS, KIND_LOSSES = b"S", b"T", b"M", b"L"
_KIND_NAMES = {KIND_STREAM: "stream", KIND_TOPIC: "topic", KIND_MSGS: "msgs", KIND_LOSSES: "losses"}
_LOSS = struct.Struct("<HQ")          # topic index, messages lost so far
_FRAME = struct.Struct("<cI")         # kind, body length
_COUNT16 = struct.Struct("<H")
_COUNT32 = struct.Struct("<I")
_MSG_HEADER = 6                       # bytes per message before the payloads: u16 index, u32 length
_QOS = struct.Struct("<IBB")          # depth, reliable, transient-local

#: Bounds every frame read is checked against (a length beyond them is an error, not a wait
#: for that many bytes): a frame's body (a batch of the recorder's pipe is at most
#: SessionProcess.BATCH messages of a few kB), one message, a name, the topics and QoS
#: profiles one source may declare, the messages of one frame.
MAX_FRAME_BYTES = 64 << 20
MAX_MESSAGE_BYTES = 16 << 20
MAX_NAME_BYTES = 255
MAX_TOPICS = 1024
MAX_MESSAGES = 1 << 16                # per M frame
MAX_QOS = 16

#: Real time: the bytes a node's stream holds beyond the kernel's socket buffer (a few hundred
#: ticks of a node) before it drops a publish call's frame (counted).
MAX_PENDING_BYTES = 1 << 20


def stream_mode(environ: Optional[Mapping[str, str]] = None) -> str:
    """The run's pacing from :data:`MODE_ENV` (``lockstep`` when unset); a bad value is an error
    naming the variable."""
    mode = (os.environ if environ is None else environ).get(MODE_ENV) or "lockstep"
    if mode not in MODES:
        raise ValueError(f"{MODE_ENV}={mode!r}: must be one of {', '.join(MODES)}")
    return mode

#: The socket's file name in its private directory.
SOCKET_NAME = "bag.sock"
#: sun_path's size on Linux (unix(7)): 108 bytes with the terminating NUL.
MAX_SOCKET_PATH = 107


# -- frames -----------------------------------------------------------------------------------
def _str(text: str, what: str) -> bytes:
    raw = text.encode("utf-8")
    if len(raw) > MAX_NAME_BYTES:
        raise StreamFrameError(f"{what} {text[:40]!r}... is {len(raw)} bytes (at most {MAX_NAME_BYTES})")
    return _COUNT16.pack(len(raw)) + raw


def _qos_fields(q: Any) -> tuple[int, bool, bool]:
    """(depth, reliable, transient_local) of a :class:`~msgs_py.topics.Qos` or of a rosbag2
    ``offered_qos_profiles`` entry (a dict)."""
    if isinstance(q, Qos):
        return q.depth, q.reliable, q.transient_local
    if isinstance(q, Mapping):
        return (int(q.get("depth", 10)), q.get("reliability", "reliable") == "reliable",
                q.get("durability", "volatile") == "transient_local")
    raise StreamFrameError(f"a QoS profile must be a Qos or a rosbag2 profile dict, not {type(q).__name__}")


def _topic_fields(name: str, type_name: str, qos: Sequence[Any]) -> bytes:
    qos = list(qos)
    if len(qos) > MAX_QOS:
        raise StreamFrameError(f"topic {name}: {len(qos)} QoS profiles (at most {MAX_QOS})")
    parts = [_str(name, "topic name"), _str(type_name, f"topic {name}: type name"), bytes([len(qos)])]
    for q in qos:
        depth, reliable, transient_local = _qos_fields(q)
        if not 0 <= depth <= 0xFFFFFFFF:
            raise StreamFrameError(f"topic {name}: QoS depth {depth} outside 0..2^32-1")
        parts.append(_QOS.pack(depth, bool(reliable), bool(transient_local)))
    return b"".join(parts)


def _frame(kind: bytes, body: bytes) -> bytes:
    return _FRAME.pack(kind, len(body)) + body


def encode_topic(name: str, type_name: str, qos: Sequence[Any] = ()) -> bytes:
    """A ``T`` frame: one topic; its index is the number of topics the source declared before."""
    return _frame(KIND_TOPIC, _topic_fields(name, type_name, qos))


def encode_stream(node: str, topics: Sequence[tuple[str, str, Sequence[Any]]]) -> bytes:
    """An ``S`` frame: a node's stream and its ``(name, type_name, qos)`` topics (indices 0, 1, …)."""
    if len(topics) > MAX_TOPICS:
        raise StreamFrameError(f"node {node}: {len(topics)} topics (at most {MAX_TOPICS})")
    return _frame(KIND_STREAM, b"".join([_str(node, "node name"), _COUNT16.pack(len(topics))]
                                        + [_topic_fields(*t) for t in topics]))


def encode_msgs(batch: Sequence[tuple[int, bytes]]) -> bytes:
    """``M`` frames of ``(topic index, payload)`` pairs: one, or more where one would exceed
    :data:`MAX_FRAME_BYTES`.  No Python loop per message (the sinks' tuples unzipped, the
    headers packed by one struct call): close to the pickle it replaced (``python -m bench.frames``)."""
    if not batch:
        return _frame(KIND_MSGS, _COUNT32.pack(0))
    n = len(batch)
    idxs, datas = zip(*batch)
    lens = [*map(len, datas)]
    if max(lens) > MAX_MESSAGE_BYTES:
        k = lens.index(max(lens))
        raise StreamFrameError(f"a message of topic index {idxs[k]} is {lens[k]} bytes (at most {MAX_MESSAGE_BYTES})")
    size = _COUNT32.size + _MSG_HEADER * n + sum(lens)
    if size > MAX_FRAME_BYTES or n > MAX_MESSAGES:
        return encode_msgs(batch[:n // 2]) + encode_msgs(batch[n // 2:])
    return b"".join((_FRAME.pack(KIND_MSGS, size), struct.pack(f"<I{n}H{n}I", n, *idxs, *lens)) + datas)


def encode_losses(lost: Mapping[int, int]) -> bytes:
    """An ``L`` frame: topic index -> messages of it not handed to the writer so far."""
    items = sorted((i, n) for i, n in lost.items() if n)
    if len(items) > MAX_TOPICS:
        raise StreamFrameError(f"losses of {len(items)} topics (at most {MAX_TOPICS})")
    return _frame(KIND_LOSSES, _COUNT16.pack(len(items)) + b"".join(_LOSS.pack(i, n) for i, n in items))


class FrameReader:
    """The frames of one byte stream (a pipe or a socket), read as they arrive (non-blocking)
    and checked field by field.

    ``kinds``: the frame kinds this source may send (a node's stream ``S`` then ``M``, the
    recorder's pipe ``T`` and ``M``; both may send ``L``).  ``known``: the topics a stream may declare (name ->
    spec; default the topic table), each with its type and owned by the node; None: any
    (the recorder's pipe declares what it discovered on the graph).

    :meth:`read_all` returns the complete, valid frames as ``("stream", node, [(name,
    type_name, [Qos …]) …])``, ``("topic", name, type_name, [Qos …])``, ``("msgs", [(name,
    payload) …])`` and ``("losses", {name: lost so far})``.  A frame that is not valid is not returned; it and everything after it on
    the source are dropped, :attr:`error` says what was wrong and :attr:`eof` is set (the
    framing is lost: a stream is not resynchronised)."""

    def __init__(self, fd: int, name: str, kinds: bytes = KIND_STREAM + KIND_MSGS + KIND_LOSSES,
                 known: Optional[Mapping[str, TopicSpec]] = TOPICS) -> None:
        self.fd, self.name = fd, name
        self.buf = bytearray()
        self.eof = False
        self.error: Optional[str] = None
        self.last_stamp = 0         # ns, the newest stamp its frames carried (the writer's merge)
        self.kinds = kinds
        self.known = known
        self.topics: list[str] = []          # the topics the source declared, by index
        self.node: Optional[str] = None      # the node of a stream (its S frame)
        self.losses: dict[str, int] = {}     # topic -> messages the source could not send (its L frames)
        self._count = 0                      # valid frames read so far

    def read_all(self, size: int = 1 << 16, limit: Optional[int] = None) -> list:
        """The complete frames the stream holds now (non-blocking reads until it has no more, or
        until ``limit`` bytes were read: the rest waits in the pipe or socket, whose writer then
        waits in turn); sets :attr:`eof` at its end (and :attr:`error` if it ended inside a frame)."""
        if self.error is not None:
            return []
        got = 0
        while limit is None or got < limit:
            try:
                data = os.read(self.fd, size)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                data = b""          # a connection reset: as its end
            if not data:
                self.eof = True
                break
            self.buf += data
            got += len(data)
        frames, buf, at = [], self.buf, 0
        with memoryview(buf) as view:
            while len(buf) - at >= _FRAME.size:
                kind, n = _FRAME.unpack_from(buf, at)
                try:
                    if kind not in self.kinds:
                        what = _KIND_NAMES.get(kind)
                        raise StreamFrameError(f"a {what} frame, which this source may not send" if what else
                                               f"an unknown frame kind {kind!r} (not a bag stream)")
                    if n > MAX_FRAME_BYTES:
                        raise StreamFrameError(f"a {_KIND_NAMES[kind]} frame of {n} bytes (at most {MAX_FRAME_BYTES})")
                    if len(buf) - at - _FRAME.size < n:
                        break
                    # a copy of the body (a few kB a tick): nothing keeps a view of the buffer
                    frames.append(self._parse(kind, bytes(view[at + _FRAME.size:at + _FRAME.size + n])))
                except StreamFrameError as exc:
                    self._fail(f"frame {self._count + len(frames) + 1}: {exc}")
                    break
                at += _FRAME.size + n
        if self.error is None:
            del buf[:at]
            if self.eof and buf:
                self._fail(f"the stream ended inside a frame ({len(buf)} bytes of it)")
        if self.error is not None:
            buf.clear()          # what follows a bad frame is not read as frames
        self._count += len(frames)
        return frames

    def _fail(self, what: str) -> None:
        self.error = f"bag stream {self.label()}: {what}"
        self.eof = True

    def label(self) -> str:
        """The source's name for a diagnostic: the node of a stream once it said it."""
        return f"{self.name} of {self.node}" if self.node else self.name

    # -- parsing (every length checked against what is left of the body) --------------------
    def _parse(self, kind: bytes, body: bytes):
        if kind == KIND_MSGS:
            return ("msgs", self._msgs(body))
        if kind == KIND_LOSSES:
            return ("losses", self._losses(body))
        if kind == KIND_STREAM:
            if self.node is not None or self._count:
                raise StreamFrameError("a second stream frame (a stream says its node once, first)")
            node, at = _read_str(body, 0, "node name")
            if not node:
                raise StreamFrameError("an empty node name")
            (count,), at = _read(_COUNT16, body, at, "topic count")
            if count > MAX_TOPICS:
                raise StreamFrameError(f"{count} topics (at most {MAX_TOPICS})")
            topics = []
            for _ in range(count):
                topic, at = self._topic(body, at, node)
                topics.append(topic)
            _end(body, at)
            self.node = node
            self.topics = [t[0] for t in topics]
            return ("stream", node, topics)
        topic, at = self._topic(body, 0, None)
        _end(body, at)
        if len(self.topics) >= MAX_TOPICS:
            raise StreamFrameError(f"more than {MAX_TOPICS} topics")
        self.topics.append(topic[0])
        return ("topic",) + topic

    def _topic(self, body: bytes, at: int, node: Optional[str]):
        name, at = _read_str(body, at, "topic name")
        type_name, at = _read_str(body, at, f"topic {name}: type name")
        if not name.startswith("/"):
            raise StreamFrameError(f"topic name {name!r} is not absolute")
        if self.known is not None:
            spec = self.known.get(name)
            if spec is None:
                raise StreamFrameError(f"topic {name} is not one the recorder knows (msgs_py.topics)")
            if spec.type_name != type_name:
                raise StreamFrameError(f"topic {name} declared as {type_name}, the topic table says {spec.type_name}")
            if node is not None and spec.owner != node:
                raise StreamFrameError(f"topic {name} is published by {spec.owner}, not by node {node}")
        (count,), at = _read(_U8, body, at, f"topic {name}: QoS count")
        if count > MAX_QOS:
            raise StreamFrameError(f"topic {name}: {count} QoS profiles (at most {MAX_QOS})")
        qos = []
        for _ in range(count):
            (depth, reliable, transient_local), at = _read(_QOS, body, at, f"topic {name}: QoS profile")
            if reliable > 1 or transient_local > 1:
                raise StreamFrameError(f"topic {name}: QoS flags {reliable}, {transient_local} are not 0 or 1")
            qos.append(Qos(depth=depth, reliable=bool(reliable), transient_local=bool(transient_local)))
        return (name, type_name, qos), at

    def _losses(self, body: bytes) -> dict[str, int]:
        if self.node is None and KIND_STREAM in self.kinds:
            raise StreamFrameError("losses before the stream's stream frame (its node and topics)")
        (count,), at = _read(_COUNT16, body, 0, "loss count")
        lost = {}
        for _ in range(count):
            (index, n), at = _read(_LOSS, body, at, "a topic's losses")
            if index >= len(self.topics):
                raise StreamFrameError(f"losses of topic index {index}, but the source declared "
                                       f"{len(self.topics)} topic(s)")
            lost[self.topics[index]] = n
        _end(body, at)
        self.losses.update(lost)
        return lost

    def _msgs(self, body: bytes) -> list:
        if self.node is None and KIND_STREAM in self.kinds:
            raise StreamFrameError("messages before the stream's stream frame (its node and topics)")
        (count,), at = _read(_COUNT32, body, 0, "message count")
        start = at + _MSG_HEADER * count              # the first payload's offset
        if count > MAX_MESSAGES:
            raise StreamFrameError(f"{count} messages in one frame (at most {MAX_MESSAGES})")
        if start > len(body):
            raise StreamFrameError(f"a message count of {count} in {len(body)} bytes")
        heads = struct.unpack_from(f"<{count}H{count}I", body, at)
        topics, lens = self.topics, heads[count:]
        if sum(lens) != len(body) - start:         # payloads back to back: the lengths fill the frame
            ends = list(accumulate(lens, initial=start))
            k = next((k for k in range(count) if ends[k + 1] > len(body)), None)
            if k is None:
                raise StreamFrameError(f"{len(body) - ends[-1]} bytes after the frame's last field")
            raise StreamFrameError(f"message {k + 1} of {count}: a payload of {lens[k]} bytes, "
                                   f"{len(body) - ends[k]} left in the frame")
        out, at = [], start
        append = out.append
        try:
            for k in range(count):
                n = lens[k]
                append((topics[heads[k]], body[at:at + n]))
                at += n
        except IndexError:
            raise StreamFrameError(f"message {k + 1} of {count}: topic index {heads[k]}, but the source "
                                   f"declared {len(topics)} topic(s)") from None
        return out


_U8 = struct.Struct("<B")


def _read(st: struct.Struct, body: bytes, at: int, what: str):
    if len(body) - at < st.size:
        raise StreamFrameError(f"{what}: cut short ({len(body) - at} of {st.size} bytes)")
    return st.unpack_from(body, at), at + st.size


def _read_str(body: bytes, at: int, what: str) -> tuple[str, int]:
    (n,), at = _read(_COUNT16, body, at, f"{what}'s length")
    if n > MAX_NAME_BYTES:
        raise StreamFrameError(f"{what} of {n} bytes (at most {MAX_NAME_BYTES})")
    if len(body) - at < n:
        raise StreamFrameError(f"{what}: {n} bytes said, {len(body) - at} left in the frame")
    raw = bytes(body[at:at + n])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StreamFrameError(f"{what} is not UTF-8 ({raw[:40]!r}: {exc.reason} at byte {exc.start})") from None
    if not text.isprintable():
        raise StreamFrameError(f"{what} {text[:40]!r} has control characters")
    return text, at + n


def _end(body: bytes, at: int) -> None:
    if at != len(body):
        raise StreamFrameError(f"{len(body) - at} bytes after the frame's last field")


# -- the socket -------------------------------------------------------------------------------
def _socket_base() -> str:
    """Where private socket directories go: ``$XDG_RUNTIME_DIR`` if it is this user's own
    directory (0700 by the XDG spec), else the temp directory (``/tmp``)."""
    base = os.environ.get("XDG_RUNTIME_DIR")
    if base:
        try:
            st = os.stat(base)
            if stat.S_ISDIR(st.st_mode) and st.st_uid == os.geteuid() and not st.st_mode & 0o077:
                return base
        except OSError:
            pass
    return tempfile.gettempdir()


def new_address(base: Optional[str] = None) -> str:
    """A fresh stream socket path, ``<dir>/bag.sock`` in a new directory of its own made with
    mode 0700 (:func:`tempfile.mkdtemp`) under ``base`` (default: :func:`_socket_base`): only
    this user (and root) can reach the socket.  Remove it with :func:`remove_address`."""
    directory = tempfile.mkdtemp(prefix="revolt-bag-", dir=base or _socket_base())
    path = os.path.join(directory, SOCKET_NAME)
    if len(os.fsencode(path)) > MAX_SOCKET_PATH:
        os.rmdir(directory)
        raise OSError(errno.ENAMETOOLONG, f"bag stream socket path {path} is {len(os.fsencode(path))} bytes, "
                                          f"more than a Unix socket takes ({MAX_SOCKET_PATH}); give a shorter base")
    return path


def remove_address(address: str) -> None:
    """Remove the socket file at ``address`` and, if it is a directory of :func:`new_address`
    left empty, that directory (what is there; idempotent)."""
    for remove, path in ((os.unlink, address), (os.rmdir, os.path.dirname(address))):
        if remove is os.rmdir and not os.path.basename(path).startswith("revolt-bag-"):
            break
        try:
            remove(path)
        except FileNotFoundError:
            pass
        except OSError:
            break


def _check_private_dir(address: str) -> None:
    """The socket's directory is ours and nobody else's (mode 0700 or stricter): else anyone
    who may enter it could connect."""
    if address.startswith("@") or address.startswith("\0"):
        raise OSError(errno.EPERM, f"bag stream address {address} is in the abstract socket namespace, "
                                   f"which any local user can reach (unix(7)); use new_address()")
    directory = os.path.dirname(os.path.abspath(address))
    st = os.stat(directory)
    if st.st_uid != os.geteuid() or st.st_mode & 0o077:
        raise OSError(errno.EPERM, f"bag stream socket directory {directory} has mode "
                                   f"{stat.S_IMODE(st.st_mode):04o} and owner uid {st.st_uid}: it must be "
                                   f"this user's (uid {os.geteuid()}) with mode 0700, so no one else can connect")


def listen_socket(address: str) -> socket.socket:
    """The writer's listening socket on the path ``address`` (in a private directory, see
    :func:`new_address`)."""
    try:
        _check_private_dir(address)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot listen for bag streams on {address}: {exc.strerror}") from None
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.bind(address)
        os.chmod(address, 0o600)
        sock.listen(16)
    except OSError as exc:
        sock.close()
        raise OSError(exc.errno, f"cannot listen for bag streams on {address}: {exc.strerror}") from None
    return sock


_UCRED = struct.Struct("3i")     # struct ucred: pid, uid, gid (socket(7), SO_PEERCRED)


def peer_credentials(sock: socket.socket) -> tuple[int, int, int]:
    """(pid, uid, gid) of the process at the other end of a connected Unix socket, as the
    kernel recorded them at connect (``SO_PEERCRED``): not something the peer can claim."""
    return _UCRED.unpack(sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, _UCRED.size))


def peer_refusal(creds: tuple[int, int, int], uid: Optional[int] = None) -> Optional[str]:
    """Why a peer of credentials ``creds`` (:func:`peer_credentials`) may not stream into this
    run's bag, None if it may: it must run as the run's own uid ``uid`` (default this process'
    effective uid).  (Any process of that uid could as well write the bag file itself.)"""
    pid, peer_uid, gid = creds
    own = os.geteuid() if uid is None else uid
    if peer_uid != own:
        return f"pid {pid} runs as uid {peer_uid} (gid {gid}), not as this run's uid {own}"
    return None


def streamed_topics(outlets: Any) -> list[str]:
    """The topics of ``outlets`` a stream (or an in-process recorder) takes from its publish calls:
    volatile ones the topic table gives to the outlets' node alone."""
    return [name for name, spec in outlets.specs.items()
            if not spec.qos.transient_local and spec.owner == outlets.owner]


#: Real time: how long (wall s) a stream's close waits for the writer to take what the node still
#: holds (then counts the rest lost), and again for the last loss totals — within the launcher's
#: 5 s between asking a node to stop and killing it.
CLOSE_WAIT_S = 2.0

#: How long (wall s) a node started with :data:`ENV` set waits for the writer to listen
#: (:func:`connect_from_env`): the launcher starts the writer and the nodes at once, and on a
#: loaded machine a node can reach its connect before the writer has bound its socket (seen
#: with two runs starting together on 2 cores: "Connection refused", the node exited).
CONNECT_WAIT_S = 10.0


class BagStream:
    """The client end of a node's stream (see the module docstring).  ``connect_wait_s``: how
    long to retry a connection the writer refuses (it is not listening yet).  The writer's end
    must run as this process' uid (``SO_PEERCRED``), else nothing is sent.  ``realtime``: a
    publish call never waits for the writer; a frame that finds :data:`MAX_PENDING_BYTES`
    waiting is not recorded and counted in :attr:`lost` (per topic), which the writer gets in
    ``L`` frames.  Without it (lockstep) a write waits for the writer: nothing is dropped."""

    def __init__(self, address: str, connect_wait_s: float = 0.0, realtime: bool = False) -> None:
        self.address = address
        #: real time: never wait for the writer, count what it cannot take (module docstring)
        self.realtime = bool(realtime)
        deadline = time.monotonic() + connect_wait_s
        while True:
            self.sock: Optional[socket.socket] = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                self.sock.connect(address)
                break
            except OSError as exc:
                self.sock.close()
                self.sock = None
                if isinstance(exc, (ConnectionRefusedError, FileNotFoundError)) and time.monotonic() < deadline:
                    time.sleep(0.05)
                    continue
                waited = f" (for {connect_wait_s:g} s)" if connect_wait_s > 0.0 else ""
                raise OSError(exc.errno, f"cannot connect to the bag writer at {address}{waited}: "
                                         f"{exc.strerror}") from None
        refusal = peer_refusal(peer_credentials(self.sock))
        if refusal is not None:
            self.sock.close()
            self.sock = None
            raise OSError(errno.EPERM, f"the bag writer at {address} is not this user's: {refusal}")
        self._batch: list = []
        self._outlets: list = []
        self._topics: list[str] = []   # the stream's topics, by index (its S frame)
        self.sent = 0                  # messages written to the socket (real time: queued for it)
        #: real time: topic -> messages not recorded (their frame found the stream full)
        self.lost: dict[str, int] = {}
        self._lost_said = True         # the writer has the current totals (an L frame is queued)
        #: real time: the frames the socket has not taken yet, each [bytes, its messages' topic
        #: indices (None: an L frame)], the first one sent up to ``_head_at`` bytes
        self._pending: deque = deque()
        self._pending_bytes = 0
        self._head_at = 0
        if self.realtime:
            self.sock.setblocking(False)

    def attach(self, outlets: Any) -> list[str]:
        """Take :func:`streamed_topics` of ``outlets`` (one flush per publish call); returns them."""
        taken = streamed_topics(outlets)
        specs = outlets.specs
        self._topics = list(taken)
        self._write(encode_stream(outlets.owner, [(name, specs[name].type_name, [specs[name].qos]) for name in taken]))
        append = self._batch.append
        for index, name in enumerate(taken):
            outlets.connect(name, lambda data, i=index: append((i, data if type(data) is bytes else bytes(data))))
        outlets.add_flush(self.flush)
        self._outlets.append((outlets, taken))
        return taken

    def flush(self) -> None:
        """Write what the last publish call handed over."""
        batch = self._batch        # the list the sinks append to: sent, then emptied in place
        if batch:
            n = len(batch)
            if self.realtime:
                self._offer(batch)
            else:
                self._write(encode_msgs(batch))
                self.sent += n
            batch.clear()

    def _offer(self, batch: list) -> None:
        """Real time: queue the publish call's frame if it fits, else count its messages lost;
        then hand the socket what it takes now, never waiting."""
        if self.sock is None:
            return
        self._pump()
        frame = encode_msgs(batch)
        if self._pending_bytes + len(frame) > MAX_PENDING_BYTES:
            self._count_lost(index for index, _ in batch)
            return
        if not self._lost_said:
            self._queue(self._loss_frame(), None)
            self._lost_said = True
        self._queue(frame, [index for index, _ in batch])
        self.sent += len(batch)
        self._pump()

    def _count_lost(self, indices) -> None:
        topics, lost = self._topics, self.lost
        for index in indices:
            lost[topics[index]] = lost.get(topics[index], 0) + 1
        self._lost_said = False

    def _queue(self, frame: bytes, indices) -> None:
        self._pending.append((frame, indices))
        self._pending_bytes += len(frame)

    def _loss_frame(self) -> bytes:
        index = {name: i for i, name in enumerate(self._topics)}
        return encode_losses({index[t]: n for t, n in self.lost.items()})

    def _pump(self, deadline: Optional[float] = None) -> None:
        """Real time: write what the socket takes without waiting (until ``deadline``, a
        ``time.monotonic()``, waiting for it)."""
        import select
        pending = self._pending
        while pending and self.sock is not None:
            frame = pending[0][0]
            try:
                n = self.sock.send(memoryview(frame)[self._head_at:])
            except (BlockingIOError, InterruptedError):
                rest = None if deadline is None else deadline - time.monotonic()
                if rest is None or rest <= 0.0 or not select.select([], [self.sock], [], rest)[1]:
                    return
                continue
            except OSError as exc:
                self._broke(exc)
                return
            self._head_at += n
            if self._head_at == len(frame):
                pending.popleft()
                self._pending_bytes -= len(frame)
                self._head_at = 0

    def _close_realtime(self) -> None:
        """What waits here goes to the writer for up to :data:`CLOSE_WAIT_S`; frames it has not
        begun to take by then are counted lost; then the final loss totals (the frame under way
        is finished first, so the framing stays intact)."""
        self._pump(time.monotonic() + CLOSE_WAIT_S)
        if self.sock is None:
            return
        rest = list(self._pending)
        head = rest.pop(0) if rest and self._head_at else None
        for _, indices in rest:
            if indices is not None:
                self._count_lost(indices)
        tail = b"" if head is None else bytes(memoryview(head[0])[self._head_at:])
        self._pending.clear()
        self._pending_bytes = self._head_at = 0
        if self.lost:
            tail += self._loss_frame()
        if tail:
            self.sock.settimeout(CLOSE_WAIT_S)
            self._write(tail)

    def close(self) -> None:
        """Flush and end the stream (idempotent).  Real time: what waits here is sent, with the
        final loss totals (:meth:`_close_realtime`)."""
        if self.sock is None:
            return
        try:
            self.flush()
            if self.realtime and self.sock is not None:
                self._close_realtime()
        finally:
            if self.sock is not None:
                self.sock.close()
                self.sock = None

    def _write(self, data: bytes) -> None:
        if self.sock is None:
            return
        try:
            self.sock.sendall(data)
        except OSError as exc:
            self._broke(exc)

    def _broke(self, exc: OSError) -> None:
        if self.sock is not None:
            print(f"bag stream to {self.address} broke ({exc.strerror or exc}): the bag writer stopped; "
                  f"this node's topics go back to DDS", file=sys.stderr, flush=True)
            self.sock.close()
            self.sock = None
            for outlets, taken in self._outlets:
                for name in taken:
                    outlets.disconnect(name)
                outlets.remove_flush(self.flush)
            self._batch.clear()
            self._pending.clear()
            self._pending_bytes = self._head_at = 0


def connect_from_env(node: Any) -> Optional[BagStream]:
    """The node's stream if the launcher asked for one (:data:`ENV` set) and the node has
    :class:`~msgs_py.ros.outlets.Outlets`; None otherwise.  A writer that does not listen
    within :data:`CONNECT_WAIT_S` (it died: a killed recorder) is said once on stderr and the
    node goes on without a stream, its topics on DDS (the launcher's recorder subscribes to
    those of a node whose stream never attached)."""
    address = os.environ.get(ENV)
    outlets = getattr(node, "outlets", None)
    if not address or outlets is None:
        return None
    try:
        stream = BagStream(address, connect_wait_s=CONNECT_WAIT_S, realtime=stream_mode() == "realtime")
    except (OSError, ValueError) as exc:
        print(f"{exc}; this node's topics go to DDS", file=sys.stderr, flush=True)
        return None
    stream.attach(outlets)
    return stream
