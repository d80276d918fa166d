"""MCAP writer that lays files out the way rosbag2's MCAP storage plugin does.

* header profile ``ros2``; one schema per message type, encoding ``ros2msg``, with the full
  definition text (:mod:`bags.schema`); channels with message encoding ``cdr`` and metadata
  ``offered_qos_profiles`` (YAML list, rosbag2 metadata v9 keys) and ``topic_type_hash``;
* zstd-compressed chunks, message indexes, a summary with statistics, and a ``rosbag2``
  metadata record written at :meth:`BagWriter.close` with the one key jazzy's plugin writes,
  ``serialized_metadata`` = the bag's ``metadata.yaml`` content (BagMetadata v9, ``ros_distro``
  inside; humble's separate ``ROS_DISTRO`` key is gone since rosbag2 #1423).

YAML text (the QoS lists and the metadata) is emitted the way rosbag2's yaml-cpp emits it:
block style, sequences indented under their key, ``""`` for an empty string, ``~`` for the
empty ``custom_data``, no trailing newline, and no anchors or aliases (PyYAML would write
``&id001``/``*id001`` for the shared ``{sec: 0, nsec: 0}`` of a QoS profile; yaml-cpp never
does).

Chunks are cut only when the caller says so (:meth:`BagWriter.end_chunk`), so that chunk
boundaries depend on the data (simulation time), not on wall time, and every finished chunk
is flushed to the OS at once: a process killed with SIGKILL leaves all finished chunks
readable (:func:`bags.reader.recover`).
"""

from __future__ import annotations

import io
import os
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import yaml
from mcap.records import MessageIndex
from mcap.writer import CompressionType, IndexType, Writer

from bags.errors import BagWriteError
from bags.schema import MESSAGE_ENCODING, SCHEMA_ENCODING, ros2msg_schema
from msgs_py.errors import MsgDefError
from msgs_py.msgdef import type_hash
from msgs_py.topics import Qos

ROS_DISTRO = "jazzy"
ROSBAG2_METADATA_VERSION = 9
LIBRARY = "revolt-loading bags 0.1 (mcap-python)"
#: Writer chunk size passed to mcap: never reached, chunks are cut by :meth:`end_chunk`.
_NEVER = 1 << 62
#: Approximate bytes of a message record besides its data (opcode, length, header fields).
MESSAGE_OVERHEAD = 31


class _Rosbag2Dumper(yaml.SafeDumper):
    """PyYAML dumper that writes what yaml-cpp's ``YAML::Dump`` writes for rosbag2's nodes."""

    def ignore_aliases(self, data: Any) -> bool:
        return True  # yaml-cpp never writes anchors: a shared dict is written out each time

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        super().increase_indent(flow, False)  # "key:\n  - item", as yaml-cpp indents


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style='"' if value == "" else None)


def _represent_none(dumper: yaml.SafeDumper, value: None) -> yaml.Node:
    return dumper.represent_scalar("tag:yaml.org,2002:null", "~")


_Rosbag2Dumper.add_representer(str, _represent_str)
_Rosbag2Dumper.add_representer(type(None), _represent_none)


def rosbag2_yaml(data: Any) -> str:
    """``data`` as rosbag2 (yaml-cpp) writes YAML: see the module doc."""
    return yaml.dump(data, Dumper=_Rosbag2Dumper, sort_keys=False, default_flow_style=False,
                     allow_unicode=True, width=1 << 30).rstrip("\n")


def qos_yaml(profiles: Sequence[Union[Qos, dict[str, Any]]]) -> str:
    """``offered_qos_profiles`` text: a YAML list of rosbag2 (v9) QoS dicts."""
    items = [p.to_rosbag2() if isinstance(p, Qos) else dict(p) for p in profiles]
    return rosbag2_yaml(items) if items else ""


@dataclass
class ChannelInfo:
    """One channel of a bag being written: id, topic, type and bookkeeping."""

    id: int
    topic: str
    type_name: str
    qos: str
    type_hash: str
    count: int = 0
    first_ns: Optional[int] = None
    last_ns: Optional[int] = None


@dataclass
class _Totals:
    count: int = 0
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None
    chunk_bytes: int = 0
    chunk_messages: int = 0
    chunks: int = 0
    sequences: dict[int, int] = field(default_factory=dict)


class _FastMessages:
    """``mcap.writer.Writer.add_message`` for a chunked writer without its per-message objects:
    the same Message record bytes into the same chunk buffer, the same message index entry and
    the same statistics (mcap 1.x; ``tests/test_bag_files.py`` checks the file is byte for byte
    the library's).  The library's path builds a record object and writes six small pieces
    with a seek back per message (~5 µs; a recorded integrated run writes ~36 000), which the bag
    writer's process spends while the graph runs."""

    __slots__ = ("stats", "chunk")
    #: opcode, record length, channel id, sequence, log time, publish time (MCAP Message record)
    HEADER = struct.Struct("<BQHIQQ")
    OPCODE = 0x05
    FIXED = 22        # bytes of the record's fields before the data

    def __init__(self, stats, chunk) -> None:
        self.stats, self.chunk = stats, chunk

    @classmethod
    def of(cls, writer: Writer) -> "Optional[_FastMessages]":
        """The fast path for ``writer``, or None where its internals are not mcap 1.x's (the
        library's own ``add_message`` is then used)."""
        try:
            stats, chunk = writer._Writer__statistics, writer._Writer__chunk_builder
            fields = (stats.message_count, stats.message_start_time, stats.message_end_time,
                      stats.channel_message_counts, chunk.num_messages, chunk.message_start_time,
                      chunk.message_end_time, chunk.message_indices)
            buffer = chunk.record_writer._buffer
        except AttributeError:
            return None
        return cls(stats, chunk) if fields and isinstance(buffer, io.BytesIO) else None

    def add(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int) -> None:
        stats, chunk = self.stats, self.chunk
        # the file's and the chunk's time span (each starts at its first message)
        for span, first in ((stats, stats.message_count == 0), (chunk, chunk.num_messages == 0)):
            if first or log_time < span.message_start_time:
                span.message_start_time = log_time
            if log_time > span.message_end_time:
                span.message_end_time = log_time
        stats.channel_message_counts[channel_id] += 1
        stats.message_count += 1
        buffer = chunk.record_writer._buffer    # the builder makes a new one per chunk
        index = chunk.message_indices.get(channel_id)
        if not index:
            index = chunk.message_indices[channel_id] = MessageIndex(channel_id=channel_id, records=[])
        index.records.append((log_time, buffer.tell()))
        chunk.num_messages += 1
        buffer.write(self.HEADER.pack(self.OPCODE, self.FIXED + len(data), channel_id, sequence, log_time, publish_time))
        buffer.write(data)


def write_failure(path: Union[str, Path], exc: OSError) -> str:
    """The one line of a failed write of the bag at ``path``, naming the file and the error:
    ``RUN.mcap: cannot write the bag: [Errno 28] No space left on device (ENOSPC)``."""
    import errno as _errno
    what = exc.strerror or str(exc) or type(exc).__name__
    code = f"[Errno {exc.errno}] " if exc.errno else ""
    name = f" ({_errno.errorcode[exc.errno]})" if exc.errno in _errno.errorcode else ""
    return f"{path}: cannot write the bag: {code}{what}{name}"


class BagWriter:
    """Write a ROS 2 MCAP bag: ``add_topic`` -> ``write`` ... -> ``close``.

    Parameters
    ----------
    path : str or Path
        Output file; an existing file is replaced, parent directories are created.
    compression : str
        ``"zstd"`` (default, as rosbag2 ``--storage-preset-profile`` zstd), ``"lz4"`` or ``""``.
    """

    def __init__(self, path: Union[str, Path], compression: str = "zstd") -> None:
        self.path = Path(path)
        kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                 "": CompressionType.NONE}
        if compression not in kinds:
            raise BagWriteError(f"{self.path}: unknown compression {compression!r}")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file: Optional[io.BufferedWriter] = open(self.path, "wb")
        except OSError as exc:
            raise BagWriteError(f"cannot create bag {self.path}: {exc.strerror}") from None
        self._mcap = Writer(self._file, chunk_size=_NEVER, compression=kinds[compression],
                            index_types=IndexType.ALL, use_chunking=True, use_statistics=True,
                            enable_crcs=True)
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._file.flush()
        self._fast = _FastMessages.of(self._mcap)
        self._schemas: dict[str, int] = {}
        self.channels: dict[int, ChannelInfo] = {}
        self._by_topic: dict[str, int] = {}
        self._totals = _Totals()
        self._metadata: list[tuple[str, dict[str, str]]] = []   # written at close, after rosbag2's
        self.compression = compression

    # -- registration -------------------------------------------------------------------------

    def add_topic(self, topic: str, type_name: str,
                  qos: Sequence[Union[Qos, dict[str, Any]]] = (), *,
                  schema_text: Optional[str] = None) -> int:
        """Register ``topic`` of ``type_name`` (once) and return its channel id."""
        self._check_open()
        if topic in self._by_topic:
            ch = self.channels[self._by_topic[topic]]
            if ch.type_name != type_name:
                raise BagWriteError(f"{self.path}: topic {topic} already recorded as "
                                    f"{ch.type_name}, not {type_name}")
            return ch.id
        if type_name not in self._schemas:
            text = schema_text if schema_text is not None else ros2msg_schema(type_name)
            self._schemas[type_name] = self._mcap.register_schema(
                name=type_name, encoding=SCHEMA_ENCODING, data=text.encode("utf-8"))
        qos_text = qos_yaml(qos)
        try:
            thash = type_hash(type_name)
        except MsgDefError:  # a type recorded elsewhere and not installed here
            thash = ""
        metadata = {"offered_qos_profiles": qos_text}
        if thash:
            metadata["topic_type_hash"] = thash
        cid = self._mcap.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING,
                                          schema_id=self._schemas[type_name],
                                          metadata=metadata)
        self.channels[cid] = ChannelInfo(cid, topic, type_name, qos_text, thash)
        self._by_topic[topic] = cid
        self._totals.sequences[cid] = 0
        return cid

    def channel_id(self, topic: str) -> int:
        """Channel id of a registered topic."""
        try:
            return self._by_topic[topic]
        except KeyError:
            raise BagWriteError(f"{self.path}: topic {topic} is not registered") from None

    # -- data ---------------------------------------------------------------------------------

    def write(self, channel_id: int, log_time_ns: int, data: bytes,
              publish_time_ns: Optional[int] = None) -> None:
        """Append one serialized message (log time = simulation time, ns)."""
        self._check_open()
        ch = self.channels.get(channel_id)
        if ch is None:
            raise BagWriteError(f"{self.path}: no channel with id {channel_id}")
        if not 0 <= log_time_ns < 1 << 64:
            raise BagWriteError(f"{self.path}: {ch.topic}: log time {log_time_ns} ns is not an "
                                "unsigned 64-bit value")
        tot = self._totals
        seq = tot.sequences[channel_id]
        tot.sequences[channel_id] = seq + 1
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        if self._fast is not None:
            self._fast.add(channel_id, log_time_ns, data, publish, seq & 0xFFFFFFFF)
        else:
            self._mcap.add_message(channel_id=channel_id, log_time=log_time_ns, data=data,
                                   publish_time=publish, sequence=seq & 0xFFFFFFFF)
        ch.count += 1
        ch.first_ns = log_time_ns if ch.first_ns is None else min(ch.first_ns, log_time_ns)
        ch.last_ns = log_time_ns if ch.last_ns is None else max(ch.last_ns, log_time_ns)
        tot.count += 1
        tot.start_ns = log_time_ns if tot.start_ns is None else min(tot.start_ns, log_time_ns)
        tot.end_ns = log_time_ns if tot.end_ns is None else max(tot.end_ns, log_time_ns)
        tot.chunk_bytes += len(data) + MESSAGE_OVERHEAD
        tot.chunk_messages += 1

    @property
    def pending_chunk_bytes(self) -> int:
        """Bytes of message data in the chunk being built."""
        return self._totals.chunk_bytes

    def end_chunk(self) -> None:
        """Compress and write the current chunk (if it has messages) and flush it to the OS."""
        self._check_open()
        if self._totals.chunk_messages:
            self._mcap.flush()
            self._totals.chunks += 1
            self._totals.chunk_bytes = 0
            self._totals.chunk_messages = 0

    # -- life cycle ---------------------------------------------------------------------------

    def rosbag2_metadata(self) -> dict[str, Any]:
        """The bag's ``metadata.yaml`` content (rosbag2 BagMetadata, version 9)."""
        tot = self._totals
        start = tot.start_ns or 0
        duration = (tot.end_ns - start) if tot.end_ns is not None else 0
        return {
            "version": ROSBAG2_METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": tot.count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": ch.topic, "type": ch.type_name,
                                    "serialization_format": MESSAGE_ENCODING,
                                    "offered_qos_profiles": yaml.safe_load(ch.qos) or [],
                                    "type_description_hash": ch.type_hash},
                 "message_count": ch.count}
                for ch in self.channels.values()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.path.name],
            "files": [{"path": self.path.name,
                       "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration},
                       "message_count": tot.count}],
            "custom_data": None,  # rosbag2 writes an empty map as null: "custom_data: ~"
            "ros_distro": ROS_DISTRO,
        }

    def close(self) -> None:
        """Write the last chunk, the ``rosbag2`` metadata record and the summary; close the file.

        Idempotent.
        """
        if self._file is None:
            return
        self.end_chunk()
        # rosbag2 (MCAPStorage::update_metadata) stores the BagMetadata node itself (no
        # "rosbag2_bagfile_information" key, unlike metadata.yaml) and nothing else.
        self._mcap.add_metadata("rosbag2",
                                {"serialized_metadata": rosbag2_yaml(self.rosbag2_metadata())})
        for name, data in self._metadata:
            self._mcap.add_metadata(name, data)
        self._mcap.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._file = None

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record (string keys and values) written at :meth:`close`, after the
        ``rosbag2`` one (a bag without any is byte for byte what it was)."""
        self._check_open()
        if name == "rosbag2":
            raise BagWriteError(f"{self.path}: the rosbag2 metadata record is the writer's own")
        self._metadata.append((name, {str(k): str(v) for k, v in data.items()}))

    def abandon(self) -> None:
        """Close the file without writing anything more (its disk is full: a chunk, the summary
        or the footer would fail too).  What reached the file before stays readable up to the
        failed write (:class:`~bags.reader.BagReader` reports the bag as not closed cleanly;
        ``bag_info --recover`` rewrites it).  Idempotent."""
        f, self._file = self._file, None
        if f is None:
            return
        try:
            f.close()                 # flushes what it can, and closes the descriptor even if that fails
        except OSError:
            pass

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._file is None

    def _check_open(self) -> None:
        if self._file is None:
            raise BagWriteError(f"{self.path}: bag writer is closed")

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
