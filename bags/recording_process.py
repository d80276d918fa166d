"""A :class:`~bags.recording.RecordingSession` in a child process: the bag's writing off the
run's thread.

The recorder's work per message — canonical CDR, the reorder heap, MCAP records, zstd chunks —
is pure Python and holds the GIL; in a run whose nodes share the recorder's process
(``loading_run --in-process``, a headless run) it adds to every tick.  :class:`SessionProcess`
has the session's interface (``add_topic``, ``on_message``, ``counters``, ``close``) and hands
the messages, in batches of :attr:`SessionProcess.BATCH`, through a pipe to
``python -m bags.recording_process``, which runs the very same :class:`RecordingSession` (so
the file is byte for byte the one the session would write in this process).  The run's
process keeps only a list append per message and one encoded batch per few ticks; the child
uses the second core.

Protocol (stdin of the child; the plain frames of :mod:`msgs_py.stream`, nothing pickled):
a ``T`` frame per topic and ``M`` frames of messages (at most :attr:`SessionProcess.BATCH`
messages or :attr:`SessionProcess.MAX_HOLD_S` of wall time per frame); EOF ends the bag (the child reads its streams to their end, flushes, finalises, prints
one JSON line of per-topic counters and exits 0).  The child prints ``ready`` once the file is
open; ``refused …`` and ``malformed …`` lines say that a stream connection was refused (another
uid, ``SO_PEERCRED``) or cut (a malformed frame: nothing of it is written), which the parent says
once on its stderr (:attr:`SessionProcess.refused`, :attr:`SessionProcess.malformed`).  A run
that dies leaves the child an EOF: the bag is finalised with everything sent; what
the parent still held (at most one batch, 0.2 s of wall time) is lost.

*Streams* (``listen=``, a multi-process run): the child also accepts connections on a Unix
socket (:mod:`msgs_py.stream`), one per node process, each sending the same ``M`` frames —
a frame per publish call, so a node that dies loses nothing it published — of the topics that
node alone publishes.  The messages go into the same session (its reorder window orders what
different processes sent within a few ticks of each other); the bag no longer needs a DDS
subscription, in another process, for every message of the run.

*Back-pressure and losses.*  Lockstep (the default): every write to the child — the pipe, a
node's stream — blocks until the child has read it, and the child reads a bounded amount per
round (:data:`MAX_READ_BYTES` per source) before it writes what it read, so a writer that falls
behind holds the run's publish calls and the graph runs at its pace: nothing is dropped, nothing
grows without bound (the merge holds at most :data:`MAX_HELD_FRAMES`, the session's reorder
window 0.2 s of sim time).  Real time (``realtime=True``, :data:`msgs_py.stream.MODE_ENV` =
``realtime`` for the child and the nodes): no source waits.  The child reads every source as
fast as it sends and holds what it has not written in a backlog of at most
:data:`MAX_BACKLOG_BYTES`, dropping (and counting per topic) a frame beyond it; the pipe is
non-blocking with at most :attr:`SessionProcess.MAX_PENDING_BYTES` queued here, the streams
likewise in their nodes, for a child that does not read, and a batch that does not fit is
counted lost there, the counts reaching the child in ``L`` frames.  All of them go into the
bag's ``recording_losses`` metadata (:mod:`bags.recording`), and the final counters
(:class:`~bags.recording.TopicCounters`.lost) say them to the run.

*A failed write* (a full disk: ``OSError``, or a bad path): the child stops taking frames, closes
the file without writing more (the chunks written so far stay readable; the bag is not closed
cleanly and ``bag_info`` says so), prints ``bag_record: <path>: cannot write the bag: <error>``
on stderr and exits 1.  The parent does not raise in the middle of a publish call:
:meth:`SessionProcess.failure` says why the writer stopped (the launcher ends the run with it),
and :meth:`SessionProcess.close` raises it as :class:`BagWriteError`.
"""
from __future__ import annotations

import heapq
import json
from collections import deque
import os
import select
import socket
import struct
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable, Optional, Union

from bags.errors import BagError, BagWriteError
from bags.writer import write_failure
from msgs_py.stream import (KIND_LOSSES, KIND_MSGS, KIND_TOPIC, MODE_ENV, FrameReader, encode_losses, encode_msgs,
                            encode_topic)
from bags.recording import TopicCounters


class _RouteInfo:
    __slots__ = ("type_name",)

    def __init__(self, type_name: str) -> None:
        self.type_name = type_name


class SessionProcess:
    """A recording session run by a child process; see the module docstring."""

    #: messages per pipe write (a tick of the integrated run publishes ~17): each write wakes the
    #: child, so fewer, larger ones cost the run less (in-process integrated, recorded, quiet
    #: machine: 1.72 s with 64, 1.59 s with 1024, unrecorded 1.39 s)
    BATCH = 1024
    #: ... but hold messages at most this long (wall s): what a crash of the run can lose
    MAX_HOLD_S = 0.2
    #: real time: bytes queued here beyond the pipe's own buffer before a batch is counted lost
    MAX_PENDING_BYTES = 4 << 20

    def __init__(self, path: Union[str, Path], reorder_window_s: float = 0.2,
                 chunk_period_s: float = 1.0, *, module: str = "bags.recording_process",
                 extra_args: tuple = (), listen: Optional[str] = None, realtime: bool = False) -> None:
        """``module``: the child's ``python -m`` module (its ``main`` serves :func:`serve`;
        a layer above may add work on the canonical bytes there, e.g. the run's summary
        series), ``extra_args`` its arguments after the session's three; ``listen``: a stream
        address (:func:`msgs_py.stream.new_address`) the child accepts node streams on (removed,
        with its directory, by :meth:`close`); ``realtime``: never wait for the child, count what
        it cannot take (module docstring)."""
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagWriteError(f"cannot create bag {self.path}: {exc.strerror}") from None
        self.realtime = bool(realtime)
        env = dict(os.environ, **{MODE_ENV: "realtime" if realtime else "lockstep"})
        if listen is not None:
            from msgs_py.stream import ENV
            env[ENV] = listen
        self.listen = listen
        #: with node streams the parent sends only the few topics no stream takes: at once, so
        #: they reach the session in step with the streams
        self.max_hold_s = 0.0 if listen is not None else self.MAX_HOLD_S
        self.proc = subprocess.Popen(
            [sys.executable, "-m", module, str(self.path), repr(float(reorder_window_s)),
             repr(float(chunk_period_s)), *map(str, extra_args)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        self.routes: dict[str, _RouteInfo] = {}
        self._index: dict[str, int] = {}     # topic -> its index in the frames (registration order)
        self._received: dict[str, int] = {}
        #: what the child refused or cut: ``{"pid", "uid", "gid", "reason"}`` of a connection of
        #: another uid; ``{"stream", "error"}`` of a stream that sent a malformed frame
        self.refused: list[dict] = []
        self.malformed: list[dict] = []
        self._batch: list = []
        self._sent = time.monotonic()     # when the last batch went
        self._ready = False
        self._out = bytearray()           # the child's stdout not yet split into lines
        self._events: list = []           # stream events not yet taken (stream_events)
        self._lines: list[str] = []       # the child's other stdout lines (its final counters)
        self._final: Optional[dict[str, TopicCounters]] = None
        self._error: Optional[str] = None # why the child stopped (failure)
        self._pending = bytearray()       # real time: frames the pipe has not taken yet
        self._lost: dict[str, int] = {}   # real time: topic -> messages not handed to the child
        if self.realtime:
            os.set_blocking(self.proc.stdin.fileno(), False)

    # -- the session's interface ---------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos=()) -> None:
        if topic in self.routes:
            return
        frame = encode_topic(topic, type_name, list(qos))    # a bad name: the error before any state
        self.routes[topic] = _RouteInfo(type_name)
        self._index[topic] = len(self._index)
        self._received[topic] = 0
        if self.realtime:              # a topic is never dropped: after what is queued, waiting
            self._pending += frame
            os.set_blocking(self.proc.stdin.fileno(), True)
            rest, self._pending = bytes(self._pending), bytearray()
            self._send(rest)
            os.set_blocking(self.proc.stdin.fileno(), False)
        else:
            self._send(frame)

    def on_message(self, topic: str, data: bytes) -> bytes:
        """Queue one serialized message; returns it as given (normalised in the child)."""
        self._received[topic] += 1
        batch = self._batch
        batch.append((self._index[topic], data if type(data) is bytes else bytes(data)))
        if len(batch) >= self.BATCH or time.monotonic() - self._sent > self.max_hold_s:
            self.flush()
        return data

    def sink(self, topic: str, taps: dict) -> Callable[[bytes], None]:
        """A sink for ``topic`` of a publisher in this process (an
        :class:`~msgs_py.ros.outlets.Outlets` sink): the message joins the next batch, then
        goes to ``taps.get(topic)``.  The batch is sent by :meth:`flush_due`, which the outlets
        call after each publish call: a message costs one list append here (in-process
        integrated: ~36 000 messages a run)."""
        received, append, index = self._received, self._batch.append, self._index[topic]

        def take(data: bytes) -> None:
            received[topic] += 1
            append((index, data if type(data) is bytes else bytes(data)))
            tap = taps.get(topic)
            if tap is not None:
                tap(data)
        return take

    def flush_due(self) -> None:
        """:meth:`flush` if a batch is full or has been held :attr:`max_hold_s`; not once closed."""
        if self._final is None and (len(self._batch) >= self.BATCH or time.monotonic() - self._sent > self.max_hold_s):
            self.flush()

    def flush(self) -> None:
        """Send the messages held here to the child (real time: queue them if they fit, else count
        them lost)."""
        self._sent = time.monotonic()
        batch = self._batch
        if not batch:
            return
        if self._error is not None:        # the writer stopped: the run is being ended (failure)
            batch.clear()
            return
        frame = encode_msgs(batch)         # encoded at once: the list is reused (sink)
        if self.realtime:
            self._pump()
            if len(self._pending) + len(frame) > self.MAX_PENDING_BYTES:
                topics = list(self._index)
                for index, _ in batch:
                    self._lost[topics[index]] = self._lost.get(topics[index], 0) + 1
            else:
                self._pending += frame
                self._pump()
        else:
            self._send(frame)
        batch.clear()

    def failure(self) -> Optional[str]:
        """Why the child stopped before :meth:`close` (non-blocking; None while it runs): its last
        stderr line, e.g. ``bag_record: RUN.mcap: cannot write the bag: No space left on device``."""
        if self._error is None and self._final is None and self.proc.poll() is not None:
            self._fail()
        return self._error

    def counters(self) -> dict[str, TopicCounters]:
        """Per-topic counters: received so far; late and malformed too once closed."""
        if self._final is not None:
            return self._final
        return {t: TopicCounters(received=n, lost=self._lost.get(t, 0)) for t, n in self._received.items()}

    def ready(self) -> bool:
        """The child has opened the bag (non-blocking); raises if it failed."""
        if not self._ready:
            self._poll_stdout()
            if not self._ready and self.proc.poll() is not None:
                self._poll_stdout()
                if not self._ready:
                    self._raise()
        return self._ready

    def stream_events(self) -> list[tuple[str, str, list[str]]]:
        """What the child reported about node streams since the last call (non-blocking):
        ``("stream", node, topics)`` when a node's stream attached, ``("end", node, topics)``
        when it ended."""
        self._poll_stdout()
        events, self._events = self._events, []
        return events

    def _poll_stdout(self) -> None:
        """Take the child's complete stdout lines that are there now: ``ready``, stream events."""
        fd = self.proc.stdout.fileno()
        while select.select([fd], [], [], 0)[0]:
            data = os.read(fd, 1 << 16)
            if not data:
                break
            self._out += data
        *lines, rest = self._out.split(b"\n")
        self._out = bytearray(rest)
        for line in lines:
            self._line(line.decode(errors="replace").strip())

    def _line(self, line: str) -> None:
        if line == "ready":
            self._ready = True
        elif line.startswith(("stream ", "end ")):
            kind, body = line.split(" ", 1)
            node, topics = json.loads(body)
            self._events.append((kind, node, topics))
        elif line.startswith("refused "):
            who = json.loads(line.split(" ", 1)[1])
            self.refused.append(who)
            _say(f"bag writer of {self.path}: refused a stream connection: {who['reason']}; "
                 f"nothing of it is recorded", sys.stderr)
        elif line.startswith("malformed "):
            what = json.loads(line.split(" ", 1)[1])
            self.malformed.append(what)
            _say(f"bag writer of {self.path}: {what['error']}; that stream is cut, the bag keeps what "
                 f"it sent before", sys.stderr)
        elif line:
            self._lines.append(line)

    def close(self) -> None:
        """Send the rest, end the stream and wait for the finalised bag (idempotent)."""
        if self._final is not None:
            return
        self._final = self.counters()     # a failure below must not make a second close retry
        if self.realtime:                 # the run's pacing is over: what is held goes, waiting
            if self._batch and self._error is None:
                self._pending += encode_msgs(self._batch)
            self._batch.clear()
            if self._lost:
                self._pending += encode_losses({self._index[t]: n for t, n in self._lost.items()})
            rest, self._pending = bytes(self._pending), bytearray()
            if self._error is None:
                os.set_blocking(self.proc.stdin.fileno(), True)
                self._send(rest)
        else:
            self.flush()
        try:
            self.proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        self._out += self.proc.stdout.read()     # a few short lines: no pipe fills up
        self._out += b"\n"
        self._poll_stdout()
        err = self.proc.stderr.read()
        self.proc.wait()
        if self.listen is not None:              # the socket's private directory, made by new_address
            from msgs_py.stream import remove_address
            remove_address(self.listen)
        lines = self._lines
        if self.proc.returncode != 0 or not lines:
            if self._error is None:
                self._error = f"{self.path}: the bag writer failed: {_last_line(err)}"
            raise BagWriteError(self._error)
        self._final = {t: TopicCounters(**c) for t, c in json.loads(lines[-1]).items()}

    # -- internals -----------------------------------------------------------------------
    def _send(self, frame: bytes) -> None:
        """Write ``frame`` to the child, waiting for the pipe (lockstep: the back-pressure); a
        child that stopped is noted (:meth:`failure`), not raised in a publish call."""
        if self._error is not None:
            return
        try:
            self.proc.stdin.write(frame)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._fail()

    def _pump(self) -> None:
        """Real time: write what the pipe takes now, never waiting."""
        pending = self._pending
        fd = self.proc.stdin.fileno()
        while pending and self._error is None:
            try:
                n = os.write(fd, pending)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                self._fail()
                return
            del pending[:n]

    def _fail(self) -> None:
        self.proc.wait()
        err = self.proc.stderr.read() if self.proc.stderr else b""
        line = _last_line(err)
        if line.startswith("bag_record: ") and line.endswith(_KEPT):     # the child's own words: they name the file
            self._error = line[len("bag_record: "):-len(_KEPT)]
        else:
            self._error = f"{self.path}: the bag writer stopped (exit {self.proc.returncode}): {line}"
        self._pending.clear()

    def _raise(self) -> None:
        self._fail()
        raise BagWriteError(self._error)


#: The end of the child's last line when it stopped on a failure.
_KEPT = " (the bag keeps what came before)"


def _last_line(err: bytes) -> str:
    lines = [ln for ln in err.decode(errors="replace").splitlines() if ln.strip()]
    return lines[-1] if lines else "no message"


def _say(line: str, stream=None) -> None:
    """Print to the parent; a parent that died (a closed pipe) must not stop the bag's finalising."""
    try:
        print(line, file=stream or sys.stdout, flush=True)
    except OSError:
        pass


#: With node streams, the writer reads at most this often (wall s): the node processes' writes
#: wait in their sockets' buffers meanwhile (a tick of a node is a few kB, a buffer some
#: hundred), so the writer wakes once for many ticks instead of once per publish call.  Not
#: without streams: the parent's batches (up to 1024 messages, more than a pipe's 64 kB) would
#: block its thread while the writer sleeps (in-process integrated: 2.3 s of stepping against
#: 1.7 s).  A round reads all the streams hold (see serve).
ROUND_PERIOD_S = 0.01

#: Frames the merge holds at most: a stream that stops sending (a node alive but stuck) must not
#: grow the writer without bound; beyond this the oldest go to the session (whose reorder window
#: then orders them) — ~50 s of a four-node integrated run.
MAX_HELD_FRAMES = 10000

#: Bytes the writer reads from one source per round before it writes what it has (lockstep: the
#: rest waits in the source's pipe or socket, whose writer then waits in turn — back-pressure,
#: not a backlog held in this process).
MAX_READ_BYTES = 256 << 10

#: Real time: the message bytes the writer holds, read but not yet written, before it drops a
#: frame (counted): the sources are read as fast as they send, a slow write falls behind here.
MAX_BACKLOG_BYTES = 32 << 20

#: The writer's niceness increment (``os.nice``): below the run's processes, which it only records.
NICENESS = 10

#: Refused stream connections said one by one (a line each to the parent); more are counted and
#: said once at the end, so a process that keeps connecting cannot fill the parent's pipe.
MAX_REFUSALS_SAID = 20

#: After the parent's EOF, how long (wall s) the child waits for its streams to end (their
#: nodes have been stopped by then; a stream still open after this is cut).
STREAM_DRAIN_S = 10.0


def serve(argv: list[str], on_canonical=None) -> int:
    """The child's loop: ``argv`` = PATH WINDOW_S CHUNK_S; every message goes through the
    session, and its canonical bytes (None: malformed) to ``on_canonical(topic, data)``.
    With :data:`msgs_py.stream.ENV` set, node streams are accepted on that address too.

    The frames of all sources are merged by their newest stamp up to the streams' low
    watermark (:func:`merge`): a stream read ahead of another (a backlog after the writer was
    descheduled) cannot push the session's reorder window past what the other still brings,
    however the reads fall.  A stream that has sent nothing yet holds the merge at 0 until it
    does (each node publishes every tick in a lockstep run), one that takes no topic never
    does, and at most :data:`MAX_HELD_FRAMES` are held."""
    from bags.recording import RecordingSession, read_stamp_ns
    from msgs_py.stream import ENV, listen_socket, peer_credentials, peer_refusal
    from bags.writer import BagWriter

    from msgs_py.stream import stream_mode

    path, window, chunk = argv[:3]
    try:
        realtime = stream_mode() == "realtime"
        session = RecordingSession(BagWriter(path), reorder_window_s=float(window), chunk_period_s=float(chunk),
                                   realtime=realtime)
        listener = listen_socket(os.environ[ENV]) if os.environ.get(ENV) else None
    except (BagError, OSError, ValueError) as exc:
        _say(f"bag_record: {exc}", sys.stderr)
        return 1
    _say("ready")
    # a background writer: the graph it records comes first on a busy machine (the streams'
    # socket buffers and the parent's pipe hold what it has not read yet; nothing is dropped)
    os.nice(NICENESS)
    on_message = session.on_message
    routes = session.routes

    def control(frame, reader) -> None:
        if frame[0] == "losses":       # the source's running totals (FrameReader.losses keeps them)
            return
        if frame[0] == "stream":       # ("stream", node, [(topic, type, [qos]) …]): a node's stream attached
            for topic, type_name, qos in frame[2]:
                session.add_topic(topic, type_name, qos)
            _say("stream " + json.dumps([reader.node, reader.topics]))
        else:                          # ("topic", name, type_name, [qos])
            session.add_topic(frame[1], frame[2], frame[3])

    def newest_stamp(batch, reader) -> int:
        """The frame's newest message stamp (ns); a frame without stamps keeps its stream's last."""
        newest = reader.last_stamp
        for topic, data in batch:
            off = routes[topic].stamp_offset if topic in routes else None
            if off:
                try:
                    newest = max(newest, read_stamp_ns(data, off))
                except IndexError:     # a truncated message: the session counts it as malformed
                    pass
        reader.last_stamp = newest
        return newest

    def take(batch) -> None:
        if on_canonical is None:
            for topic, data in batch:
                on_message(topic, data)
        else:
            for topic, data in batch:
                canon = on_message(topic, data)
                if canon is not None:
                    on_canonical(topic, canon)

    stdin_fd = sys.stdin.buffer.fileno()
    os.set_blocking(stdin_fd, False)
    # the parent (the recorder's own process) declares any topic it found on the graph; a node's
    # stream only its own topics of the table (msgs_py.stream.FrameReader)
    parent = FrameReader(stdin_fd, "stdin", kinds=KIND_TOPIC + KIND_MSGS + KIND_LOSSES, known=None)
    sources = [parent]         # every source ever read: their loss totals go into the bag
    streams: dict[int, tuple[socket.socket, FrameReader]] = {}
    refused = 0
    failed: Optional[BagError] = None
    held: list = []            # heap of (newest stamp, arrival, batch): the frames not yet merged
    arrivals = 0
    deadline = None

    def merge(final: bool = False) -> None:
        """Hand the session every held frame up to the streams' low watermark — the oldest of
        the newest stamps each open stream has sent (each stream is in stamp order, so nothing
        older can still come); all of them at the end."""
        # a stream that takes no topic (its node publishes nothing only it owns) never sends a
        # frame: it does not hold the merge
        marks = [r.last_stamp for _, r in streams.values() if not (r.node is not None and not r.topics)]
        low = None if final or not marks else min(marks)
        while held and (low is None or held[0][0] <= low or len(held) > MAX_HELD_FRAMES):
            batch = heapq.heappop(held)[2]
            if realtime:
                offer(batch, final)
            else:
                take(batch)

    # real time: merged frames wait here while the writer keeps reading every source, so the
    # sources' buffers never back up behind a slow write; beyond MAX_BACKLOG_BYTES a frame is
    # dropped and its messages counted (the writer knows their topics: it parsed them)
    backlog: deque = deque()
    backlog_bytes = [0]
    dropped: dict[str, int] = {}

    def offer(batch, final: bool) -> None:
        size = sum(len(d) for _, d in batch)
        if not final and backlog_bytes[0] + size > MAX_BACKLOG_BYTES:
            for topic, _ in batch:
                dropped[topic] = dropped.get(topic, 0) + 1
            return
        backlog.append((size, batch))
        backlog_bytes[0] += size

    def write_backlog(until: Optional[float]) -> None:
        """Take backlogged frames (at least one) until ``until`` (None: all)."""
        while backlog:
            size, batch = backlog.popleft()
            backlog_bytes[0] -= size
            take(batch)
            if until is not None and time.monotonic() >= until:
                return

    try:
        while True:
            fds = [] if parent.eof else [parent.fd]
            if listener is not None and not parent.eof:
                fds.append(listener.fileno())
            fds += list(streams)
            if not fds:
                break
            timeout = None if deadline is None else max(0.0, deadline - time.monotonic())
            if backlog:            # real time: frames to write; only look at the sources
                timeout = 0.0
            readable, _, _ = select.select(fds, [], [], timeout)
            if not readable and not backlog:       # the drain's deadline passed: cut what is still open
                break
            woke = time.monotonic()
            if listener is not None and listener.fileno() in readable:
                conn, _ = listener.accept()
                why = peer_refusal(peer_credentials(conn))
                if why is None:
                    conn.setblocking(False)
                    streams[conn.fileno()] = (conn, FrameReader(conn.fileno(), "stream"))
                    sources.append(streams[conn.fileno()][1])
                else:                  # nothing read from it: nothing of it reaches the bag
                    conn.close()
                    refused += 1
                    if refused <= MAX_REFUSALS_SAID:
                        _say("refused " + json.dumps({"reason": why}))
            # every source, not only those select saw ready: the parent first (what it sent is
            # older than what the streams hold by the time they are read), then every stream
            for fd in ([] if parent.eof else [parent.fd]) + list(streams):
                reader = parent if fd == parent.fd else streams[fd][1]
                for frame in reader.read_all(limit=MAX_READ_BYTES):
                    if frame[0] == "msgs":
                        arrivals += 1
                        heapq.heappush(held, (newest_stamp(frame[1], reader), arrivals, frame[1]))
                    else:
                        control(frame, reader)
                if reader.error is not None:
                    if reader is parent:       # the recorder's own frames: a bug, not a stranger
                        raise BagError(reader.error)
                    _say("malformed " + json.dumps({"stream": reader.label(), "error": reader.error}))
                if reader.eof:
                    if reader is parent:
                        deadline = time.monotonic() + STREAM_DRAIN_S
                    else:
                        streams.pop(fd)[0].close()
                        if reader.node is not None:
                            _say("end " + json.dumps([reader.node, reader.topics]))
            merge()
            if backlog:
                write_backlog(woke + ROUND_PERIOD_S)
            elif deadline is None and listener is not None:
                rest = ROUND_PERIOD_S - (time.monotonic() - woke)
                if rest > 0.0:
                    time.sleep(rest)
    except BagError as exc:
        failed = exc
    except OSError as exc:         # the bag's file: a full disk, an I/O error
        failed = _write_failure(path, exc)
    finally:
        for conn, _ in streams.values():
            conn.close()
        if listener is not None:
            listener.close()
            try:
                os.unlink(os.environ[ENV])     # the path is no way in once nobody listens
            except OSError:
                pass
        streams.clear()
        lost: dict[str, int] = dict(dropped)
        for source in sources:
            for topic, n in source.losses.items():
                lost[topic] = lost.get(topic, 0) + n
        try:
            if isinstance(failed, _FileFailure):
                raise failed.error                 # nothing more is written to a file that failed
            merge(final=True)
            write_backlog(None)
            session.add_losses(lost)
            session.close()
        except (BagError, OSError) as exc:
            if not isinstance(failed, _FileFailure):
                failed = _write_failure(path, exc) if isinstance(exc, OSError) else (failed or exc)
            session.abandon()
    if failed is not None:
        _say(f"bag_record: {failed}{_KEPT}", sys.stderr)
        return 1
    if refused > MAX_REFUSALS_SAID:
        _say("refused " + json.dumps({"reason": f"{refused - MAX_REFUSALS_SAID} more connections of another "
                                                f"uid than the {MAX_REFUSALS_SAID} said"}))
    _say(json.dumps({t: asdict(c) for t, c in session.counters().items()}))
    return 0


class _FileFailure(BagError):
    """The bag's file could not be written (``error``: the OSError)."""

    def __init__(self, text: str, error: OSError) -> None:
        super().__init__(text)
        self.error = error


def _write_failure(path: str, exc: OSError) -> _FileFailure:
    return _FileFailure(write_failure(path, exc), exc)


def main(argv: Optional[list[str]] = None) -> int:
    """The child: ``python -m bags.recording_process PATH WINDOW_S CHUNK_S`` (see module doc)."""
    return serve(list(argv if argv is not None else sys.argv[1:]))


if __name__ == "__main__":
    # a parent's Ctrl-C reaches the whole process group: finish the bag at EOF instead
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
