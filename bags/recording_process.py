"""A :class:`~bags.recording.RecordingSession` in a child process: the bag's writing off the
run's thread.

The recorder's work per message — canonical CDR, the reorder heap, MCAP records, zstd chunks —
is pure Python and holds the GIL; in a run whose nodes share the recorder's process
(``loading_run --in-process``, a headless run) it adds to every tick.  :class:`SessionProcess`
has the session's interface (``add_topic``, ``on_message``, ``counters``, ``close``) and hands
the messages, in batches of :attr:`SessionProcess.BATCH`, through a pipe to
``python -m bags.recording_process``, which runs the very same :class:`RecordingSession` (so
the file is byte for byte the one the session would write in this process).  The run's
process keeps only a list append per message and one pickled batch per few ticks; the child
uses the second core.

Protocol (stdin of the child, ``pickle`` frames): ``("topic", name, type_name, [qos …])`` and
``("msgs", [(name, data), …])`` (at most :attr:`SessionProcess.BATCH` messages or
:attr:`SessionProcess.MAX_HOLD_S` of wall time per frame); EOF ends the bag (the child flushes, finalises, prints one JSON
line of per-topic counters and exits 0).  The child prints ``ready`` once the file is open.  A
run that dies leaves the child an EOF: the bag is finalised with everything sent; what the
parent still held (at most one batch, 0.2 s of wall time) is lost.  A child that fails (a disk full, a bad path)
exits 1 with the error on stderr, which the parent raises as :class:`BagWriteError` at its next
send or at :meth:`SessionProcess.close`.
"""
from __future__ import annotations

import json
import os
import pickle
import select
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Optional, Union

from bags.errors import BagError, BagWriteError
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

    def __init__(self, path: Union[str, Path], reorder_window_s: float = 0.2,
                 chunk_period_s: float = 1.0, *, module: str = "bags.recording_process",
                 extra_args: tuple = ()) -> None:
        """``module``: the child's ``python -m`` module (its ``main`` serves :func:`serve`;
        a layer above may add work on the canonical bytes there, e.g. the run's summary
        series), ``extra_args`` its arguments after the session's three."""
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagWriteError(f"cannot create bag {self.path}: {exc.strerror}") from None
        self.proc = subprocess.Popen(
            [sys.executable, "-m", module, str(self.path), repr(float(reorder_window_s)),
             repr(float(chunk_period_s)), *map(str, extra_args)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.routes: dict[str, _RouteInfo] = {}
        self._received: dict[str, int] = {}
        self._batch: list = []
        self._sent = time.monotonic()     # when the last batch went
        self._ready = False
        self._final: Optional[dict[str, TopicCounters]] = None

    # -- the session's interface ---------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos=()) -> None:
        if topic in self.routes:
            return
        self.routes[topic] = _RouteInfo(type_name)
        self._received[topic] = 0
        self._send(("topic", topic, type_name, list(qos)))

    def on_message(self, topic: str, data: bytes) -> bytes:
        """Queue one serialized message; returns it as given (normalised in the child)."""
        self._received[topic] += 1
        batch = self._batch
        batch.append((topic, data if type(data) is bytes else bytes(data)))
        if len(batch) >= self.BATCH or time.monotonic() - self._sent > self.MAX_HOLD_S:
            self.flush()
        return data

    def flush(self) -> None:
        """Send the messages held here to the child."""
        self._sent = time.monotonic()
        if self._batch:
            batch, self._batch = self._batch, []
            self._send(("msgs", batch))

    def counters(self) -> dict[str, TopicCounters]:
        """Per-topic counters: received so far; late and malformed too once closed."""
        if self._final is not None:
            return self._final
        return {t: TopicCounters(received=n) for t, n in self._received.items()}

    def ready(self) -> bool:
        """The child has opened the bag (non-blocking); raises if it failed."""
        if not self._ready:
            if self.proc.poll() is not None:
                self._raise()
            readable, _, _ = select.select([self.proc.stdout], [], [], 0)
            if readable:
                line = self.proc.stdout.readline()
                if line.strip() != b"ready":
                    self._raise()
                self._ready = True
        return self._ready

    def close(self) -> None:
        """Send the rest, end the stream and wait for the finalised bag (idempotent)."""
        if self._final is not None:
            return
        self._final = self.counters()     # a failure below must not make a second close retry
        try:
            self.flush()
        except BagWriteError:
            pass
        try:
            self.proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        out = self.proc.stdout.read()      # the child writes a line or two: no pipe fills up
        err = self.proc.stderr.read()
        self.proc.wait()
        lines = [ln for ln in out.decode().splitlines() if ln.strip() and ln.strip() != "ready"]
        if self.proc.returncode != 0 or not lines:
            raise BagWriteError(f"{self.path}: the bag writer failed: {_last_line(err)}")
        self._final = {t: TopicCounters(**c) for t, c in json.loads(lines[-1]).items()}

    # -- internals -----------------------------------------------------------------------
    def _send(self, frame: Any) -> None:
        try:
            pickle.dump(frame, self.proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._raise()

    def _raise(self) -> None:
        self.proc.wait()
        err = self.proc.stderr.read() if self.proc.stderr else b""
        raise BagWriteError(f"{self.path}: the bag writer stopped (exit {self.proc.returncode}): {_last_line(err)}")


def _last_line(err: bytes) -> str:
    lines = [ln for ln in err.decode(errors="replace").splitlines() if ln.strip()]
    return lines[-1] if lines else "no message"


def _say(line: str, stream=None) -> None:
    """Print to the parent; a parent that died (a closed pipe) must not stop the bag's finalising."""
    try:
        print(line, file=stream or sys.stdout, flush=True)
    except OSError:
        pass


def serve(argv: list[str], on_canonical=None) -> int:
    """The child's loop: ``argv`` = PATH WINDOW_S CHUNK_S; every message goes through the
    session, and its canonical bytes (None: malformed) to ``on_canonical(topic, data)``."""
    from bags.recording import RecordingSession
    from bags.writer import BagWriter

    path, window, chunk = argv[:3]
    stdin = sys.stdin.buffer
    try:
        session = RecordingSession(BagWriter(path), reorder_window_s=float(window), chunk_period_s=float(chunk))
    except BagError as exc:
        _say(f"bag_record: {exc}", sys.stderr)
        return 1
    _say("ready")
    try:
        while True:
            try:
                frame = pickle.load(stdin)
            except EOFError:
                break
            if frame[0] == "msgs":
                on_message = session.on_message
                if on_canonical is None:
                    for topic, data in frame[1]:
                        on_message(topic, data)
                else:
                    for topic, data in frame[1]:
                        canon = on_message(topic, data)
                        if canon is not None:
                            on_canonical(topic, canon)
            else:
                session.add_topic(frame[1], frame[2], frame[3])
    finally:
        session.close()
    _say(json.dumps({t: asdict(c) for t, c in session.counters().items()}))
    return 0


def main(argv: Optional[list[str]] = None) -> int:
    """The child: ``python -m bags.recording_process PATH WINDOW_S CHUNK_S`` (see module doc)."""
    return serve(list(argv if argv is not None else sys.argv[1:]))


if __name__ == "__main__":
    # a parent's Ctrl-C reaches the whole process group: finish the bag at EOF instead
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
