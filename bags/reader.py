"""Read bags written by :mod:`bags.writer` (or any ROS 2 MCAP), including damaged ones.

:class:`BagReader` first scans the file record by record (CRCs checked).  A complete file
ends with a footer; a truncated or damaged one (a run killed with SIGKILL, a full disk, a
partial copy) yields the messages of every chunk that was completely written before the
damage, and :attr:`BagSummary.error` says where and why reading stopped.  :func:`recover`
rewrites that readable prefix into a valid bag.  Every failure is a :class:`BagFormatError`
with a one-line message naming the file and the offset.
"""

from __future__ import annotations

import io
import mmap
import os
import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, NamedTuple, Optional, Union

from mcap.reader import make_reader
from mcap.records import Channel, Footer, Metadata, Schema

from bags.errors import BagFormatError
from bags.writer import BagWriter

MAGIC = b"\x89MCAP0\r\n"


class BagMessage(NamedTuple):
    """One recorded message: topic, type, log/publish time (ns, simulation time), CDR bytes."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass(frozen=True)
class TopicSummary:
    """Per-topic statistics of a bag."""

    name: str
    type_name: str
    count: int
    first_ns: Optional[int]
    last_ns: Optional[int]
    offered_qos: str
    schema_text: str

    @property
    def rate_hz(self) -> float:
        """Mean message rate (Hz) between the first and last message; 0 if fewer than two."""
        if self.count < 2 or self.first_ns is None or self.last_ns in (None, self.first_ns):
            return 0.0
        return (self.count - 1) / ((self.last_ns - self.first_ns) * 1e-9)  # type: ignore


@dataclass(frozen=True)
class BagSummary:
    """What a scan of a bag found.

    Attributes
    ----------
    complete : bool
        The file ends with a valid footer (it was closed properly).
    error : str or None
        Why reading stopped early (truncation/corruption, with offset), None if it did not.
    """

    path: Path
    size_bytes: int
    profile: str
    library: str
    topics: tuple[TopicSummary, ...]
    message_count: int
    start_ns: Optional[int]
    end_ns: Optional[int]
    chunk_count: int
    compression: str
    complete: bool
    error: Optional[str]
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    @property
    def duration_ns(self) -> int:
        """Time between the first and the last message (ns)."""
        return 0 if self.start_ns is None or self.end_ns is None else self.end_ns - self.start_ns

    def topic(self, name: str) -> TopicSummary:
        """Summary of one topic (KeyError-free lookup raises BagFormatError)."""
        for t in self.topics:
            if t.name == name:
                return t
        raise BagFormatError(f"{self.path}: no topic {name}")


@dataclass(frozen=True)
class HeaderStamps:
    """What :meth:`BagReader.header_stamps` read: the summary, the header stamps (ns, file
    order) of each stamped topic that has messages, the bytes of the topics asked for."""

    summary: BagSummary
    stamps: dict[str, list[int]]
    data: dict[str, list[bytes]]


class _Scan:
    """Result of one sequential pass over the file."""

    def __init__(self) -> None:
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.metadata: dict[str, dict[str, str]] = {}
        self.profile = ""
        self.library = ""
        self.chunks = 0
        self.compression = ""
        self.footer = False
        self.error: Optional[str] = None


def _open(path: Path) -> BinaryIO:
    try:
        f = open(path, "rb")
    except OSError as exc:
        raise BagFormatError(f"cannot open bag {path}: {exc.strerror}") from None
    if f.read(len(MAGIC)) != MAGIC:
        f.close()
        raise BagFormatError(f"{path}: not an MCAP file (bad magic at offset 0)")
    f.seek(0)
    return f


class _Msg(NamedTuple):
    """A message record as the scan yields it (the fields of mcap's ``Message`` that are read)."""

    channel_id: int
    log_time: int
    publish_time: int
    data: bytes


#: MCAP record opcodes the scan reads (the others -- indexes, statistics, summary offsets,
#: attachments, data end -- are skipped by their length)
_HEADER, _FOOTER, _SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _METADATA = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x0C
_RECORD = struct.Struct("<BQ")                 # opcode, record length
_MESSAGE_FIELDS = struct.Struct("<HIQQ")      # channel id, sequence, log time, publish time
_CHUNK_FIELDS = struct.Struct("<QQQII")       # start, end, uncompressed size, crc, compression length


class _Damaged(Exception):
    """A record that cannot be read: ``args`` = (why, offset of the record)."""


def _parse(opcode: int, body: memoryview) -> object:
    """One non-message record through mcap's own parser."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Header
    kind = {_HEADER: Header, _FOOTER: Footer, _SCHEMA: Schema, _CHANNEL: Channel, _METADATA: Metadata}[opcode]
    return kind.read(ReadDataStream(io.BytesIO(body)))


def _chunk_records(body: memoryview) -> tuple[str, bytes]:
    """The compression and the decompressed, CRC-checked records of a Chunk record's ``body``."""
    if len(body) < _CHUNK_FIELDS.size:
        raise ValueError("truncated chunk")
    _, _, size, crc, clen = _CHUNK_FIELDS.unpack_from(body, 0)
    at = _CHUNK_FIELDS.size
    compression = bytes(body[at:at + clen]).decode("utf-8", "replace")
    at += clen
    if len(body) < at + 8:
        raise ValueError("truncated chunk")
    (n,) = struct.unpack_from("<Q", body, at)
    data = body[at + 8:at + 8 + n]
    if len(data) != n:
        raise ValueError("truncated chunk")
    if compression == "zstd":
        import zstandard
        raw = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    elif compression == "lz4":
        import lz4.frame
        raw = lz4.frame.decompress(data)
    elif compression == "":
        raw = bytes(data)
    else:
        raise ValueError(f"unknown chunk compression {compression!r}")
    if crc and zlib.crc32(raw) != crc:
        raise ValueError(f"chunk CRC mismatch (expected {crc:#010x}, got {zlib.crc32(raw):#010x})")
    return compression, raw


def _walk(buf, start: int, end: int, scan: _Scan, chunk: bool) -> Iterator[_Msg]:
    """The records of ``buf[start:end]`` (a file's data section, or a chunk's records):
    messages yielded, the rest filled into ``scan``; a record that does not fit or cannot be
    parsed raises :class:`_Damaged` with its offset in ``buf``.  Stops after the footer."""
    head, fields = _RECORD.unpack_from, _MESSAGE_FIELDS.unpack_from
    channels = scan.channels
    at = start
    while at < end:
        if end - at < _RECORD.size:
            raise _Damaged("truncated record", at)
        opcode, length = head(buf, at)
        body_at = at + _RECORD.size
        if length > end - body_at:
            raise _Damaged("truncated record", at)
        nxt = body_at + length
        if opcode == _MESSAGE:
            if length < _MESSAGE_FIELDS.size:
                raise _Damaged("message record too short", at)
            cid, _, log_time, publish_time = fields(buf, body_at)
            if cid in channels:           # a message before its channel cannot be attributed: skipped
                yield _Msg(cid, log_time, publish_time, bytes(buf[body_at + _MESSAGE_FIELDS.size:nxt]))
        elif opcode == _CHUNK and not chunk:
            try:
                compression, raw = _chunk_records(memoryview(buf)[body_at:nxt])
                # a chunk's messages count only once all of it is read: a damaged one yields none
                messages = list(_walk(raw, 0, len(raw), scan, chunk=True))
            except _Damaged as exc:
                raise _Damaged(f"in a chunk: {exc.args[0]}", at) from None
            except Exception as exc:  # noqa: BLE001  corrupt compressed data, bad CRC
                raise _Damaged(f"{type(exc).__name__}: {exc}".rstrip(": "), at) from None
            scan.chunks += 1
            scan.compression = compression
            yield from messages
        elif opcode in (_HEADER, _FOOTER, _SCHEMA, _CHANNEL, _METADATA):
            try:
                rec = _parse(opcode, memoryview(buf)[body_at:nxt])
            except Exception as exc:  # noqa: BLE001  a field that runs past its record
                raise _Damaged(f"bad record (opcode {opcode:#04x}): {type(exc).__name__}", at) from None
            if isinstance(rec, Schema):
                scan.schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Metadata):
                scan.metadata[rec.name] = dict(rec.metadata)
            elif isinstance(rec, Footer):
                if bytes(buf[nxt:nxt + len(MAGIC)]) != MAGIC:    # the file's closing magic
                    raise _Damaged("no closing magic after the footer", nxt)
                scan.footer = True
                return
            else:
                scan.profile, scan.library = rec.profile, rec.library
        at = nxt


def _records(path: Path, scan: _Scan, with_messages: bool = True) -> Iterator[_Msg]:
    """Yield messages of ``path`` in file order, filling ``scan``; stop cleanly on damage.

    The records are walked with :mod:`struct` over a memory map of the file (mcap's stream
    reader builds an object per message and per message-index entry: ~25 µs a message, about
    a second for a 41.5 s integrated run); a chunk's messages are yielded only once the whole
    chunk has been read (decompressed, its CRC checked, every record parsed), so a damaged
    file yields the messages of its complete chunks."""
    f = _open(path)
    try:
        size = os.fstat(f.fileno()).st_size
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
        try:
            walk = _walk(buf, len(MAGIC), size, scan, chunk=False)
            try:
                yield from walk
            except _Damaged as exc:
                scan.error = f"{path}: unreadable from offset {exc.args[1]} ({exc.args[0]})"
            finally:
                walk.close()
        finally:
            try:
                buf.close()
            except BufferError:
                # a view of the map is still alive (a frame of the walk kept by a traceback, say):
                # the map is unmapped when the last view goes; what was read stands
                pass
    finally:
        f.close()


def _describe(path: Path, offset: int, exc: BaseException) -> str:
    what = type(exc).__name__
    detail = str(exc).splitlines()[0] if str(exc) else ""
    return f"{path}: unreadable from offset {offset} ({what}{': ' + detail if detail else ''})"


class BagReader:
    """Read a bag: :meth:`summary`, :meth:`messages`.

    Parameters
    ----------
    path : str or Path
        The ``.mcap`` file.
    """

    def __init__(self, path: Union[str, Path]) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise BagFormatError(f"no such bag file: {self.path}")
        self._summary: Optional[BagSummary] = None

    def summary(self) -> BagSummary:
        """Scan the whole file once (cached) and return its :class:`BagSummary`."""
        if self._summary is None:
            self._scan()
        return self._summary  # type: ignore[return-value]

    def header_stamps(self, stamp_offset: Callable[[str], Optional[int]],
                      keep: Iterable[str] = ()) -> "HeaderStamps":
        """One pass over the file: its :meth:`summary` (cached), the header stamp (ns) of every
        message of a topic whose type ``stamp_offset(type_name)`` gives the stamp's byte offset
        for (in the CDR data: :func:`bags.recording.stamp_offset`), in file order, and the bytes
        of the messages of the ``keep`` topics.  Reads no message beyond its stamp otherwise."""
        return self._scan(stamp_offset, frozenset(keep))

    def _scan(self, stamp_offset: Optional[Callable[[str], Optional[int]]] = None,
              keep: frozenset = frozenset()) -> "HeaderStamps":
        scan = _Scan()
        counts: dict[int, int] = {}
        first: dict[int, int] = {}
        last: dict[int, int] = {}
        offsets: dict[int, Optional[int]] = {}     # channel id -> stamp offset (None: no stamp)
        stamps: dict[int, list[int]] = {}
        kept: dict[int, list[bytes]] = {}
        time_le, time_be = struct.Struct("<iI").unpack_from, struct.Struct(">iI").unpack_from
        for msg in _records(self.path, scan, with_messages=True):
            cid, t = msg.channel_id, msg.log_time
            n = counts.get(cid)
            if n is None:
                counts[cid], first[cid], last[cid] = 1, t, t
                ch = scan.channels[cid]
                schema = scan.schemas.get(ch.schema_id)
                offsets[cid] = stamp_offset(schema.name) if stamp_offset and schema else None
                if offsets[cid]:
                    stamps[cid] = []
                if ch.topic in keep:
                    kept[cid] = []
            else:
                counts[cid] = n + 1
                if t < first[cid]:
                    first[cid] = t
                if t > last[cid]:
                    last[cid] = t
            off = offsets[cid]
            if off:
                data = msg.data
                if len(data) >= off + 8 and not (off == 8 and not any(data[4:8])):
                    sec, nsec = (time_le if data[1] == 1 else time_be)(data, off)
                    stamps[cid].append(sec * 1_000_000_000 + nsec)
                else:            # too short for a stamp (or an empty array): stamp 0, as the recorder
                    stamps[cid].append(0)
            if cid in kept:
                kept[cid].append(msg.data)
        topics = []
        for cid, ch in sorted(scan.channels.items()):
            schema = scan.schemas.get(ch.schema_id)
            topics.append(TopicSummary(
                ch.topic, schema.name if schema else "", counts.get(cid, 0), first.get(cid),
                last.get(cid), ch.metadata.get("offered_qos_profiles", ""),
                schema.data.decode("utf-8", "replace") if schema else ""))
        error = scan.error
        if error is None and not scan.footer:
            error = f"{self.path}: ends without an MCAP footer"
        if self._summary is None:
            self._summary = BagSummary(
                self.path, self.path.stat().st_size, scan.profile, scan.library, tuple(topics),
                sum(counts.values()), min(first.values()) if first else None,
                max(last.values()) if last else None, scan.chunks, scan.compression,
                scan.footer and scan.error is None, error, scan.metadata)
        name = lambda cid: scan.channels[cid].topic  # noqa: E731
        return HeaderStamps(self._summary, {name(c): v for c, v in stamps.items()},
                            {name(c): v for c, v in kept.items()})

    def messages(self, topics: Optional[Iterable[str]] = None,
                 start_ns: Optional[int] = None, end_ns: Optional[int] = None
                 ) -> Iterator[BagMessage]:
        """Messages in log-time order (ties in file order), optionally filtered.

        ``start_ns`` is inclusive, ``end_ns`` exclusive (simulation time, ns).
        """
        summary = self.summary()
        wanted = None if topics is None else set(topics)
        if wanted is not None:
            known = {t.name for t in summary.topics}
            unknown = sorted(wanted - known)
            if unknown:
                raise BagFormatError(f"{self.path}: no topic {', '.join(unknown)} in bag")
        if summary.complete:
            yield from self._indexed(wanted, start_ns, end_ns)
            return
        scan = _Scan()
        found = []
        for i, msg in enumerate(_records(self.path, scan, with_messages=True)):
            found.append((msg.log_time, i, msg))
        for _, _, msg in sorted(found, key=lambda x: (x[0], x[1])):
            out = self._wrap(msg, scan.channels, scan.schemas)
            if self._keep(out, wanted, start_ns, end_ns):
                yield out

    def _indexed(self, wanted: Optional[set[str]], start_ns: Optional[int],
                 end_ns: Optional[int]) -> Iterator[BagMessage]:
        f = _open(self.path)
        try:
            reader = make_reader(f)
            try:
                for schema, channel, msg in reader.iter_messages(
                        topics=None if wanted is None else sorted(wanted),
                        log_time_order=True):
                    if (start_ns is not None and msg.log_time < start_ns) or \
                            (end_ns is not None and msg.log_time >= end_ns):
                        continue  # filtered here: mcap's time-range keywords vary by version
                    yield BagMessage(channel.topic, schema.name if schema else "",
                                     msg.log_time, msg.publish_time, msg.data)
            except Exception as exc:  # noqa: BLE001  damage the scan did not see
                raise BagFormatError(_describe(self.path, f.tell(), exc)) from None
        finally:
            f.close()

    @staticmethod
    def _wrap(msg: _Msg, channels: dict[int, Channel], schemas: dict[int, Schema]
              ) -> BagMessage:
        ch = channels[msg.channel_id]
        schema = schemas.get(ch.schema_id)
        return BagMessage(ch.topic, schema.name if schema else "", msg.log_time,
                          msg.publish_time, msg.data)

    @staticmethod
    def _keep(m: BagMessage, wanted: Optional[set[str]], start_ns: Optional[int],
              end_ns: Optional[int]) -> bool:
        return ((wanted is None or m.topic in wanted)
                and (start_ns is None or m.log_time_ns >= start_ns)
                and (end_ns is None or m.log_time_ns < end_ns))


def recover(src: Union[str, Path], dst: Union[str, Path]) -> BagSummary:
    """Rewrite the readable prefix of ``src`` into a complete bag ``dst``; return its summary.

    Channels, schemas (text as recorded) and QoS metadata are kept; messages keep their
    log and publish times.
    """
    src, dst = Path(src), Path(dst)
    if src.resolve() == dst.resolve():
        raise BagFormatError(f"{src}: recover needs a different output file")
    scan = _Scan()
    writer: Optional[BagWriter] = None
    ids: dict[int, int] = {}
    try:
        writer = BagWriter(dst)
        for msg in _records(src, scan, with_messages=True):
            if msg.channel_id not in ids:
                ch = scan.channels[msg.channel_id]
                schema = scan.schemas.get(ch.schema_id)
                if schema is None:
                    continue
                ids[msg.channel_id] = writer.add_topic(
                    ch.topic, schema.name, _qos_list(ch),
                    schema_text=schema.data.decode("utf-8"))
            writer.write(ids[msg.channel_id], msg.log_time, msg.data, msg.publish_time)
            if writer.pending_chunk_bytes >= 4 << 20:
                writer.end_chunk()
        for cid, ch in sorted(scan.channels.items()):  # channels that had no message yet
            schema = scan.schemas.get(ch.schema_id)
            if cid not in ids and schema is not None:
                writer.add_topic(ch.topic, schema.name, _qos_list(ch),
                                 schema_text=schema.data.decode("utf-8"))
    finally:
        if writer is not None:
            writer.close()
    return BagReader(dst).summary()


def _qos_list(ch: Channel) -> list[dict[str, object]]:
    import yaml
    try:
        items = yaml.safe_load(ch.metadata.get("offered_qos_profiles", "") or "[]")
    except yaml.YAMLError:
        return []
    return items if isinstance(items, list) else []
