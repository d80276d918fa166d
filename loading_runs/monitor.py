"""Run supervision for ``loading_run``: monitor node, recorder, child processes, summary.

The monitor sits in the launcher's process with the recorder's raw subscriptions on the
same node.  It opens the start gate (``/revolt_sim/start``) once the recorder has matched
every publisher, watches ``/fsm/status`` for the end of the operation, polls the children
and the wall clock on a timer, and completes a future that the executor spins on (the
executor's own loop, not one Python ``spin_once`` per message).

Faults: a child that exits is reported by name with its exit code, the sim time and the
tail of its log; the run then ends (or, with ``keep_going``, goes on, unless the node is one
the run cannot go on without: :data:`~.graph.ESSENTIAL`) and exits non-zero;
in every case the bag is finalised before the summary is read from it.  A ``bag_record``
child that dies does not stop the run: its completed chunks are recovered at the end.
The FSM's state changes are printed with their reasons (HOLD says why).
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from msgs_py import ros_env
from msgs_py import topics as T
from msgs_py.codecs import decode_fsm_status, encode_empty, encode_time
from msgs_py.ros import message_class, qos_profile
from msgs_py.ros.runtime import make_executor

from rclpy.node import Node

from revolt_model import load_params
from revolt_sim_node.sim_tick import NODE_NAME as SIM_NODE
from .completion import SETTLE, Completion
from .graph import ESSENTIAL
from .summary import SummaryTap, realtime_line, summary_from_bag

#: Topics whose publishers must be matched before the first tick (one per node at least).
GATE_TOPICS = (T.CLOCK_TOPIC.name, T.SHIP_ODOM.name, T.CRANE_TIP.name, T.SPREADER_ODOM.name, T.WINCH_STATE.name,
               T.JOINT_RATE_CMD.name, T.WINCH_SPEED_CMD.name, T.FSM_STATUS.name)


def gate_topics_of(node: str) -> list[str]:
    """The gate topics ``node`` publishes (an external node's, ``loading_run --without``)."""
    return [tp for tp in GATE_TOPICS if T.TOPICS[tp].owner == node]


class MonitorNode(Node):
    """Watches the FSM and the simulator; decides when the run is over.

    On the decision that completes the operation (:class:`~.completion.Completion`) it sends
    the run's last tick to the simulator (``/revolt_sim/stop``, ``settle`` s ahead); the run
    is over when the simulator has answered that tick and published ``finished``."""

    def __init__(self, scenario, *, settle: float = SETTLE, context=None):
        super().__init__("loading_monitor", context=context)
        self.scenario = scenario
        self.completion = Completion(scenario.duration, settle)
        self.sim_finished = False
        self.sim_error = ""               # the simulator's ERROR that ended the run, if any
        self.finished_values: dict[str, str] = {}    # the simulator's 'finished' diagnostic
        self.last_t = 0.0
        self.state = ""
        self.reason = ""
        self.first_status = math.nan      # time.monotonic() of the first /fsm/status (tick 0 answered)
        self.first_status_cpu = math.nan  # time.process_time() then (this process's CPU, all threads)
        self.on_done = None
        self.say = lambda *a: None
        sub = lambda spec, cb: self.create_subscription(message_class(spec), spec.name, cb, qos_profile(spec))  # noqa: E731
        self._subs = [self.create_subscription(message_class(T.FSM_STATUS), T.FSM_STATUS.name, self._on_fsm,
                                               qos_profile(T.FSM_STATUS), raw=True),   # every tick: msgs_py.codecs
                      sub(T.DIAGNOSTICS, self._on_diag)]
        pub = lambda spec: self.create_publisher(message_class(spec), spec.name, qos_profile(spec))  # noqa: E731
        self.pub_start = pub(T.SIM_START)
        self.pub_stop = pub(T.SIM_STOP)

    def open_gate(self) -> None:
        """The start gate: the simulator publishes its first tick."""
        self.pub_start.publish(encode_empty())

    def _on_fsm(self, data):
        if not self.state:
            self.first_status = time.monotonic()
            self.first_status_cpu = time.process_time()
        st = decode_fsm_status(data)
        self.last_t = max(self.last_t, st.t)
        if st.state != self.state:
            self.say(f"t = {st.t:.2f} s: fsm {st.state} ({st.reason})")
        self.state, self.reason = st.state, st.reason
        if self.completion.update(st.t, st.state, st.since):
            self.pub_stop.publish(encode_time(self.completion.end_time))
        if self.on_done is not None and self.done():
            self.on_done()

    def _on_diag(self, msg):
        for s in msg.status:
            if s.name == SIM_NODE and s.message == "finished":
                self.sim_finished = True
                self.finished_values = {kv.key: kv.value for kv in s.values}
            elif s.name == SIM_NODE and s.message.startswith("simulation diverged"):
                self.sim_error = s.message
        if self.on_done is not None and self.done():
            self.on_done()

    @property
    def end_time(self) -> float:
        """Sim time up to which the run counts (completion + settle, or the scenario end)."""
        return self.completion.end_time

    def done(self) -> str:
        """Why the run is over, or '' while it goes on."""
        if self.sim_finished:
            return self.completion.reason()
        if self.state == "ABORTED":
            return f"operation aborted ({self.reason})"
        return ""


class Child:
    """One child process (a node, or the recorder) with its log and pid files in ``run_dir``."""

    def __init__(self, name: str, argv: list[str], run_dir: Path, env: dict):
        self.name = name
        self.argv, self.env, self.run_dir = list(argv), env, Path(run_dir)
        self.log_path = run_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")
        self._spawn()

    def _spawn(self) -> None:
        # the child asks for SIGTERM at the launcher's death itself (ros_env.die_with_parent): no
        # preexec_fn, which is not safe in this threaded process
        self.proc = subprocess.Popen(self.argv, env=dict(self.env, **{ros_env.PARENT_PID_ENV: str(os.getpid())}),
                                     stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)
        (self.run_dir / f"{self.name}.pid").write_text(f"{self.proc.pid}\n")

    def restart(self) -> None:
        """Start the (exited) process again, as first started: the same argv and environment (a
        node's stream to the bag writer included: nothing it publishes is lost to discovery),
        its log appended to, its pid file rewritten."""
        self._log.write(f"\n--- {self.name} restarted by loading_run (--respawn) ---\n".encode())
        self._log.flush()
        self._spawn()

    @classmethod
    def node(cls, name: str, module: str, params_file: Path, run_dir: Path, env: dict) -> "Child":
        return cls(name, [sys.executable, "-m", module, "--ros-args", "--params-file", str(params_file)], run_dir, env)

    def poll(self):
        return self.proc.poll()

    def interrupt(self) -> None:
        """Ask the process to end (SIGINT: a node's clean shut-down), without waiting for it."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)

    def stop(self, timeout: float = 5.0) -> None:
        """End the process: SIGINT (unless :meth:`interrupt` sent it already), ``timeout`` s for it
        to exit, then SIGKILL; its log closed."""
        self.interrupt()
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._log.close()

    def tail(self, n: int = 15) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(lines[-n:])


def stop_all(children, timeout: float = 5.0) -> None:
    """Stop every child at once: each gets its SIGINT before the first is waited for, so their
    shut-downs (a node's clean-up and its interpreter's exit, ~1 s each on a 2-core machine)
    overlap instead of adding up; each still gets ``timeout`` s before SIGKILL."""
    for c in children:
        c.interrupt()
    for c in children:
        c.stop(timeout)


RECORDER = "bag_record"
#: Why a run ends at the death of each :data:`~.graph.ESSENTIAL` node, ``--keep-going`` or not.
ESSENTIAL_WHY = {SIM_NODE: "the plant's state died with it",
                 "fsm_node": "the operation's progress died with it, and the controllers tick on its status"}


class GraphRun:
    """One ``loading_run`` of the node graph: start it, record it, watch it, stop it when
    the operation is complete, print the summary.  :meth:`run` does it all; the named state
    (:attr:`failure`, :attr:`reason`, :attr:`dead`, :attr:`timing`) is what a test or a
    caller inspects afterwards.

    ``keep_going``: a dead controller is reported but does not end the run (a dead
    :data:`~.graph.ESSENTIAL` node, the simulator or fsm_node, still does, at once).  ``recorder_process``:
    record in a ``bag_record`` child (its death does not end the run; the bag is recovered).
    ``external``: nodes the run does not start (``loading_run --without``): the gate waits
    up to ``start_timeout`` s for their topics' publishers, then opens without them (the
    simulator's start wait and watchdog take it from there: docs/interfaces.md).
    ``live``: a :class:`bags.live.LiveServer` (``--foxglove``) that serves every topic as the
    recorder receives it (its taps), or from its own subscriptions when no recorder is here.
    ``respawn``: nodes (of :data:`~.graph.RESPAWNABLE`) started again ``respawn_delay`` wall s
    after they exit, as ROS 2 launch's ``respawn``/``respawn_delay`` (:meth:`Child.restart`); the
    death is still reported and the run still exits non-zero.
    """

    #: Wall time between "every gate topic matched" and opening the start gate (s): let
    #: the other side of discovery settle.
    GATE_SETTLE = 0.3
    #: A graph whose sim time does not advance for this long (wall s) has stalled.
    STALL_LIMIT = 30.0

    def __init__(self, *, scenario, params, params_file, run_dir, env, in_process, bag, settle, say,
                 keep_going: bool = False, recorder_process: bool = False, external=(), start_timeout: float = 10.0,
                 live=None, respawn=(), respawn_delay: float = 1.0):
        self.scenario, self.params, self.params_file = scenario, params, params_file
        self.run_dir, self.env, self.in_process = Path(run_dir), env, bool(in_process)
        self.bag = None if bag is None else Path(bag)
        self.settle, self.say = settle, say
        self.keep_going, self.recorder_process = bool(keep_going), bool(recorder_process)
        self.external = tuple(external)
        self.start_timeout = float(start_timeout)
        self._external_late = False       # the gate opened without an external node's topics
        self.live = live                  # a bags.live.LiveServer to feed (--foxglove), or None
        self.respawn, self.respawn_delay = tuple(respawn), float(respawn_delay)
        self.respawned: dict[str, list[str]] = {}    # node -> the reports of its deaths it was restarted after
        self._respawn_at: dict[str, float] = {}      # node -> time.monotonic() its restart is due
        self.children: list[Child] = []
        self.nodes: list = []
        self.recorder = None
        self.monitor: MonitorNode | None = None
        self.failure = ""                 # why the run failed ('' = it did not)
        self.reason = ""                  # why it ended
        self.dead: dict[str, str] = {}    # child name -> report
        self.started = False              # the start gate is open
        #: time.monotonic() marks of the run's phases (one clock for every process on the
        #: machine: a caller that timed the exec can subtract): ``main`` (set by the launcher),
        #: ``start`` (this object), ``imported`` (the nodes' code loaded, in-process), ``nodes``
        #: (nodes built / children started), ``matched`` (every gate topic's publisher matched and
        #: the recorder ready: the gate's settle begins), ``gate`` (start gate opened), ``first_tick`` (the
        #: FSM's answer to tick 0 seen), ``end`` (the simulator's ``finished`` seen: the last
        #: tick), ``children_stopped`` (every child exited), ``stopped`` (bag finalised, context shut down),
        #: ``summarised`` (the summary's figures computed), ``checked`` (the bag's completeness
        #: check), ``summary`` (printed).  :meth:`timing_report` adds each node process's own marks
        #: (``msgs_py.ros.runtime.node_main``) when the launcher asked for them.
        self.timing = {"start": time.monotonic(), "first_tick": math.nan, "end": math.nan}
        self.stepping_cpu = math.nan      # s, this process's CPU over the stepping (see _spin)
        self._gate_since = math.nan
        self._stream_since = math.nan     # when the bag was open and a node's stream still missing
        self._stream_late = False         # the gate opened without a node's stream (its topics over DDS)
        self._external_since = math.nan
        self._progress = (-1.0, time.monotonic())   # (sim time, wall time it was last seen to change)
        self._probes: dict = {}
        self._streaming = False           # node processes stream to the bag writer (msgs_py.stream)
        self._ours: list[str] = []        # the run's own nodes (not --without)
        self._done = None
        self._realtime = bool(params["revolt_sim_node"]["ros__parameters"].get("realtime"))
        self.bag_failure = ""             # why the bag's writer stopped mid-run (a full disk), naming the file
        self.wall_limit = max(120.0, 10.0 * scenario.duration)   # a hung graph must not hang the caller

    # -- start -----------------------------------------------------------------------
    def _start(self, context) -> None:
        from bags.recorder import Recorder

        from .graph import MODULES, make_nodes, node_class, run_nodes

        nodes = run_nodes(self.scenario)
        if self.in_process:
            for n in nodes:       # the nodes' code (the phase "imports" of --timing-json)
                node_class(n)
        self.timing["imported"] = time.monotonic()

        if self.bag is not None:
            self.bag.parent.mkdir(parents=True, exist_ok=True)
        self.monitor = monitor = MonitorNode(self.scenario, settle=self.settle, context=context)
        monitor.say = self.say
        ours = [n for n in nodes if n not in self.external]
        if self.bag is not None and not self.recorder_process:
            # the bag's writing in a child process (the run's thread keeps a list append), which
            # also takes the summary's series from the bag's bytes (runs.recording_child); in a
            # multi-process run the node processes stream what they publish straight to it
            # (msgs_py.stream) — unless the live view wants every message here
            self._tap_file = self.run_dir / "summary-tap.npz"
            self._streaming = not self.in_process and self.live is None
            listen = None
            if self._streaming:
                from msgs_py.stream import ENV, MODE_ENV, new_address
                listen = new_address()
                # lockstep: a node's stream waits for a slow writer (the graph slows, nothing is
                # lost); real time: it never waits and counts what the writer could not take
                self.env = dict(self.env, **{ENV: listen, MODE_ENV: "realtime" if self._realtime else "lockstep"})
            self.recorder = Recorder(monitor, self.bag, writer="process",
                                     writer_module="loading_runs.recording_child",
                                     writer_args=(self._tap_file,), listen=listen, realtime=self._realtime)
        else:     # no in-process recorder: match publishers with plain probes on the gate topics
            self._probes = {tp: monitor.create_subscription(message_class(T.TOPICS[tp]), tp, lambda m: None,
                                                            qos_profile(T.TOPICS[tp]), raw=True) for tp in GATE_TOPICS}
        if self.bag is not None and self.recorder_process:
            # the EventsExecutor, as the nodes' (a message costs ~0.05 ms there against ~0.5 ms
            # with the SingleThreadedExecutor, which let the recorder fall seconds behind the graph)
            self.children.append(Child(RECORDER, [sys.executable, "-m", "bags.recorder", "-o", str(self.bag),
                                                  "--events-executor"],
                                       self.run_dir, self.env))
        if self.live is not None:     # --foxglove: the recorder's bytes (its taps), else its own subscriptions
            if self.recorder is not None:
                self.live.attach(self.recorder)
            else:
                self.live.subscribe(monitor)
        self._ours = ours
        if self.in_process:
            self.nodes = make_nodes(self.params, context=context, names=ours)
            for node in self.nodes:     # one outbound path: the bytes the nodes publish, no DDS copy
                if self.recorder is not None:
                    self.recorder.connect_local(node.outlets)
        else:
            self.children += [Child.node(n, MODULES[n], self.params_file, self.run_dir, self.env) for n in ours]

    def _publisher_counts(self) -> dict:
        if self.recorder is not None:
            return self.recorder.publisher_counts()
        return {tp: sub.get_publisher_count() for tp, sub in self._probes.items()}

    def _recorder_ready(self) -> bool:
        """The bag is open (the in-process recorder's writer; with node streams, every node process
        of the run has attached its stream) or the bag_record child subscribes to every gate topic
        (seen from the monitor)."""
        if self.recorder is not None:
            if not self.recorder.ready():
                return False
            if self._streaming:
                self.recorder.poll_streams(respawning=self.respawn)
                missing = [n for n in self._ours if n not in self.recorder.streams]
                return not missing or self._stream_given_up(missing)
            return True
        if not (self.bag is not None and self.recorder_process):
            return True
        return all(any(i.node_name == "bag_recorder" for i in self.monitor.get_subscriptions_info_by_topic(tp))
                   for tp in GATE_TOPICS)

    def _stream_given_up(self, missing: list[str]) -> bool:
        """Whether the gate may open without the streams of ``missing`` nodes: a node that could
        not reach the writer's socket (a writer slow to start on a loaded machine: the node
        tries for 10 s, then publishes to DDS only) is recorded from its DDS topics, which the
        recorder subscribes to until a stream takes them.  Given up 1.5 x ``start_timeout`` after
        the bag was open, said once on stderr; waiting for ever stalled the run at tick 0."""
        now = time.monotonic()
        if not math.isfinite(self._stream_since):
            self._stream_since = now
        if now - self._stream_since < 1.5 * self.start_timeout:
            return False
        if not self._stream_late:
            self._stream_late = True
            print(f"loading_run: warning: no stream to the bag writer from {', '.join(missing)} after "
                  f"{1.5 * self.start_timeout:g} s: recording its topics over DDS (a slow subscriber can miss "
                  f"messages there; bag_info --check tells)", file=sys.stderr, flush=True)
        return True

    def _try_open_gate(self, now: float) -> None:
        counts = self._publisher_counts()
        external = {tp for n in self.external for tp in gate_topics_of(n)}
        if not (all(counts.get(tp, 0) > 0 for tp in GATE_TOPICS if tp not in external) and self._recorder_ready()):
            return
        if not self._external_wait(now, [tp for tp in sorted(external) if counts.get(tp, 0) == 0]):
            return
        if not math.isfinite(self._gate_since):
            self._gate_since = now
            self.timing["matched"] = time.monotonic()
        elif now - self._gate_since > self.GATE_SETTLE:
            if self._streaming:        # from now on the streams bring those topics' messages
                self.recorder.drop_streamed()
            self.monitor.open_gate()
            self.started = True
            self.timing["gate"] = time.monotonic()
            self.say("all nodes up; recording; first tick")
            for probe in self._probes.values():   # a probe would take every message of the run
                self.monitor.destroy_subscription(probe)
            self._probes.clear()

    def _external_wait(self, now: float, unmatched: list[str]) -> bool:
        """Whether the gate may open as far as external nodes go: all their gate topics have
        publishers, or ``start_timeout`` has passed since the run's own nodes were up."""
        if not self.external:
            return True
        if not math.isfinite(self._external_since):
            self._external_since = now
            self.say(f"waiting up to {self.start_timeout:g} s (start_timeout) for the external " + ", ".join(
                f"{n} (publishing {', '.join(gate_topics_of(n))})" for n in self.external) +
                f" in domain {self.env['ROS_DOMAIN_ID']} (docs/interfaces.md)")
        if not unmatched:
            return True
        if now - self._external_since < self.start_timeout:
            return False
        if not self._external_late:
            self._external_late = True
            print(f"loading_run: nothing publishes {', '.join(unmatched)} after start_timeout = {self.start_timeout:g} s: "
                  f"starting without it (the simulator holds the actuators nobody commands)", file=sys.stderr, flush=True)
        return True

    # -- watch -----------------------------------------------------------------------
    def _check(self) -> None:
        """Every 50 ms and on every FSM status: start gate, children, progress, limits."""
        if self._done.done():          # stopping: children exit on purpose now
            return
        now = time.monotonic()
        monitor = self.monitor
        if not self.started:
            self._try_open_gate(now)
        elif self._streaming:    # a stream that ended (its node died): the topics back on DDS, unless it respawns
            self.recorder.poll_streams(respawning=self.respawn)
        self.reason = self.reason or monitor.done()
        for c in self.children:
            code = c.poll()
            if code is None or c.name in self.dead:
                continue
            if c.name == SIM_NODE and code == 0 and monitor.completion.complete:
                monitor.sim_finished = True     # it finished the run (its 'finished' may still be on its way)
                self.reason = self.reason or monitor.done()
                continue
            what = "recorder" if c.name == RECORDER else "node"
            self.dead[c.name] = (f"{what} '{c.name}' exited with code {code} at sim time {monitor.last_t:.2f} s; "
                                 f"log {c.log_path}:\n{c.tail()}")
            if c.name == RECORDER:
                print(f"loading_run: {self.dead[c.name]}\nloading_run: the simulation goes on; the bag's completed "
                      f"chunks will be recovered", file=sys.stderr, flush=True)
            elif c.name in self.respawn:
                self._respawn_at[c.name] = now + self.respawn_delay
                print(f"loading_run: {self.dead[c.name]}\nloading_run: --respawn: restarting it in "
                      f"{self.respawn_delay:g} s (then call {T.FSM_RESUME.name})", file=sys.stderr, flush=True)
            elif self.keep_going and c.name not in ESSENTIAL:
                print(f"loading_run: {self.dead[c.name]}\nloading_run: --keep-going: the run goes on (restart the "
                      f"node, then call {T.FSM_RESUME.name})", file=sys.stderr, flush=True)
            else:
                self.failure = self.dead[c.name]
                if self.keep_going:
                    print(f"loading_run: --keep-going: the run cannot go on without {c.name} "
                          f"({ESSENTIAL_WHY[c.name]}); it ends", file=sys.stderr, flush=True)
        for c in self.children:
            if c.name in self._respawn_at and now >= self._respawn_at[c.name]:
                del self._respawn_at[c.name]
                self.respawned.setdefault(c.name, []).append(self.dead.pop(c.name))
                c.restart()
                print(f"loading_run: {c.name} restarted at sim time {monitor.last_t:.2f} s (pid {c.proc.pid})",
                      file=sys.stderr, flush=True)
        if monitor.last_t != self._progress[0]:
            self._progress = (monitor.last_t, now)
        elif now - self._progress[1] > self.STALL_LIMIT:
            self.failure = (f"no progress for {self.STALL_LIMIT:.0f} s of wall time at sim time {monitor.last_t:.2f} s "
                            f"(graph stalled)")
        if monitor.sim_error:
            self.failure = monitor.sim_error
        if self.recorder is not None and not self.bag_failure:
            why = self.recorder.failure()
            if why is not None:      # the bag cannot record the rest: stop the graph now, keep what it holds
                self.bag_failure = why
                self.failure = f"the bag's writer stopped at sim time {monitor.last_t:.2f} s: {why}; the run was stopped"
        if time.monotonic() - self.timing["start"] > self.wall_limit:
            self.failure = f"wall-time limit {self.wall_limit:.0f} s exceeded at sim time {monitor.last_t:.2f} s"
        self.reason = self.reason or monitor.done()
        if (self.failure or self.reason) and not self._done.done():
            self._done.set_result(True)

    def _spin(self, context) -> None:
        from rclpy.task import Future

        self._done = Future()
        timer = self.monitor.create_timer(0.05, self._check)
        self.monitor.on_done = self._check   # the FSM status callback ends the run promptly, not only the timer
        # EventsExecutor: add the nodes once every entity exists (entities created on a node
        # after add_node were not always picked up in this rclpy build)
        self.executor = executor = make_executor(context=context)
        for n in [self.monitor] + self.nodes:
            executor.add_node(n)

        def on_sigterm(signum, frame):
            raise KeyboardInterrupt
        previous = signal.signal(signal.SIGTERM, on_sigterm)
        try:
            while not self._done.done():
                # a finite timeout: EventsExecutor's spin_until_future_complete(timeout=None)
                # busy-waits without running callbacks in this rclpy build (measured)
                executor.spin_until_future_complete(self._done, timeout_sec=1.0)
        except KeyboardInterrupt:   # Ctrl-C or SIGTERM: stop the graph, keep the bag
            self.failure = f"interrupted at sim time {self.monitor.last_t:.2f} s; the bag is finalised"
            if not self._done.done():
                self._done.set_result(True)
        finally:
            signal.signal(signal.SIGTERM, previous)
        self.timing["end"] = time.monotonic()
        self.timing["first_tick"] = self.monitor.first_status
        # the stepping's CPU time of this process (every node's with --in-process): unlike the wall
        # time it does not count what the machine gave to others
        self.stepping_cpu = time.process_time() - self.monitor.first_status_cpu
        self.monitor.on_done = None
        self.monitor.destroy_timer(timer)

    # -- stop ------------------------------------------------------------------------
    def _stop(self) -> None:
        """Stop the simulator, the children, drain and finalise the bag.  Not interruptible:
        a second Ctrl-C would lose the bag's summary."""
        from bags.recorder import drain

        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        for n in self.nodes:          # in-process: stop the simulator so the recorder can drain
            if hasattr(n, "stop"):
                n.stop()
        stop_all(self.children)
        self.timing["children_stopped"] = time.monotonic()
        if self.recorder is not None:
            try:
                drain(self.executor, self.recorder)
            except KeyboardInterrupt:
                pass
            self._close_recorder()

    def _close_recorder(self) -> None:
        """Finalise the bag (idempotent); a writer that failed is the run's failure, not a traceback."""
        from bags.errors import BagWriteError
        try:
            self.recorder.close()
        except BagWriteError as exc:
            if not self.bag_failure:
                self.bag_failure = str(exc)
                self.failure = self.failure or f"the bag's writer failed: {exc}"

    def run(self) -> int:
        """Start, watch, stop, summarise; the exit code (0: the run did what the scenario asks)."""
        from rclpy.context import Context

        context = Context()
        context.init(domain_id=int(self.env["ROS_DOMAIN_ID"]))
        try:
            self._start(context)
            self.timing["nodes"] = time.monotonic()
            self._spin(context)
            self._stop()
        finally:
            if self.recorder is not None:
                self._close_recorder()        # idempotent: the bag is finalised whatever happened
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            stop_all(self.children)
            for n in self.nodes:
                n.destroy_node()
            context.try_shutdown()
            self.timing["stopped"] = time.monotonic()
        code = self._report()
        self.timing["summary"] = time.monotonic()
        return code

    # -- report ----------------------------------------------------------------------
    @property
    def wall_time(self) -> float:
        """s of wall time from the first tick (the FSM's answer to it) to the last (the
        simulator's ``finished``): the stepping."""
        return self.timing["end"] - self.timing["first_tick"] if math.isfinite(self.timing["end"]) else math.nan

    def timing_report(self) -> dict:
        """The ``--timing-json`` content: the marks (:attr:`timing`) and the stepping wall time."""
        marks = {k: v for k, v in self.timing.items() if math.isfinite(v)}
        nodes = {}
        folder = self.env.get(ros_env.TIMING_DIR_ENV, "")
        for c in self.children if folder else ():
            try:
                nodes[c.name] = json.loads((Path(folder) / f"{c.name}.timing.json").read_text())
            except (OSError, ValueError):
                pass
        return {"clock": "time.monotonic", "in_process": self.in_process, "recorded": self.bag is not None,
                "marks": marks, "node_marks": nodes, "stepping_s": self.wall_time if math.isfinite(self.wall_time) else None,
                "stepping_cpu_s": self.stepping_cpu if math.isfinite(self.stepping_cpu) else None,
                "sim_time_s": self.monitor.last_t if self.monitor is not None else None}

    def _write_summary(self, lines) -> None:
        """The printed summary, also as ``summary.txt`` in the run's folder beside its bag and logs."""
        text = "\n".join(lines) + "\n"
        if self.failure:
            text = f"FAILED: {self.failure}\n" + text
        try:
            (self.run_dir / "summary.txt").write_text(text)
        except OSError as exc:          # the summary is on the terminal already; the bag is closed
            print(f"loading_run: could not write {self.run_dir / 'summary.txt'}: {exc.strerror or exc}",
                  file=sys.stderr)

    def _report(self) -> int:
        from bags.completeness import run_report
        from bags.reader import BagReader, recover

        monitor, bag, wall = self.monitor, self.bag, self.wall_time
        if not self.failure and (self.dead or self.respawned):
            self.failure = "; ".join([r.splitlines()[0] for r in self.dead.values()] +
                                     [r.splitlines()[0] + " (respawned)" for rs in self.respawned.values() for r in rs])
        if self.failure:
            print(f"loading_run: FAILED: {self.failure}", file=sys.stderr)
        self.say(f"run ended: {self.reason or 'failure'}")
        realtime = self.params["revolt_sim_node"]["ros__parameters"].get("realtime")
        if bag is None:
            print(f"not recorded (--no-bag): sim time {monitor.last_t:.2f} s, wall time {wall:.2f} s "
                  f"({monitor.last_t / wall:.1f}x real time), final state {monitor.state}")
            if realtime:
                print(realtime_line(monitor.finished_values))
            return 1 if self.failure else 0
        model = load_params(self.scenario.params_file).replace(container__top_centre=tuple(self.scenario.target))
        if self.recorder is not None and self.bag_failure:    # the writer stopped: the bag is what it kept
            print(f"loading_run: the bag keeps what was written before its writer stopped: bag_info {bag} shows it, "
                  f"bag_info --recover OUT.mcap rewrites its readable part", file=sys.stderr)
            _, check_lines = run_report(bag, model.simulation.control_period)
            lines = check_lines + [f"bag: {bag} (not finished: {self.bag_failure})"]
            for line in lines:
                print(line)
            self._write_summary(lines)
            return 1
        if self.recorder is not None:      # the series the bag writer took from the recorded bytes
            tap = SummaryTap.load(self._tap_file)
            self._tap_file.unlink(missing_ok=True)      # the writer's hand-over, not a result of the run
            summary = tap.summary(self.scenario, model, wall_time=wall, end_time=monitor.end_time)
        else:
            if not BagReader(bag).summary().complete:   # the bag_record child died: keep its chunks
                damaged, bag = bag, bag.with_name(bag.stem + "-recovered.mcap")
                fixed = recover(damaged, bag)
                print(f"loading_run: bag {damaged} was not finalised; recovered {fixed.message_count} messages "
                      f"(sim time up to {(fixed.end_ns or 0) * 1e-9:.2f} s) into {bag}", file=sys.stderr)
            summary = summary_from_bag(bag, self.scenario, model, wall_time=wall, end_time=monitor.end_time)
        lines = list(summary.lines())
        if realtime:
            lines.append(realtime_line(monitor.finished_values))
        self.timing["summarised"] = time.monotonic()
        bag_complete, check_lines = run_report(bag, model.simulation.control_period)   # header stamps only
        self.timing["checked"] = time.monotonic()
        lines += check_lines
        if self.recorder is not None:
            lost = {t: c.lost for t, c in self.recorder.session.counters().items() if c.lost}
            if realtime or lost:          # lockstep waits for the recorder: it cannot lose a message
                lines.append(losses_line(lost))
        lines.append(f"bag: {bag}")
        for line in lines:
            print(line)
        self._write_summary(lines)
        if self.failure:
            return 1
        if not realtime and not bag_complete:     # a lockstep run's bag must hold every tick once
            return 1
        if self.scenario.job:
            return 0 if summary.job_done else 1
        return 0 if summary.landed or not self.scenario.expects_landing else 1


def losses_line(lost: dict) -> str:
    """The summary's line of what the recording could not take (a real-time run): ``bag: no loss``
    or ``bag: N messages not recorded: /topic a, ...``."""
    if not lost:
        return "bag: no loss"
    total = sum(lost.values())
    return (f"bag: {total} message{'s' if total != 1 else ''} not recorded: "
            + ", ".join(f"{t} {n}" for t, n in sorted(lost.items())))


def run_graph(**kwargs) -> int:
    """Run the node graph once (:class:`GraphRun`); the exit code."""
    return GraphRun(**kwargs).run()
