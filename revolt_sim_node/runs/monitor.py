"""Run supervision for ``loading_run``: monitor node, recorder, child processes, summary.

The monitor sits in the launcher's process with the recorder's raw subscriptions on the
same node.  It opens the start gate (``/revolt_sim/start``) once the recorder has matched
every publisher, watches ``/fsm/status`` for the end of the operation, polls the children
and the wall clock on a timer, and completes a future that the executor spins on (the
executor's own loop, not one Python ``spin_once`` per message).

Faults: a child that exits is reported by name with its exit code, the sim time and the
tail of its log; the run then ends (or, with ``keep_going``, goes on) and exits non-zero;
in every case the bag is finalised before the summary is read from it.  A ``bag_record``
child that dies does not stop the run: its completed chunks are recovered at the end.
The FSM's state changes are printed with their reasons (HOLD says why).
"""
from __future__ import annotations

import ctypes
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

from msgs_py import topics as T
from msgs_py.codecs import decode_fsm_status
from msgs_py.ros import message_class, qos_profile
from msgs_py.ros.runtime import make_executor

from rclpy.node import Node

from ..model import load_params
from .summary import summary_from_bag

COMPLETE = "operation complete"
#: Topics whose publishers must be matched before the first tick (one per node at least).
GATE_TOPICS = (T.CLOCK_TOPIC.name, T.SHIP_ODOM.name, T.CRANE_TIP.name, T.SPREADER_ODOM.name, T.WINCH_STATE.name,
               T.JOINT_RATE_CMD.name, T.WINCH_SPEED_CMD.name, T.FSM_STATUS.name)


class MonitorNode(Node):
    """Watches the FSM and the simulator; decides when the run is over."""

    def __init__(self, scenario, *, settle: float = 2.0, context=None):
        super().__init__("loading_monitor", context=context)
        self.scenario = scenario
        self.settle = float(settle)
        self.visited_wire_control = False
        self.complete_at = math.nan
        self.sim_finished = False
        self.last_t = 0.0
        self.state = ""
        self.reason = ""
        self.on_done = None
        self.say = lambda *a: None
        sub = lambda spec, cb: self.create_subscription(message_class(spec), spec.name, cb, qos_profile(spec))  # noqa: E731
        self._subs = [self.create_subscription(message_class(T.FSM_STATUS), T.FSM_STATUS.name, self._on_fsm,
                                               qos_profile(T.FSM_STATUS), raw=True),   # every tick: msgs_py.codecs
                      sub(T.DIAGNOSTICS, self._on_diag)]
        self.pub_start = self.create_publisher(message_class(T.SIM_START), T.SIM_START.name, qos_profile(T.SIM_START))

    def _on_fsm(self, data):
        st = decode_fsm_status(data)
        self.last_t = max(self.last_t, st.t)
        if st.state != self.state:
            self.say(f"t = {st.t:.2f} s: fsm {st.state} ({st.reason})")
        self.state, self.reason = st.state, st.reason
        if st.state == "WIRE_CONTROL":
            self.visited_wire_control = True
        if st.state == "STANDBY" and self.visited_wire_control and not math.isfinite(self.complete_at):
            self.complete_at = st.t
        if self.on_done is not None and self.done():
            self.on_done()

    def _on_diag(self, msg):
        for s in msg.status:
            if s.name == "revolt_sim_node" and s.message == "finished":
                self.sim_finished = True

    @property
    def end_time(self) -> float:
        """Sim time up to which the run counts (completion + settle, or the scenario end)."""
        if math.isfinite(self.complete_at):
            return min(self.complete_at + self.settle, self.scenario.duration)
        return self.scenario.duration

    def done(self) -> str:
        """Why the run is over, or '' while it goes on."""
        if math.isfinite(self.complete_at) and self.last_t >= self.end_time - 1e-9:
            return COMPLETE
        if self.sim_finished:
            return "scenario duration reached"
        if self.state == "ABORTED":
            return f"operation aborted ({self.reason})"
        return ""


def _die_with_parent() -> None:
    """In the child: get SIGTERM when the launcher dies (Linux prctl PR_SET_PDEATHSIG), so a
    killed launcher leaves no orphan nodes behind."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))
    except (OSError, AttributeError):
        pass


class Child:
    """One child process (a node, or the recorder) with its log and pid files in ``run_dir``."""

    def __init__(self, name: str, argv: list[str], run_dir: Path, env: dict):
        self.name = name
        self.log_path = run_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(argv, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True, preexec_fn=_die_with_parent)
        (run_dir / f"{name}.pid").write_text(f"{self.proc.pid}\n")

    @classmethod
    def node(cls, name: str, module: str, params_file: Path, run_dir: Path, env: dict) -> "Child":
        return cls(name, [sys.executable, "-m", module, "--ros-args", "--params-file", str(params_file)], run_dir, env)

    def poll(self):
        return self.proc.poll()

    def stop(self, timeout: float = 5.0) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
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


RECORDER = "bag_record"


def run_graph(*, scenario, params, params_file, run_dir, env, in_process, bag, settle, say,
              keep_going: bool = False, recorder_process: bool = False) -> int:
    """Start the graph, record it, stop it when the operation is complete, print the summary.

    ``keep_going``: a dead node is reported but does not end the run.  ``recorder_process``:
    record in a ``bag_record`` child (its death does not end the run; the bag is recovered).
    """
    from bags.reader import BagReader, recover
    from rclpy.context import Context
    from rclpy.task import Future

    from bags.recorder import Recorder, drain

    from .graph import MODULES, NODES, make_nodes

    context = Context()
    context.init(domain_id=int(env["ROS_DOMAIN_ID"]))
    recorder = None
    children: list[Child] = []
    nodes = []
    failure = ""
    reason = ""
    dead: dict[str, str] = {}     # child name -> report
    if bag is not None:
        bag = Path(bag)
        bag.parent.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    timing = {"first_tick": math.nan, "end": math.nan}
    try:
        monitor = MonitorNode(scenario, settle=settle, context=context)
        monitor.say = say
        recorder = Recorder(monitor, bag) if bag is not None and not recorder_process else None
        probes = {}
        if recorder is not None:
            publisher_counts = recorder.publisher_counts
        else:     # no in-process recorder: match publishers with plain probes on the gate topics
            probes = {tp: monitor.create_subscription(message_class(T.TOPICS[tp]), tp, lambda m: None,
                                                      qos_profile(T.TOPICS[tp]), raw=True) for tp in GATE_TOPICS}
            publisher_counts = lambda: {tp: sub.get_publisher_count() for tp, sub in probes.items()}  # noqa: E731
        if bag is not None and recorder_process:
            children.append(Child(RECORDER, [sys.executable, "-m", "bags.recorder", "-o", str(bag)], run_dir, env))
        if in_process:
            nodes = make_nodes(params, context=context)
        else:
            children += [Child.node(n, MODULES[n], params_file, run_dir, env) for n in NODES]

        def recorder_ready() -> bool:
            """The bag_record child subscribes to every gate topic (seen from the monitor)."""
            if not (bag is not None and recorder_process):
                return True
            return all(any(i.node_name == "bag_recorder" for i in monitor.get_subscriptions_info_by_topic(tp))
                       for tp in GATE_TOPICS)
        done = Future()
        wall_limit = max(120.0, 10.0 * scenario.duration)   # a hung graph must not hang the caller
        watch = {"gate_since": math.nan, "started": False, "progress_t": -1.0, "progress_wall": time.monotonic()}

        def check():
            nonlocal failure, reason
            if done.done():          # stopping: children exit on purpose now
                return
            now = time.monotonic()
            if not watch["started"]:
                counts = publisher_counts()
                if all(counts.get(tp, 0) > 0 for tp in GATE_TOPICS) and recorder_ready():
                    if not math.isfinite(watch["gate_since"]):
                        watch["gate_since"] = now
                    elif now - watch["gate_since"] > 0.3:     # let the other side of discovery settle
                        monitor.pub_start.publish(message_class(T.SIM_START)())
                        watch["started"] = True
                        timing["first_tick"] = time.perf_counter()
                        say("all nodes up; recording; first tick")
                        for probe in probes.values():   # a probe would take every message of the run
                            monitor.destroy_subscription(probe)
                        probes.clear()
            for c in children:
                code = c.poll()
                if code is None or c.name in dead:
                    continue
                what = "recorder" if c.name == RECORDER else "node"
                dead[c.name] = (f"{what} '{c.name}' exited with code {code} at sim time {monitor.last_t:.2f} s; "
                                f"log {c.log_path}:\n{c.tail()}")
                if c.name == RECORDER:
                    print(f"loading_run: {dead[c.name]}\nloading_run: the simulation goes on; the bag's completed "
                          f"chunks will be recovered", file=sys.stderr, flush=True)
                elif keep_going:
                    print(f"loading_run: {dead[c.name]}\nloading_run: --keep-going: the run goes on (restart the node, "
                          f"then call {T.FSM_RESUME.name})", file=sys.stderr, flush=True)
                else:
                    failure = dead[c.name]
            if monitor.last_t != watch["progress_t"]:
                watch["progress_t"], watch["progress_wall"] = monitor.last_t, now
            elif now - watch["progress_wall"] > 30.0:
                failure = f"no progress for 30 s of wall time at sim time {monitor.last_t:.2f} s (graph stalled)"
            if time.perf_counter() - wall0 > wall_limit:
                failure = f"wall-time limit {wall_limit:.0f} s exceeded at sim time {monitor.last_t:.2f} s"
            reason = reason or monitor.done()
            if (failure or reason) and not done.done():
                done.set_result(True)

        timer = monitor.create_timer(0.05, check)
        monitor.on_done = check   # the FSM status callback ends the run promptly, not only the timer
        # EventsExecutor: add the nodes once every entity exists (entities created on a node
        # after add_node were not always picked up in this rclpy build)
        executor = make_executor(context=context)
        for n in [monitor] + nodes:
            executor.add_node(n)
        def on_sigterm(signum, frame):
            raise KeyboardInterrupt
        previous = signal.signal(signal.SIGTERM, on_sigterm)
        try:
            while not done.done():
                # a finite timeout: EventsExecutor's spin_until_future_complete(timeout=None)
                # busy-waits without running callbacks in this rclpy build (measured)
                executor.spin_until_future_complete(done, timeout_sec=1.0)
        except KeyboardInterrupt:   # Ctrl-C or SIGTERM: stop the graph, keep the bag
            failure = f"interrupted at sim time {monitor.last_t:.2f} s; the bag is finalised"
            done.set_result(True) if not done.done() else None
        finally:
            signal.signal(signal.SIGTERM, previous)
        timing["end"] = time.perf_counter()
        # cleanup must not be interrupted: a second Ctrl-C would lose the bag's summary
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        monitor.on_done = None
        monitor.destroy_timer(timer)
        for n in nodes:          # in-process: stop the simulator so the recorder can drain
            if hasattr(n, "stop"):
                n.stop()
        for c in children:
            c.stop()
        if recorder is not None:
            try:
                drain(executor, recorder)
            except KeyboardInterrupt:
                pass
            recorder.close()
    finally:
        if recorder is not None:
            recorder.close()         # idempotent: the bag is finalised whatever happened
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        for c in children:
            c.stop()
        for n in nodes:
            n.destroy_node()
        context.try_shutdown()
    wall = timing["end"] - timing["first_tick"] if math.isfinite(timing["end"]) else math.nan
    if not failure and dead:
        failure = "; ".join(r.splitlines()[0] for r in dead.values())
    if failure:
        print(f"loading_run: FAILED: {failure}", file=sys.stderr)
    say(f"run ended: {reason or 'failure'}")
    if bag is None:
        print(f"not recorded (--no-bag): sim time {monitor.last_t:.2f} s, wall time {wall:.2f} s "
              f"({monitor.last_t / wall:.1f}x real time), final state {monitor.state}")
        return 1 if failure else 0
    if recorder_process and not BagReader(bag).summary().complete:   # the recorder died: keep its chunks
        damaged, bag = bag, bag.with_name(bag.stem + "-recovered.mcap")
        fixed = recover(damaged, bag)
        print(f"loading_run: bag {damaged} was not finalised; recovered {fixed.message_count} messages "
              f"(sim time up to {(fixed.end_ns or 0) * 1e-9:.2f} s) into {bag}", file=sys.stderr)
    summary = summary_from_bag(bag, scenario, load_params(scenario.params_file).replace(
        container__top_centre=tuple(scenario.target)), wall_time=wall, end_time=monitor.end_time)
    for line in summary.lines():
        print(line)
    print(f"bag: {bag}")
    if failure:
        return 1
    return 0 if summary.landed or not scenario.expects_landing else 1
