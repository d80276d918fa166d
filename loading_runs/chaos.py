"""Seeded chaos trials of the node graph: one process SIGKILLed mid-run, then what must hold.

A trial (:func:`plan_trial`) draws from its seed the process to kill — the simulator, a
controller (``fsm_node``, ``crane_control_node``, ``winch_node``, ``ballast_node``) or the
recorder (the default recorder's bag-writer child, or a ``--recorder process`` ``bag_record``) —
the mode (lockstep or ``--realtime``), the sea (calm, or integrated_waves' JONSWAP sea), the
scenario and the kill time, and for a crane or winch controller in lockstep whether
``loading_run --respawn`` restarts it.  In lockstep half of the trials run job_unload_3's first
move and kill during HOIST, with container C1 locked on the spreader and hanging.

:func:`run_trial` runs ``loading_run`` as a child process on a reserved ROS domain in its own
folder, listens to ``/clock`` and ``/fsm/state`` from a private context, kills the process at
the drawn time (its pid from the run folder's ``<node>.pid``, the bag writer from the
launcher's ``/proc`` children), ends the run once the checks are decidable, and checks:

* **bag**: the bag (for a killed recorder: what ``bag_info --recover`` keeps of it) reads to
  its end and passes :func:`bags.completeness.check_bag` up to the kill — no duplicated tick, no
  stamp off the grid, every gap starts after the killed node's last tick; a bag the launcher
  finalised is closed cleanly;
* **load**: a container locked at the kill stays LOCKED on the same box to the end of the
  bag, no unlock is asked for, the box stays rigidly under the spreader; the hanging load is held
  (the wire taut; once the FSM holds, the winch does not pay out);
* **respawn**: a respawned controller is heard (RESUME accepted) and the operation completes
  (integrated: the touchdown; the job: the hoist finishes into the loaded transport);
* **reported**: the launcher says which process died (``node 'X' exited``, ``recorder
  'bag_record' exited``, ``the bag's writer stopped``) and exits non-zero: never a silent loss.

The CLI is ``python -m bench.chaos``; the suite's trials are tests/test_chaos.py.
"""
from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

#: The processes a trial may kill; ``recorder`` is the bag's writer (either kind).
TARGETS = ("revolt_sim_node", "fsm_node", "crane_control_node", "winch_node", "ballast_node", "recorder")
#: Controllers ``loading_run --respawn`` restarts (loading_runs.graph.RESPAWNABLE).
RESPAWNED = ("crane_control_node", "winch_node")
DT = 0.02                    # s, the control period (revolt_model params: simulation.control_period)
#: s of sim time the graph runs on after a kill before the run is stopped (no respawn): > the
#: watchdog's 10 ticks (0.2 s) + the FSM's HOLD within 0.5 s, with the hold lasting ~2 s after
HELD_AFTER = 3.0
#: wall s at most the graph runs on after a kill (no respawn); see :func:`_after_kill`
HELD_WALL = 10.0
#: wall s the restarted controller has to be heard (measured 2-6 s; tests/test_faults_graph.py)
RESTART_WAIT = 45.0
#: s of sim time into HOIST of a job trial's kill: the box leaves the deck ~2 s into HOIST and
#: HOIST lasts ~6 s in job_unload_3's first move (tests/test_faults_graph.py)
HOIST_KILL = (2.2, 4.0)
#: s of sim time of an integrated trial's kill: the transport (0-8.4 s) and the sway
#: compensation's start; with waves the FSM starts at WAVES_START
INTEGRATED_KILL = (1.0, 9.0)
#: s: the FSM's start in a waves trial (integrated_waves starts at 60 s to let the sea build up;
#: a trial keeps to its first seconds, so the sea is still fading in: the ship and the hanging
#: spreader move, the point of the trial).  0: the crane controller's first transport tick is
#: tick 0, which the simulator waits for up to start_timeout (10 s).  A later start's first
#: transport tick is waited for as long (revolt_sim_node.lockstep.Lockstep.wait_allowance); 0
#: keeps the trials' draws and kill times as the soak of docs/safety.md had them
WAVES_START = 0.0
WIRE_TAUT_N = 0.0            # N, a wire under tension carries its load


@dataclass(frozen=True)
class Trial:
    """One trial's draw (:func:`plan_trial`)."""

    index: int
    seed: int
    node: str              # one of TARGETS
    mode: str              # "lockstep" or "realtime"
    sea: str               # "calm" or "waves"
    scenario: str          # "integrated", "integrated_ballast", "job" (job_unload_3's first move)
    kill_at: float         # s of sim time (a job: s into HOIST)
    respawn: bool = False
    recorder: str = "writer"     # the recorder killed: "writer" (default recorder) or "bag_record"

    @property
    def locked_load(self) -> bool:
        return self.scenario == "job"

    def describe(self) -> str:
        at = f"HOIST+{self.kill_at:.2f}" if self.locked_load else f"{self.kill_at:.2f}"
        who = self.node if self.node != "recorder" else f"recorder:{self.recorder}"
        return f"{who}{' +respawn' if self.respawn else ''} {self.mode} {self.sea} {self.scenario} kill@{at}s"


def plan_trial(seed: int, index: int = 0) -> Trial:
    """The trial of ``seed``: the same draw for the same seed on any machine (random.Random)."""
    rng = random.Random(seed)
    node = rng.choice(TARGETS)
    mode = rng.choice(("lockstep", "realtime"))
    sea = rng.choice(("calm", "waves"))
    # a locked, hanging load during the kill: job_unload_3's HOIST.  Calm and lockstep only: the
    # hoist starts at ~39 s of sim time (a minute of wall in real time), and in waves the first
    # move's landing waits for the sea beyond a trial's budget
    job = mode == "lockstep" and sea == "calm" and (node == "ballast_node" or rng.random() < 0.6)
    if node == "ballast_node" and not job:
        scenario = "integrated_ballast"             # a ballast_node runs only with ballast
    else:
        scenario = "job" if job else "integrated"
    kill_at = rng.uniform(*HOIST_KILL) if job else rng.uniform(*INTEGRATED_KILL)
    if sea == "waves" and not job:
        kill_at += WAVES_START
    respawn = node in RESPAWNED and mode == "lockstep" and rng.random() < 0.5
    recorder = rng.choice(("writer", "bag_record")) if node == "recorder" else "writer"
    return Trial(index, seed, node, mode, sea, scenario, round(kill_at, 2), respawn, recorder)


def trial_seeds(seed: int, n: int) -> list[int]:
    """``n`` trial seeds drawn from the run's ``seed``."""
    rng = random.Random(seed)
    return [rng.randrange(2**31) for _ in range(n)]


# -- scenario files -----------------------------------------------------------------------------

def scenario_file(trial: Trial, folder: Path) -> str:
    """The scenario the trial runs: a name, or a file in ``folder`` deriving a shipped one."""
    from .scenario import SCENARIO_DIR
    if trial.scenario == "job":
        # job_unload_3's first move (C1 from the deck to the quay); the three boxes stay in the world
        text = (SCENARIO_DIR / "job_unload_3.yaml").read_text()
        head, job = text.split("\njob:\n")
        first = next(line for line in job.splitlines() if "container: C1" in line)
        path = folder / "chaos_job.yaml"
        path.write_text(head.replace("name: job_unload_3", "name: chaos_job_unload_c1") + "\njob:\n" + first + "\n")
        return str(path)
    if trial.sea == "waves":
        base = "integrated_waves" if trial.scenario == "integrated" else trial.scenario
        path = folder / "chaos_waves.yaml"
        lines = [f"base: {base}", f"name: chaos_{base}_waves", f"start_time: {WAVES_START}"]
        if base != "integrated_waves":      # integrated_ballast in integrated_waves' sea
            import yaml
            doc = yaml.safe_load((SCENARIO_DIR / "integrated_waves.yaml").read_text())
            for key in ("sea_state", "wind", "current"):
                lines.append(yaml.safe_dump({key: doc[key]}, sort_keys=False).strip())
        path.write_text("\n".join(lines) + "\n")
        return str(path)
    return trial.scenario


# -- the graph ----------------------------------------------------------------------------------

class _Listener:
    """Sim time and FSM state of the trial's graph from a private context; calls RESUME."""

    def __init__(self, domain_id: int):
        import rclpy.context
        from rclpy.node import Node
        from msgs_py import topics as T
        from msgs_py.ros import message_class, messages, qos_profile, service_class
        from msgs_py.ros.runtime import make_executor

        self.ctx = rclpy.context.Context()
        self.ctx.init(domain_id=domain_id)
        self.node = Node("chaos_trial", context=self.ctx)
        self.ex = make_executor("single", context=self.ctx)
        self.ex.add_node(self.node)
        self.t, self.state, self.states = -1.0, "", []

        def on_state(m):
            self.state = m.data
            self.states.append((self.t, m.data))
        sub = lambda spec, cb: self.node.create_subscription(message_class(spec), spec.name, cb, qos_profile(spec))  # noqa: E731
        self._subs = [sub(T.CLOCK_TOPIC, lambda m: setattr(self, "t", messages.clock_to_seconds(m))),
                      sub(T.FSM_STATE, on_state)]
        self._srv = service_class(T.FSM_RESUME)
        self.resume = self.node.create_client(self._srv, T.FSM_RESUME.name)

    def until(self, done, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            self.ex.spin_once(timeout_sec=0.05)
        return True

    def call_resume(self, timeout: float = 5.0):
        if not self.resume.wait_for_service(timeout_sec=timeout):
            return None
        fut = self.resume.call_async(self._srv.Request())
        self.until(fut.done, timeout)
        return fut.result() if fut.done() else None

    def resume_until_accepted(self, seconds: float, alive) -> bool:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and alive():
            reply = self.call_resume()
            if reply is not None and reply.success:
                return True
            self.until(lambda: False, 0.5)
        return False

    def close(self) -> None:
        self.node.destroy_node()
        self.ctx.try_shutdown()


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(p) for p in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def target_pid(trial: Trial, launcher_pid: int, run_dir: Path) -> Optional[int]:
    """The pid of the process the trial kills: ``RUN_DIR/<node>.pid`` (the launcher writes one
    per child it starts), the bag writer a child of the launcher by its module."""
    if trial.node == "recorder" and trial.recorder == "writer":
        for child in _children(launcher_pid):
            if "loading_runs.recording_child" in _cmdline(child):
                return child
        return None
    name = "bag_record" if trial.node == "recorder" else trial.node
    try:
        return int((run_dir / f"{name}.pid").read_text())
    except (OSError, ValueError):
        return None


# -- a trial ------------------------------------------------------------------------------------

@dataclass
class Outcome:
    """What a trial found: each check ``"ok"``, ``"n/a"`` or what failed (``violations``)."""

    trial: Trial
    t_kill: float = float("nan")      # s of sim time the listener saw at the kill
    bag: str = "n/a"
    load: str = "n/a"
    respawn: str = "n/a"
    reported: str = "n/a"
    stop: str = "n/a"                 # the launcher ended (by itself or on SIGINT) within STOP_WAIT
    error: str = ""                   # the trial could not be run as drawn (no kill): not a check
    wall: float = 0.0
    exit_code: Optional[int] = None
    run_dir: str = ""
    notes: list = field(default_factory=list)

    CHECKS = ("bag", "load", "respawn", "reported", "stop")

    def violations(self) -> list[str]:
        out = [f"{c}: {getattr(self, c)}" for c in self.CHECKS if getattr(self, c) not in ("ok", "n/a")]
        return out + ([f"trial: {self.error}"] if self.error else [])

    @property
    def dropped_load(self) -> bool:
        return self.load not in ("ok", "n/a")

    @property
    def unreadable_bag(self) -> bool:
        return self.bag not in ("ok", "n/a")

    @property
    def silent_loss(self) -> bool:
        return self.reported not in ("ok", "n/a")


#: wall s the launcher has to end after SIGINT (it stops the nodes, drains and finalises the bag:
#: measured 1-25 s here) before the trial kills it and says so
STOP_WAIT = 90.0


def _stop(proc: subprocess.Popen, outcome: "Outcome", timeout: float = STOP_WAIT) -> int:
    """SIGINT the launcher if it still runs (the bag is finalised) and wait for it: its exit code;
    a launcher that does not end within ``timeout`` is killed and the trial's ``stop`` says so."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=timeout)
        outcome.stop = "ok"
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)       # its threads' stacks into launcher.err (faulthandler)
        try:
            proc.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        outcome.stop = f"the launcher did not end within {timeout:g} s of SIGINT (stacks in launcher.err)"
    return proc.returncode


def launcher_argv(trial: Trial, scenario: str, bag: Path, run_dir: Path, domain_id: int) -> list[str]:
    # -X faulthandler: a launcher that hangs is sent SIGABRT (_stop), which dumps every thread's stack
    argv = [sys.executable, "-X", "faulthandler", "-m", "loading_runs.launcher", "--scenario", scenario, "--bag", str(bag),
            "--run-dir", str(run_dir), "--domain-id", str(domain_id), "--duration", "600"]
    if trial.mode == "realtime":
        argv.append("--realtime")
    if trial.node == "recorder" and trial.recorder == "bag_record":
        argv += ["--recorder", "process"]
    if trial.respawn:
        argv += ["--respawn", trial.node, "--respawn-delay", "1.0"]
    elif trial.node not in ("revolt_sim_node", "recorder"):
        # the graph holds a dead controller (simulator's watchdog, FSM HOLD): what the load check reads
        argv.append("--keep-going")
    return argv


def run_trial(trial: Trial, root: Path, say=lambda *a: None) -> Outcome:
    """Run ``trial`` in a folder under ``root``; the :class:`Outcome` of its checks."""
    from msgs_py import ros_env

    t0 = time.monotonic()
    folder = Path(root) / f"trial-{trial.index:03d}-{trial.seed}"
    folder.mkdir(parents=True, exist_ok=True)
    run_dir, bag = folder / "run", folder / "run.mcap"
    outcome = Outcome(trial, run_dir=str(folder))
    domain_id, lock = ros_env.reserve_domain_id()
    proc = None
    lis = None
    try:
        argv = launcher_argv(trial, scenario_file(trial, folder), bag, run_dir, domain_id)
        # the launcher's output to files, read once it has ended: a pipe nobody reads while the run
        # goes on would block the launcher once its 64 KiB buffer is full
        out_file, err_file = folder / "launcher.out", folder / "launcher.err"
        with open(out_file, "w") as fo, open(err_file, "w") as fe:
            proc = subprocess.Popen(argv, stdout=fo, stderr=fe, text=True, env=dict(os.environ, PYTHONUNBUFFERED="1"))
        lis = _Listener(domain_id)
        alive = lambda: proc.poll() is None  # noqa: E731
        if trial.locked_load:
            ok = lis.until(lambda: lis.state == "HOIST" or not alive(), 240)
            t_phase = lis.t
            ok = ok and lis.until(lambda: lis.t >= t_phase + trial.kill_at or lis.state != "HOIST" or not alive(), 120)
            ok = ok and lis.state == "HOIST"
        else:
            ok = lis.until(lambda: lis.t >= trial.kill_at or not alive(), 180)
        pid = target_pid(trial, proc.pid, run_dir) if ok and alive() else None
        if pid is not None and lis.state == "HOLD":
            # held before the fault: a controller missed the simulator's command timeout (an
            # overloaded machine; a waves trial's first transport tick, see docs/safety.md)
            outcome.error = f"the FSM held before the kill (sim time {lis.t:.2f} s): not killed"
        elif pid is None:
            outcome.error = (f"not killed: the run {'ended' if not alive() else 'did not reach the kill'} "
                             f"(sim time {lis.t:.2f} s, state {lis.state!r})")
        else:
            os.kill(pid, signal.SIGKILL)
            outcome.t_kill = lis.t
            outcome.notes.append(f"killed {time.monotonic() - t0:.1f} s (wall) into the trial")
            _after_kill(trial, outcome, proc, lis, run_dir, alive)
        t_stop = time.monotonic()
        code = _stop(proc, outcome)
        outcome.notes.append(f"stopped {t_stop - t0:.1f} s in, exited {time.monotonic() - t0:.1f} s in")
        proc = None
        outcome.exit_code = code
        out, err = out_file.read_text(errors="replace"), err_file.read_text(errors="replace")
        if not outcome.error:
            check_outcome(trial, outcome, bag, out, err, code)
    except Exception as exc:     # the trial's own machinery: reported as the trial's error, not a check
        outcome.error = f"{type(exc).__name__}: {exc}"
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        if lis is not None:
            lis.close()
        lock.close()
    outcome.wall = time.monotonic() - t0
    return outcome


def _after_kill(trial: Trial, outcome: Outcome, proc, lis: _Listener, run_dir: Path, alive) -> None:
    """Run the graph on after the kill until the checks are decidable (the launcher stops it
    itself for a dead simulator, a dead writer, a dead fsm_node and a dead node without
    --keep-going)."""
    if trial.node == "revolt_sim_node" or (trial.node == "recorder" and trial.recorder == "writer"):
        lis.until(lambda: not alive(), 60)
        return
    if not trial.respawn:
        t_kill = lis.t
        # wall-bounded: a graph whose every command input is gone waits its command timeout
        # (2 s) each tick (with fsm_node dead the launcher ends the run itself: graph.ESSENTIAL)
        lis.until(lambda: lis.t >= t_kill + HELD_AFTER or not alive(), HELD_WALL)
        return
    # respawned: the FSM holds (a HOLD entered after the kill), RESUME is refused until the
    # simulator hears the new node
    t_kill = lis.t
    if not lis.until(lambda: any(s == "HOLD" and t >= t_kill - 0.1 for t, s in lis.states) or not alive(), 60):
        outcome.respawn = f"no HOLD after the kill (state {lis.state})"
        return
    heard = lis.resume_until_accepted(RESTART_WAIT, alive)
    if not heard and alive():
        # a restarted process can stay deaf under Fast DDS's shared memory transport after a
        # SIGKILL (tests/test_faults_graph.py): the launcher respawns it once more
        pid = target_pid(trial, proc.pid, run_dir)
        outcome.notes.append("first respawn not heard; killed again")
        if pid is not None:
            os.kill(pid, signal.SIGKILL)
        heard = lis.resume_until_accepted(RESTART_WAIT + 2.0, alive)
    if not heard:
        outcome.respawn = f"respawned {trial.node} not heard: RESUME refused for {RESTART_WAIT:g} s"
        return
    if trial.locked_load:
        done = lis.until(lambda: lis.state == "TRANSPORT_LOADED" or not alive(), 120)
        t_carry = lis.t
        done = done and lis.until(lambda: lis.t >= t_carry + 1.0 or not alive(), 60)
        outcome.respawn = "ok" if done and lis.state == "TRANSPORT_LOADED" else \
            f"the hoist did not complete after RESUME (state {lis.state})"
    else:
        lis.until(lambda: not alive(), 150)        # the run ends itself: STANDBY after the landing
        outcome.respawn = "pending"                 # decided from the summary (touchdown)


# -- checks from the bag and the launcher's output -------------------------------------------

def _reported(trial: Trial, out: str, err: str, code: int) -> str:
    if trial.node == "recorder":
        said = ("recorder 'bag_record' exited with code -9" in err if trial.recorder == "bag_record"
                else "the bag's writer stopped" in err)
    else:
        said = f"node '{trial.node}' exited with code -9" in err
    if code == 0:
        return f"exit code 0 after {trial.node} was killed"
    if not said:
        return f"the launcher exited {code} without naming the dead {trial.node}"
    return "ok"


def _last_tick_ns(bag: Path, node: str, t_kill: float) -> Optional[int]:
    """The killed ``node``'s last tick (ns) before it died: over its own per-tick topics, the
    earliest of each topic's last stamp up to 0.5 s of sim time past the listener's kill time,
    cut at the topic's first gap from 0.5 s before that time on (a respawned node's stamps
    resume after its gap: in lockstep a quick respawn misses only a few ticks; None: the node
    has no such topic)."""
    from bags.reader import BagReader
    from bags.recording import stamp_offset
    from msgs_py import topics as T
    known = t_kill == t_kill
    limit = round((t_kill + 0.5) * 1e9) if known else None
    since = round((t_kill - 0.5) * 1e9) if known else None
    gap = 1.5 * DT * 1e9
    last = []
    for topic, values in BagReader(bag).header_stamps(stamp_offset).stamps.items():
        spec = T.TOPICS.get(topic)
        if spec is None or spec.owner != node or topic not in T.TICK_TOPICS:
            continue
        before = sorted(v for v in values if limit is None or v <= limit)
        if not before:
            continue
        cut = before[-1]
        if since is not None:
            cut = next((a for a, b in zip(before, before[1:]) if a >= since and b - a > gap), cut)
        last.append(cut)
    return min(last) if last else None


def check_bag_to_kill(trial: Trial, bag: Path, recovered_to: Path, t_kill: float) -> tuple[str, Optional[Path]]:
    """The bag check: (verdict, the bag the load check reads)."""
    from bags.completeness import check_bag
    from bags.errors import BagError
    from bags.reader import BagReader, recover
    from msgs_py import topics as T

    try:
        if trial.node == "recorder":
            if BagReader(bag).summary().complete:
                return "the bag of a killed recorder claims to be closed cleanly", bag
            recover(bag, recovered_to)
            bag = recovered_to
        reader = BagReader(bag)
        n = sum(1 for _ in reader.messages())         # every message reads
        c = check_bag(bag, DT)
        if not c.closed:
            return f"not closed cleanly: {c.error or 'no footer'}", bag
        if n == 0 or c.first_ns is None:
            return "no tick recorded", bag
    except BagError as exc:
        return f"unreadable: {exc}", None
    problems = []
    t_dead = c.last_ns if trial.node == "recorder" else _last_tick_ns(bag, trial.node, t_kill)
    if t_dead is None:
        t_dead = c.last_ns
    # the node lived until the kill: its ticks reach the listener's sim time at the kill (0.5 s:
    # the listener hears /clock a few ticks late; a gap of the node's own before that is a loss)
    missed = []
    if trial.node != "recorder" and t_kill == t_kill and t_dead * 1e-9 < t_kill - 0.5:
        # it answered no tick for a while before the kill: late (real time) or past the command
        # timeout (lockstep), as a controller's gap below
        missed.append(f"{trial.node}'s ticks stop at {t_dead * 1e-9:.2f} s, before its kill at {t_kill:.2f} s")
    for t in c.topics:
        if t.duplicates or t.off_grid:
            problems += t.problems()
            continue
        # the tick the node died at may lack the others' answers too (the simulator killed after
        # publishing it, the run stopped before they were recorded): gaps from it on are the kill's
        early = [g for g in t.gaps if g.first_ns < t_dead]
        if not early:
            continue
        what = f"{t.topic}: a gap before the kill: " + ", ".join(str(g) for g in early[:3])
        if T.TOPICS.get(t.topic) is not None and T.TOPICS[t.topic].owner == T.CLOCK_TOPIC.owner:
            problems.append(what)        # the simulator publishes every tick it steps, in both modes
        else:
            # a controller's tick missing: in real time a command that came late (the simulator
            # stepped without it, as designed: the summary's late commands); in lockstep one that
            # did not come within the simulator's command timeout.  Neither is the recorder's loss
            missed.append(what)
    if c.lost:
        problems.append("losses recorded: " + ", ".join(f"{tp} {n}" for tp, n in c.lost))
    if missed and trial.mode == "lockstep" and not problems:
        return "missed: " + "; ".join(missed[:2]), bag
    return ("ok" if not problems else "; ".join(problems[:3])), bag


def check_load(trial: Trial, bag: Path, t_kill: float) -> str:
    """A container locked at the kill stays locked on its box, rigidly under the spreader, to
    the end of the bag; no unlock is asked for; the wire stays taut; once the FSM holds, the
    winch does not pay out.  ``"n/a"`` without a locked box at the kill."""
    import numpy as np
    from rclpy.serialization import deserialize_message

    from bags.reader import BagReader
    from msgs_py import topics as T
    from msgs_py.ros import message_class, messages

    wanted = {T.TWISTLOCK_STATE.name, T.TWISTLOCK_CMD.name, T.CONTAINER_POSES.name, T.SPREADER_ODOM.name,
              T.WINCH_STATE.name, T.FSM_STATUS.name}
    data: dict = {}
    for m in BagReader(bag).messages():
        if m.topic in wanted:
            data.setdefault(m.topic, []).append(bytes(m.data))

    def series(spec):
        cls = message_class(spec)
        return [(messages.time_to_seconds(x.header.stamp), x) for x in
                (deserialize_message(d, cls) for d in data.get(spec.name, []))]

    locks = series(T.TWISTLOCK_STATE)
    locked = T.TWISTLOCK_PHASES.index("LOCKED")
    before = [m for t, m in locks if t <= t_kill]
    if not before or before[-1].position[0] != locked:
        return "n/a"
    box = int(before[-1].velocity[0])
    after = [(t, m) for t, m in locks if t >= t_kill]
    bad = [t for t, m in after if m.position[0] != locked or int(m.velocity[0]) != box]
    if bad:
        return f"twistlocks left LOCKED on box {box} at t = {bad[0]:.2f} s"
    unlock = T.TWISTLOCK_REQUESTS["unlock"]
    asked = [t for t, m in series(T.TWISTLOCK_CMD) if t >= t_kill and m.position[0] == unlock]
    if asked:
        return f"an unlock was asked for at t = {asked[0]:.2f} s with the box hanging"
    spreader = {t: messages.odometry_to_numpy(m).position for t, m in series(T.SPREADER_ODOM)}
    poses = [(t, m) for t, m in series(T.CONTAINER_POSES) if t >= t_kill and t in spreader]
    if poses:
        off = np.array([spreader[t] - np.array([m.poses[box].position.x, m.poses[box].position.y, m.poses[box].position.z])
                        for t, m in poses])
        # a locked box is rigid under the spreader: its offset is constant to float64 rounding of
        # ~10 m positions (1e-9 m, tests/test_faults_graph.py); a box that slipped is metres off
        drift = float(np.abs(off - off[0]).max())
        if drift > 1e-6:
            return f"box {box} moved {drift:.3f} m relative to the spreader after the kill"
    winch = [(t, m.position[0], m.velocity[0], m.effort[0]) for t, m in series(T.WINCH_STATE) if t >= t_kill]
    slack = [t for t, _, _, f in winch if not f > WIRE_TAUT_N]
    if slack:
        return f"the wire went slack at t = {slack[0]:.2f} s (the box not on the hook)"
    status = [messages.fsm_status_to_numpy(m) for _, m in series(T.FSM_STATUS)]
    t_hold = next((s.t for s in status if s.t >= t_kill and s.state == "HOLD"), None)
    if t_hold is not None:
        t_end = next((s.t for s in status if s.t > t_hold and s.state != "HOLD"), float("inf"))
        held = [(t, L, v) for t, L, v, _ in winch if t_hold + DT <= t < t_end]
        # the winch is a velocity source: held, its payout is exactly 0 and the length fixed
        moving = [t for t, L, v in held if v != 0.0 or L != held[0][1]]
        if moving:
            return f"the winch moved at t = {moving[0]:.2f} s while the FSM held"
    return "ok"


def check_outcome(trial: Trial, outcome: Outcome, bag: Path, out: str, err: str, code: int) -> None:
    outcome.reported = _reported(trial, out, err, code)
    outcome.bag, readable = check_bag_to_kill(trial, bag, bag.with_name(bag.stem + "-chaos-recovered.mcap"),
                                              outcome.t_kill)
    if outcome.bag.startswith("missed: "):
        # a lockstep controller that missed the command timeout before the kill (an overloaded
        # machine): the graph held before the fault was injected; the trial did not test the kill
        outcome.error = "a controller missed ticks before the kill (" + outcome.bag[8:] + ")"
        outcome.bag = "ok"
    if readable is not None:
        try:
            outcome.load = check_load(trial, readable, outcome.t_kill)
        except Exception as exc:        # a bag that reads but whose messages do not decode
            outcome.load = f"the load's topics do not decode: {type(exc).__name__}: {exc}"
    elif trial.locked_load:
        outcome.load = "undecidable: the bag is unreadable"
    if outcome.respawn == "pending":
        outcome.respawn = "ok" if re.search(r"touchdown at [0-9.]+ s", out) else \
            "no touchdown after RESUME: " + " | ".join(out.strip().splitlines()[-3:])


# -- the table ----------------------------------------------------------------------------------

HEADER = f"{'trial':>5} {'seed':>10} {'node':<22} {'mode':<8} {'sea':<5} {'scenario':<18} {'kill':>10} " \
         f"{'bag':<4} {'load':<4} {'respawn':<7} {'reported':<8} {'stop':<4} {'wall':>6}"


def _mark(v: str) -> str:
    return v if v in ("ok", "n/a") else "FAIL"


def row(o: Outcome) -> str:
    t = o.trial
    who = t.node if t.node != "recorder" else f"recorder:{t.recorder}"
    who += "+respawn" if t.respawn else ""
    kill = f"{o.t_kill:.2f}" if o.t_kill == o.t_kill else "-"
    return (f"{t.index:>5} {t.seed:>10} {who:<22} {t.mode:<8} {t.sea:<5} {t.scenario:<18} {kill:>10} "
            f"{_mark(o.bag):<4} {_mark(o.load):<4} {_mark(o.respawn):<7} {_mark(o.reported):<8} {_mark(o.stop):<4} "
            f"{o.wall:>6.1f}"
            + (f"  ERROR {o.error}" if o.error else ""))


def totals(outcomes: list[Outcome]) -> dict:
    return {"trials": len(outcomes), "dropped_loads": sum(o.dropped_load for o in outcomes),
            "unreadable_bags": sum(o.unreadable_bag for o in outcomes),
            "silent_losses": sum(o.silent_loss for o in outcomes),
            "respawns_failed": sum(o.respawn not in ("ok", "n/a") for o in outcomes),
            "errors": sum(bool(o.error) for o in outcomes),
            "hung_stops": sum(o.stop not in ("ok", "n/a") for o in outcomes),
            "locked_at_kill": sum(o.load != "n/a" for o in outcomes)}


def totals_line(outcomes: list[Outcome]) -> str:
    s = totals(outcomes)
    walls = sorted(o.wall for o in outcomes)
    median = walls[len(walls) // 2] if walls else float("nan")
    return (f"totals: {s['trials']} trials, {s['dropped_loads']} dropped loads, {s['unreadable_bags']} unreadable "
            f"bags, {s['silent_losses']} silent losses, {s['respawns_failed']} failed respawns, {s['hung_stops']} hung "
            f"stops, {s['errors']} "
            f"trials not run as drawn; {s['locked_at_kill']} killed with a box locked; median wall {median:.1f} s")


def default_root() -> Path:
    return Path(tempfile.mkdtemp(prefix="chaos-"))
