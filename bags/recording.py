"""Recording logic without ROS: canonical bytes, simulation log times, deterministic order.

A :class:`RecordingSession` receives ``(topic, serialized bytes)`` pairs (from raw
subscriptions, or from a test) and writes them through a :class:`~bags.writer.BagWriter`:

* every message is rewritten to canonical CDR (:func:`msgs_py.cdr.normalize`), so the same
  scenario gives byte-identical message data in every run;
* **log time = simulation time**: the message's own stamp when its first field is a
  ``std_msgs/Header`` (or ``builtin_interfaces/Time``, as in ``/clock``; for a
  ``MarkerArray`` the first marker's header) and non-zero, else the latest ``/clock`` time
  seen (``/fsm/state``: a String has no stamp, so its log time is the last tick the recorder
  had heard of when it arrived — it can differ by one tick between runs);
* messages are held for ``reorder_window_ns`` of simulation time and released sorted by
  (log time, channel id, arrival order), so cross-topic arrival jitter does not change the
  file;
* **log times never decrease in file order** (what MCAP readers and Foxglove's player expect
  of a file read front to back): a message whose log time is older than what was already
  released ("late": in a multi-process run a topic's delivery can lag the others by more
  than the window, e.g. ``/visualization/markers`` stamped 7.30 s arriving after 7.50 s was
  released) is written at once with the last released log time; its publish time keeps its
  own (the stamp), and :attr:`TopicCounters.late` counts it;
* chunks are cut at every ``chunk_period_ns`` of simulation time or ``chunk_bytes``,
  whichever comes first, so chunk boundaries are deterministic too;
* **a tick is recorded once**: on a topic published once per control tick
  (:data:`msgs_py.topics.TICK_TOPICS`), a message with the same stamp and the same canonical
  bytes as the topic's previous one is a re-send, not a tick, and is dropped
  (:attr:`TopicCounters.repeats` counts it).  The simulator re-sends its t = 0 state every
  0.5 s of wall time until every controller has answered it (a subscriber that matched late
  never saw it: ``revolt_sim_node``'s start-up repeat), so without this the bag's t = 0 state
  would appear as many times as discovery took half-seconds, depending on the machine's load.
  A same-stamp message with different bytes is kept (the completeness check reports it).
* **losses are written down**: in a real-time run (``realtime=True``) the path to the recorder
  may have to drop a message rather than make the graph wait (:mod:`msgs_py.stream`); what
  each source reports (:meth:`RecordingSession.add_losses`) goes, per topic, into
  :attr:`TopicCounters.lost` and into a ``recording_losses`` metadata record (:data:`LOSSES_RECORD`:
  ``mode``, ``total`` and a count per topic that lost any), which :mod:`bags.completeness` reads.
  A lockstep bag has no such record (nothing can be lost: the graph waits for the recorder),
  unless a loss was reported anyway.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Optional, Union

from bags.errors import BagTopicError
from bags.writer import BagWriter
from msgs_py.cdr import normalize
from msgs_py.errors import CdrError, MsgDefError
from msgs_py.msgdef import load_msgdef
from msgs_py.topics import TICK_TOPICS, Qos

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
#: The name of the metadata record of what the recording could not take (see the module docstring).
LOSSES_RECORD = "recording_losses"
_STAMPED_FIRST_FIELDS = ("std_msgs/msg/Header", "builtin_interfaces/msg/Time")


def _leading_stamp(type_name: str) -> bool:
    try:
        fields = load_msgdef(type_name).fields
    except MsgDefError as exc:
        raise BagTopicError(f"cannot record type {type_name!r}: {exc}") from None
    return bool(fields) and fields[0].type.array == "" and \
        fields[0].type.base in _STAMPED_FIRST_FIELDS


def stamp_offset(type_name: str) -> Optional[int]:
    """Where serialized ``type_name`` carries its stamp.

    Returns 4 (the body start) if the first field is a ``Header``/``Time``; 8 if the first
    field is a sequence of such messages (``MarkerArray``: the first element's stamp, after
    the uint32 count); None if the type has no leading stamp.
    """
    if _leading_stamp(type_name):
        return 4
    fields = load_msgdef(type_name).fields
    if fields and fields[0].type.array == "sequence" and not fields[0].type.is_primitive \
            and _leading_stamp(fields[0].type.base):
        return 8
    return None


def read_stamp_ns(data: bytes, offset: int) -> int:
    """Stamp (ns) of the ``Time`` at ``offset`` of CDR ``data``; 0 if the data ends before it.

    At offset 8 (first element of a sequence) the uint32 count at 4 must be non-zero.
    """
    order = "little" if data[1] == 1 else "big"
    if len(data) < offset + 8 or (offset == 8 and not int.from_bytes(data[4:8], order)):
        return 0
    sec = int.from_bytes(data[offset:offset + 4], order, signed=True)
    nanosec = int.from_bytes(data[offset + 4:offset + 8], order)
    return sec * 1_000_000_000 + nanosec


@dataclass
class TopicCounters:
    """Per-topic counts of a session: received, written late, malformed (dropped), repeats
    (re-sends of the previous tick of a per-tick topic: dropped), lost (published but never
    received: the real-time path to the recorder could not take them)."""

    received: int = 0
    late: int = 0
    malformed: int = 0
    repeats: int = 0
    lost: int = 0


@dataclass
class _Route:
    channel_id: int
    type_name: str
    stamp_offset: Optional[int]
    is_clock: bool
    per_tick: bool = False             # one message per control tick: a same-stamp re-send is dropped
    counters: TopicCounters = field(default_factory=TopicCounters)
    last: Optional[tuple[int, bytes]] = None     # (stamp, canonical bytes) of the previous message


class RecordingSession:
    """Turn received serialized messages into a deterministic bag.

    Parameters
    ----------
    writer : BagWriter
        Destination (owned: closed by :meth:`close`).
    reorder_window_s : float
        Simulation time (s) a message is held for reordering (0 disables).
    chunk_period_s : float
        Simulation time (s) per chunk.
    chunk_bytes : int
        Upper bound of uncompressed message bytes per chunk.
    realtime : bool
        A real-time run: the bag records its losses (none, or per topic) in any case.
    """

    def __init__(self, writer: BagWriter, reorder_window_s: float = 0.2,
                 chunk_period_s: float = 1.0, chunk_bytes: int = 4 << 20, realtime: bool = False) -> None:
        self.writer = writer
        self.realtime = bool(realtime)       # the bag gets its recording_losses record, losses or not
        self.window_ns = int(round(reorder_window_s * 1e9))
        self.chunk_period_ns = max(1, int(round(chunk_period_s * 1e9)))
        self.chunk_bytes = chunk_bytes
        self.routes: dict[str, _Route] = {}
        self._heap: list[tuple[int, int, int, bytes]] = []
        self._arrivals = 0
        self._clock_ns = 0
        self._watermark_ns = 0
        self._released_ns: Optional[int] = None
        self._chunk_index: Optional[int] = None

    def add_topic(self, topic: str, type_name: str,
                  qos: Sequence[Union[Qos, dict[str, Any]]] = ()) -> None:
        """Register ``topic`` (idempotent); the channel id follows registration order."""
        if topic in self.routes:
            return
        cid = self.writer.add_topic(topic, type_name, qos)
        offset = stamp_offset(type_name)
        self.routes[topic] = _Route(cid, type_name, offset, type_name == CLOCK_TYPE,
                                    per_tick=offset is not None and topic in TICK_TOPICS)

    def on_message(self, topic: str, data: bytes) -> Optional[bytes]:
        """Take one serialized message of a registered ``topic``; return the canonical bytes
        the bag gets (None: malformed, or a re-sent tick; dropped)."""
        route = self.routes[topic]
        route.counters.received += 1
        try:
            canon = normalize(route.type_name, data)
        except CdrError:
            route.counters.malformed += 1
            return None
        stamp = read_stamp_ns(canon, route.stamp_offset) if route.stamp_offset else 0
        if route.per_tick:
            last = route.last
            if last is not None and last[0] == stamp and last[1] == canon:
                route.counters.repeats += 1
                return None
            route.last = (stamp, canon)
        if route.is_clock:
            self._clock_ns = max(self._clock_ns, stamp)
        log_ns = stamp if stamp > 0 else self._clock_ns
        if self._released_ns is not None and log_ns < self._released_ns:
            route.counters.late += 1
            self._emit(self._released_ns, route.channel_id, canon, publish_ns=log_ns)
            return canon
        self._arrivals += 1
        heapq.heappush(self._heap, (log_ns, route.channel_id, self._arrivals, canon))
        self._watermark_ns = max(self._watermark_ns, log_ns)
        self._release(self._watermark_ns - self.window_ns)
        return canon

    def add_losses(self, lost: dict[str, int]) -> None:
        """Count ``lost[topic]`` more messages of each topic as published but not recorded; a
        topic not registered gets a route (its channel, with no messages) so it is named."""
        for topic, n in lost.items():
            if n <= 0:
                continue
            if topic not in self.routes:
                from msgs_py.topics import TOPICS
                spec = TOPICS.get(topic)
                if spec is None:
                    raise BagTopicError(f"losses reported on topic {topic}, which is neither recorded nor in the "
                                        f"topic table")
                self.add_topic(topic, spec.type_name, [spec.qos])
            self.routes[topic].counters.lost += n

    def losses(self) -> dict[str, int]:
        """topic -> messages lost (only the topics that lost any)."""
        return {t: r.counters.lost for t, r in self.routes.items() if r.counters.lost}

    def flush(self) -> None:
        """Release every held message (end of run)."""
        self._release(None)

    def close(self) -> None:
        """Release everything and close the writer (idempotent)."""
        if not self.writer.closed:
            self.flush()
            lost = self.losses()
            if self.realtime or lost:
                self.writer.add_metadata(LOSSES_RECORD, losses_metadata(lost, self.realtime))
            self.writer.close()

    def abandon(self) -> None:
        """The bag's file failed (a full disk): close it without writing more (:meth:`BagWriter.abandon`)."""
        self._heap.clear()
        self.writer.abandon()

    @property
    def held(self) -> int:
        """Messages waiting in the reorder buffer."""
        return len(self._heap)

    def counters(self) -> dict[str, TopicCounters]:
        """Per-topic counters, by topic name."""
        return {t: r.counters for t, r in self.routes.items()}

    def _release(self, up_to_ns: Optional[int]) -> None:
        heap = self._heap
        if not heap or (up_to_ns is not None and heap[0][0] > up_to_ns):
            return                 # the common case of a message inside the window: nothing due
        pop, emit = heapq.heappop, self._emit
        while heap and (up_to_ns is None or heap[0][0] <= up_to_ns):
            log_ns, cid, _, data = pop(heap)
            self._released_ns = log_ns
            emit(log_ns, cid, data)

    def _emit(self, log_ns: int, cid: int, data: bytes, publish_ns: Optional[int] = None) -> None:
        index = log_ns // self.chunk_period_ns
        if self._chunk_index is None:
            self._chunk_index = index
        elif index > self._chunk_index or self.writer.pending_chunk_bytes >= self.chunk_bytes:
            self.writer.end_chunk()
            self._chunk_index = max(index, self._chunk_index)
        self.writer.write(cid, max(log_ns, 0), data,
                          None if publish_ns is None else max(publish_ns, 0))


def losses_metadata(lost: dict[str, int], realtime: bool) -> dict[str, str]:
    """The ``recording_losses`` record: ``mode`` (``realtime`` or ``lockstep``), ``total`` and
    one key per topic that lost messages (its name, which starts with ``/``)."""
    out = {"mode": "realtime" if realtime else "lockstep", "total": str(sum(lost.values()))}
    out.update((t, str(n)) for t, n in sorted(lost.items()) if n)
    return out


def parse_losses(metadata: dict[str, dict[str, str]]) -> Optional[tuple[str, dict[str, int]]]:
    """(mode, topic -> lost) from a bag's metadata records (``BagSummary.metadata``); None when
    the bag has no ``recording_losses`` record (a lockstep bag, or one of another recorder)."""
    record = metadata.get(LOSSES_RECORD)
    if record is None:
        return None
    lost = {}
    for key, value in record.items():
        if key.startswith("/"):
            try:
                lost[key] = int(value)
            except ValueError:
                raise BagTopicError(f"{LOSSES_RECORD} metadata: topic {key} has a count {value!r} that is not an "
                                    f"integer") from None
    return record.get("mode", "?"), lost
