"""Record ROS topics to MCAP: :class:`Recorder` (in-process) and ``bag_record`` (a process).

The recorder subscribes to every topic of :data:`msgs_py.topics.TOPICS` (or a given list)
with ``raw=True`` — the callback gets the serialized bytes, nothing is decoded — and hands
them to a :class:`~bags.recording.RecordingSession` (canonical CDR, log time = simulation
time, deterministic order, chunks cut by simulation time).  With ``discover=True`` it also
subscribes to topics that appear later (QoS adapted to the publishers, as rosbag2 does).

In-process (``loading_run --in-process``)::

    rec = Recorder(node, "run.mcap")   # adds subscriptions to an existing node
    ...spin the executor...
    rec.close()

As a child process (``loading_run``): ``bag_record -o run.mcap`` with the run's environment
(:func:`msgs_py.ros_env.isolated_ros_env`); it prints ``recording <path>`` once subscribed,
finalises the file on SIGINT/SIGTERM and prints ``bag written: <path> (<n> messages)``
(plus how many arrived late, if any: :class:`~bags.recording.RecordingSession`).
A SIGKILL leaves every finished chunk readable (``bag_info --recover``).

Subscriptions keep up to ``depth`` (default 1000) messages per topic so that a busy recorder
does not lose data.  The publishers must see the recorder before they publish volatile
topics: a launcher waits for ``Publisher.get_subscription_count()`` (or for the ``recording``
line) before starting the simulation.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Optional, Union

from bags.errors import BagError, BagWriteError
from bags.recording import RecordingSession
from bags.recording_process import SessionProcess
from bags.rosnode import StopFlag, make_executor, private_context
from bags.outputs import run_folder
from bags.writer import BagWriter, write_failure
from msgs_py import ros_env
from msgs_py import topics as tp
from msgs_py.cdr import normalize
from msgs_py.errors import CdrError
from msgs_py.ros import message_class, qos_profile
from msgs_py.version import add_version_argument

#: Topics of every ROS graph that a run does not need in its bag.
IGNORED_TOPICS = frozenset({"/rosout", "/parameter_events"})


def _inline_session(path: Path, *, reorder_window_s: float, chunk_period_s: float,
                    realtime: bool = False) -> RecordingSession:
    return RecordingSession(BagWriter(path), reorder_window_s=reorder_window_s, chunk_period_s=chunk_period_s,
                            realtime=realtime)


def default_bag_path(now: Optional[_dt.datetime] = None) -> Path:
    """``runs/record-YYYYmmdd-HHMMSS/record.mcap`` under the working directory (:mod:`bags.outputs`)."""
    return run_folder("record", now=now) / "record.mcap"


class Recorder:
    """Record topics of a ROS graph into an MCAP bag.

    Parameters
    ----------
    node_or_context : rclpy Node or Context
        An existing node to add the subscriptions to, or a context in which the recorder
        creates its own node ``bag_recorder`` (then :attr:`node` must be added to an executor).
    path : str or Path
        Output ``.mcap`` file.
    topics : iterable of str or TopicSpec, optional
        What to record; default every topic of the project table.
    discover : bool
        Also record topics not in the table as they appear (checked every 0.5 s wall time).
    reorder_window_s, chunk_period_s : float
        See :class:`~bags.recording.RecordingSession` (simulation seconds).
    depth : int
        History depth of the recorder's subscriptions (messages).
    writer : str
        ``"inline"`` (the session in this process) or ``"process"`` (in a child process, see
        :mod:`bags.recording_process`; the taps get the bytes as received, made canonical here
        only for a topic that has a tap and came through DDS).
    writer_module, writer_args : str, tuple
        The ``"process"`` writer's child module and its extra arguments
        (:class:`~bags.recording_process.SessionProcess`).
    listen : str, optional
        With ``writer="process"``: a stream address (:func:`msgs_py.stream.new_address`) on which
        the writer takes node processes' streams (:mod:`msgs_py.stream`); the node processes get
        it in :data:`msgs_py.stream.ENV`.  A topic a stream takes is no longer taken from DDS here
        once :meth:`drop_streamed` is called (after the start gate), and is subscribed again
        if that stream ends (a node restarted by hand publishes over DDS).
    realtime : bool
        A real-time run: the ``"process"`` writer never makes the run wait; what it cannot take is
        counted per topic (:mod:`bags.recording_process`) and the bag records its losses.
    """

    def __init__(self, node_or_context: Any, path: Union[str, Path],
                 topics: Optional[Iterable[Union[str, tp.TopicSpec]]] = None, *,
                 discover: bool = False, reorder_window_s: float = 0.2,
                 chunk_period_s: float = 1.0, depth: int = 1000, writer: str = "inline",
                 writer_module: str = "bags.recording_process", writer_args: tuple = (),
                 listen: Optional[str] = None, realtime: bool = False) -> None:
        from rclpy.node import Node
        if isinstance(node_or_context, Node):
            self.node, self._own_node = node_or_context, False
        else:
            self.node = Node("bag_recorder", context=node_or_context, enable_rosout=False,
                             start_parameter_services=False)
            self._own_node = True
        self.path = Path(path)
        self.depth = depth
        if writer not in ("inline", "process"):
            raise ValueError(f"writer must be 'inline' or 'process', got {writer!r}")
        #: the session writes the bag here ("inline") or in a child process ("process":
        #: :class:`bags.recording_process.SessionProcess`, the run's thread keeps a list append)
        self._remote = writer == "process"
        if listen is not None and not self._remote:
            raise ValueError("listen= (node streams) needs writer='process'")
        if self._remote:
            self.session = SessionProcess(self.path, reorder_window_s=reorder_window_s, chunk_period_s=chunk_period_s,
                                          module=writer_module, extra_args=tuple(writer_args), listen=listen,
                                          realtime=realtime)
        else:
            self.session = _inline_session(self.path, reorder_window_s=reorder_window_s, chunk_period_s=chunk_period_s,
                                           realtime=realtime)
        self._inline_failure: Optional[str] = None    # the inline writer's file failed (failure)
        self._subs: dict[str, Any] = {}
        self._local: set[str] = set()     # topics taken from an in-process node's outlets
        self._outlets: list[tuple[Any, list[str]]] = []   # (outlets, the topics taken from them)
        self._specs: dict[str, tuple] = {}  # topic -> (type_name, qos) it was subscribed with
        #: node -> the topics its stream (msgs_py.stream) takes; their DDS copies are not recorded
        self.streams: dict[str, list[str]] = {}
        self._streamed: set[str] = set()
        self._closed = False
        #: topic -> callable(data): also hands each recorded message's bytes (the canonical
        #: CDR the bag gets; a malformed message, which the bag drops, is not handed on) to it
        #: (the launcher's live summary, the live view), in the recorder's callback, without a
        #: second subscription
        self.taps: dict[str, Any] = {}
        specs = list(tp.TOPICS.values()) if topics is None else [
            t if isinstance(t, tp.TopicSpec) else tp.topic(t) for t in topics]
        for spec in specs:
            self.add_topic(spec.name, spec.type_name, spec.qos)
        self._timer = self.node.create_timer(0.5, self.discover_topics) if discover else None

    def add_topic(self, name: str, type_name: str, qos: tp.Qos) -> None:
        """Subscribe to ``name`` (``type_name``) as offered with ``qos``; idempotent."""
        if name in self._subs:
            return
        cls = message_class(type_name)
        self._specs[name] = (type_name, qos)
        self.session.add_topic(name, type_name, [qos])
        sub_qos = tp.Qos(depth=max(self.depth, qos.depth), reliable=qos.reliable,
                         transient_local=qos.transient_local)
        self._subs[name] = self.node.create_subscription(
            cls, name, lambda data, n=name: self._on_message(n, data), qos_profile(sub_qos), raw=True)

    def connect_local(self, outlets: Any) -> list[str]:
        """Take the volatile topics that ``outlets`` (a :class:`msgs_py.ros.outlets.Outlets`
        of a node in this process) publishes from its publish calls instead of DDS: the
        subscription goes, a sink takes the very bytes published (the one outbound path).
        Only topics the topic table gives to that node alone (``owner``) are taken: a topic any
        node may publish (``/diagnostics``) stays subscribed, so another process's messages on
        it are not lost; latched topics stay subscribed too (published before this call, a late
        joiner gets them from DDS).  Returns the topics taken."""
        from msgs_py.stream import streamed_topics
        taken = []
        for name in streamed_topics(outlets):
            if name not in self._subs:
                continue
            self.node.destroy_subscription(self._subs.pop(name))
            self._local.add(name)
            if self._remote:      # straight into the writer's next batch (SessionProcess.sink)
                outlets.connect(name, self.session.sink(name, self.taps))
            else:
                outlets.connect(name, lambda data, n=name: self._on_message(n, data, local=True))
            taken.append(name)
        if taken:
            if self._remote:
                outlets.add_flush(self.session.flush_due)
            self._outlets.append((outlets, taken))
        return taken

    def poll_streams(self, respawning: Iterable[str] = ()) -> list[tuple[str, str, list[str]]]:
        """Take the writer's stream events (``listen=``): a node's stream attached (its topics'
        DDS copies are no longer recorded) or ended (they are again, subscribed anew if
        :meth:`drop_streamed` had dropped them).  A node in ``respawning`` comes back with a
        stream of its own (``loading_run --respawn``: the same environment): when its stream
        ends its topics stay with the streams, so its new process's DDS copies, which may arrive
        before its new stream's attach event, are not recorded twice.  Returns the events."""
        if not self._remote or self.session.listen is None:
            return []
        events = self.session.stream_events()
        respawning = set(respawning)
        for kind, node, topics in events:
            if kind == "stream":
                self.streams[node] = topics
                self._streamed.update(topics)
            elif node in respawning:
                self.streams.pop(node, None)
            else:
                self.streams.pop(node, None)
                self._streamed.difference_update(topics)
                for name in topics:
                    if name not in self._subs and name in self._specs and not self._closed:
                        self.add_topic(name, *self._specs[name])
        return events

    def drop_streamed(self) -> list[str]:
        """Destroy the DDS subscriptions of the topics streams take (kept until now so that the
        start gate sees their publishers); returns them."""
        dropped = [name for name in sorted(self._streamed) if name in self._subs]
        for name in dropped:
            self.node.destroy_subscription(self._subs.pop(name))
        return dropped

    def _on_message(self, name: str, data: bytes, local: bool = False) -> None:
        if self._closed:          # a local sink after close (an in-process node's last words)
            return
        if not local and name in self._streamed:    # the node's stream brings the bag's copy
            return
        try:
            canon = self.session.on_message(name, data)
        except OSError as exc:    # the inline writer's file (a full disk): stop recording, keep what it has
            self._inline_failure = write_failure(self.path, exc)
            self._closed = True
            self.session.abandon()
            print(f"bag_record: {self._inline_failure}; recording stopped, the bag keeps what came before",
                  file=sys.stderr, flush=True)
            return
        tap = self.taps.get(name)
        if tap is not None and canon is not None:
            if self._remote and not local:   # DDS may pad a payload: the bag's bytes are canonical
                try:
                    canon = normalize(self.session.routes[name].type_name, data)
                except CdrError:
                    return
            tap(canon)

    def ready(self) -> bool:
        """The bag is open for writing (a ``"process"`` writer: its child has opened it)."""
        return not self._remote or self.session.ready()

    def failure(self) -> Optional[str]:
        """Why the bag's writer stopped mid-run (a ``"process"`` writer whose file failed: a full
        disk), naming the file and the error; None while it records."""
        return self.session.failure() if self._remote else self._inline_failure

    def discover_topics(self) -> list[str]:
        """Subscribe to newly seen topics (one type, at least one publisher); return them."""
        from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
        added = []
        for name, types in self.node.get_topic_names_and_types():
            if name in self._subs or name in IGNORED_TOPICS or len(types) != 1:
                continue
            infos = self.node.get_publishers_info_by_topic(name)
            if not infos:
                continue
            reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                           for i in infos)
            latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for i in infos)
            depth = max(i.qos_profile.depth for i in infos) or 10
            try:
                self.add_topic(name, types[0], tp.Qos(depth, reliable, latched))
            except (BagError, ImportError, AttributeError, ValueError):
                continue  # a type this environment cannot load: skip it
            added.append(name)
        return added

    def publisher_counts(self) -> dict[str, int]:
        """Matched publishers per recorded topic (1 for a topic taken from local outlets)."""
        counts = {n: s.get_publisher_count() for n, s in self._subs.items()}
        counts.update((n, 1) for n in self._local | (self._streamed - set(self._subs)))
        return counts

    @property
    def received(self) -> int:
        """Messages received so far (all topics)."""
        return sum(c.received for c in self.session.counters().values())

    def close(self) -> Path:
        """Stop subscribing and finalise the bag (idempotent); return its path."""
        if self._timer is not None:
            self.node.destroy_timer(self._timer)
            self._timer = None
        for sub in self._subs.values():
            self.node.destroy_subscription(sub)
        self._subs.clear()
        self._closed = True
        for outlets, taken in self._outlets:     # an in-process node's last words go to DDS alone
            for name in taken:
                outlets.disconnect(name)
            if self._remote:
                outlets.remove_flush(self.session.flush_due)
        self._outlets.clear()
        try:
            self.session.close()
        except OSError as exc:        # the inline writer's last chunk or summary (a full disk)
            self._inline_failure = self._inline_failure or write_failure(self.path, exc)
            self.session.abandon()
        finally:
            if self._own_node:
                self.node.destroy_node()
                self._own_node = False
        if self._inline_failure is not None:
            raise BagWriteError(self._inline_failure)
        return self.path


def drain(executor: Any, recorder: Recorder, quiet_s: float = 0.2, limit_s: float = 3.0
          ) -> None:
    """Spin until no message arrived for ``quiet_s`` (at most ``limit_s``): take what DDS has
    already delivered before the file is closed."""
    import time
    deadline = time.monotonic() + limit_s
    last, quiet_since = recorder.received, time.monotonic()
    while time.monotonic() < deadline and time.monotonic() - quiet_since < quiet_s:
        executor.spin_once(timeout_sec=0.02)
        if recorder.received != last:
            last, quiet_since = recorder.received, time.monotonic()


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``bag_record``: record until SIGINT/SIGTERM, then finalise the bag."""
    parser = argparse.ArgumentParser(prog="bag_record", description=__doc__.splitlines()[0])
    add_version_argument(parser)
    parser.add_argument("-o", "--output", type=Path, default=None,
                        help="output .mcap (default bags/run-<time>.mcap)")
    parser.add_argument("--topics", nargs="+", default=None,
                        help="topics to record (default: every topic of msgs_py.topics)")
    parser.add_argument("--discover", action="store_true",
                        help="also record topics that are not in the project table")
    parser.add_argument("--domain-id", type=int, default=None,
                        help="ROS domain id (default: ROS_DOMAIN_ID)")
    parser.add_argument("--events-executor", action="store_true",
                        help="use rclpy's experimental EventsExecutor")
    parser.add_argument("--duration", type=float, default=None,
                        help="stop after this many wall seconds")
    args, ros_args = parser.parse_known_args(argv)
    path = args.output or default_bag_path()
    stop = StopFlag().install()
    ros_env.die_with_parent()          # loading_run's bag_record child: a SIGTERM (the bag finalised) when it dies
    try:
        with private_context(ros_args or None, args.domain_id) as ctx:
            recorder = Recorder(ctx, path, args.topics, discover=args.discover)
            executor = make_executor(ctx, args.events_executor)
            executor.add_node(recorder.node)
            print(f"recording {path}", flush=True)
            import time
            end = None if args.duration is None else time.monotonic() + args.duration
            try:
                while not stop.is_set and (end is None or time.monotonic() < end) and recorder.failure() is None:
                    executor.spin_once(timeout_sec=0.1)
                if recorder.failure() is None:
                    drain(executor, recorder)
            finally:
                n = recorder.received
                late = sum(c.late for c in recorder.session.counters().values())
                try:
                    recorder.close()      # (a session in a child process has its final counters now)
                finally:
                    executor.shutdown()
                repeats = sum(c.repeats for c in recorder.session.counters().values())
    except (BagError, KeyError) as exc:
        print(f"bag_record: {exc}", file=sys.stderr)
        return 1
    late_note = f", {late} late (written at the last released log time)" if late else ""
    if repeats:
        late_note += f", {repeats} re-sent ticks recorded once (the simulator's start-up repeat)"
    print(f"bag written: {path} ({n} messages{late_note})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
