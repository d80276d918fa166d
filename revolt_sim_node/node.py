"""ROS 2 node over :class:`~revolt_model.Simulation`: the only ``/clock`` publisher.

Lockstep (default, DESIGN §6): publish the state stamped t_k, wait until every command
stamped t_k has arrived (``/crane/joint_rate_cmd``, ``/winch/speed_cmd``), integrate one
tick with them held, repeat.  The same scenario gives the same run twice.  Real-time
(``realtime:=true``): tick 0 is waited for exactly as in lockstep (every command input
answers it, or ``start_timeout`` passes and the node that did not answer is named on
``/diagnostics``); then the real-time clock starts and a wall-clock timer steps every
control period with the latest commands (:class:`~revolt_sim_node.lockstep.Pacer`; held
while the tick a late start leaves STANDBY at is waited for as tick 0 is);
commands that miss their tick are counted, and the pace and the ticks' lateness go into
the ``finished`` diagnostic.

Parameters: ``scenario`` (name or path), ``model_params`` (YAML override of the plant),
``realtime``, ``duration`` (s, 0 = the scenario's), ``target`` ([x, y, z], empty = the
scenario's), ``markers_every`` (ticks between ``/visualization/markers``),
``lockstep_inputs`` (which commands a tick waits for), ``command_timeout`` (s of wall
time a lockstep tick waits for a command before it counts as missed), ``start_timeout``
(the same for an input that has not answered any tick yet: start-up grace; with the start
gate, also how long a command topic nobody publishes is waited for once the gate is open:
the run then starts without it), ``watchdog_ticks``
(consecutive missed ticks after which the simulator holds that actuator itself),
``wave_hs``, ``wave_tp``, ``wave_heading``, ``wave_seed`` (unset: the scenario's; override its
``sea_state`` as ``loading_run --hs --tp --heading --seed`` do, DESIGN §9),
``clock_every`` (ticks between ``/clock`` messages, default 1 = every tick; the lockstep
logic runs on message stamps, so a larger value — Gazebo publishes ``/clock`` at 10 Hz by
default — changes only the ``/clock`` messages and the other nodes' ROS time resolution, and
the log time of stamp-less messages in a bag, e.g. ``/fsm/state``; it saves one delivery per
node per tick).

Safety: every command goes through :meth:`Simulation.step_checked` (non-finite or
wrongly sized commands ignored, rates clamped, joint ranges and the deck enforced, each
reported on ``/diagnostics`` when it starts); a controller whose commands stop is handled by
the watchdog of :mod:`revolt_sim_node.lockstep` (the graph keeps ticking, the actuator is
held at zero, ``/revolt_sim/watchdog`` tells the FSM); a diverged integration ends the run
with an ERROR diagnostic and exit code 3, the last finite state kept.
"""
from __future__ import annotations

import math
import time

import numpy as np

from msgs_py import topics as T
from msgs_py.codecs import decode_joint_state, decode_rotator_torque, decode_stamp_ns, decode_time_ns, decode_twistlock_cmd
from msgs_py.errors import MsgsError
from msgs_py.records import WatchdogEntry
from msgs_py.ros import message_class, messages, qos_profile
from msgs_py.ros.runtime import node_main
from msgs_py.ros.outlets import Outlets
from msgs_py.timing import ns_to_seconds, seconds_to_ns

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.parameter import Parameter

from .lockstep import START_TIMEOUT, Lockstep, Pacer, standby_end_tick
from revolt_model import Simulation, SimulationDiverged, load_params, warm_up
from loading_runs.completion import tick_at
from loading_runs.graph import SEA_STATE_PARAMETERS as _SEA_STATE_PARAMETERS
from loading_runs.scenario import node_scenario
from .sim_tick import COMMAND_TOPICS, SimTick

#: Wall time a lockstep tick waits for a command before the tick counts as missed (s).
#: A healthy graph answers in ~1 ms; the first ticks of a child process (imports, numba
#: caches) stay below 0.5 s on the project's 2-core machine; 2 s leaves room for a loaded one.
COMMAND_TIMEOUT = 2.0
#: While an input has not answered its first tick, the tick's state is sent again this
#: often (s): a subscriber matched after tick 0 went out would otherwise never see it.
START_REPUBLISH = 0.5
#: Consecutive missed ticks before the simulator holds the actuator itself: 10 ticks =
#: 0.2 s of sim time at 20 ms, inside the 0.5 s in which a lost controller's joints must stop.
WATCHDOG_TICKS = 10
#: Wall time between "every command publisher matched" and tick 0 (s); see _try_start.
START_SETTLE = 0.3
#: Who each command input belongs to (for the reports).
_OWNERS = {"crane": "crane_control_node", "winch": "winch_node", "ballast": "ballast_node", "twistlock": "fsm_node"}


class RevoltSimNode(Node):
    def __init__(self, *, context=None, parameter_overrides=None):
        super().__init__("revolt_sim_node", context=context, parameter_overrides=parameter_overrides or [])
        self.declare_parameter("scenario", "integrated")
        # the launcher's validated copy of the scenario (loading_runs.graph.hand_over_scenarios); "": load `scenario`
        self.declare_parameter("scenario_json", "")
        self.declare_parameter("model_params", "")
        self.declare_parameter("realtime", False)
        self.declare_parameter("duration", 0.0)
        self.declare_parameter("target", Parameter.Type.DOUBLE_ARRAY)
        self.declare_parameter("markers_every", 5)
        self.declare_parameter("lockstep_inputs", ["crane", "winch"])
        self.declare_parameter("wait_for_start", False)
        self.declare_parameter("command_timeout", COMMAND_TIMEOUT)
        self.declare_parameter("start_timeout", START_TIMEOUT)
        self.declare_parameter("watchdog_ticks", WATCHDOG_TICKS)
        self.declare_parameter("clock_every", 1)
        for name in _SEA_STATE_PARAMETERS.values():     # unset: the scenario's sea state
            self.declare_parameter(name, None, ParameterDescriptor(dynamic_typing=True))
        g = lambda name: self.get_parameter(name).value  # noqa: E731

        target = g("target")
        self.scenario = node_scenario(g("scenario"), g("scenario_json"), target=list(target) if target else None,
                                      duration=g("duration") or None,
                                      sea_state={k: g(name) for k, name in _SEA_STATE_PARAMETERS.items()})
        model_file = g("model_params") or self.scenario.params_file
        params = load_params(model_file).replace(container__top_centre=tuple(self.scenario.target))
        warm_up(params)          # compile / load the kernel now, not in the first tick
        self.sim = Simulation(params, joints=self.scenario.joints, wire_length=self.scenario.wire_length,
                              waves=self.scenario.wave_field(params.environment.gravity),
                              hydrodynamics=self.scenario.hydrodynamics, mooring=self.scenario.mooring,
                              wind=self.scenario.wind_field(), current=self.scenario.current,
                              ballast=self.scenario.ballast is not None, rotator=self.scenario.rotator is not None)
        self.realtime = bool(g("realtime"))
        inputs = tuple(g("lockstep_inputs"))
        unknown = set(inputs) - set(COMMAND_TOPICS)
        if unknown:
            raise ValueError(f"lockstep_inputs: unknown {sorted(unknown)}; known {sorted(COMMAND_TOPICS)}")
        if "ballast" in inputs and self.sim.ballast is None:
            raise ValueError(f"lockstep_inputs: 'ballast' but scenario {self.scenario.source} has no 'ballast:' block")
        self.period_ns = seconds_to_ns(self.sim.control_period)
        self.command_timeout = float(g("command_timeout"))
        if not (math.isfinite(self.command_timeout) and self.command_timeout > 0.0):
            raise ValueError(f"command_timeout must be a positive number of seconds, got {self.command_timeout!r}")
        self.start_timeout = float(g("start_timeout"))
        if not (math.isfinite(self.start_timeout) and self.start_timeout > 0.0):
            raise ValueError(f"start_timeout must be a positive number of seconds, got {self.start_timeout!r}")
        self.clock_every = int(g("clock_every"))
        if self.clock_every < 1:
            raise ValueError(f"clock_every must be >= 1 tick, got {self.clock_every}")
        self.lockstep = Lockstep(self.period_ns, inputs, watchdog_ticks=int(g("watchdog_ticks")),
                                 start_tick=standby_end_tick(self.scenario.start_time, self.period_ns))
        self.end_tick = tick_at(self.scenario.duration, self.period_ns)
        self.finished = False
        self.exit_code = 0
        self.wall_start = math.nan
        self.wall_end = math.nan

        self.tick = SimTick(self.sim, self.scenario, markers_every=int(g("markers_every")), clock_every=self.clock_every)
        self.tick_handles_job = self.tick.handling is not None      # a job run: the twistlocks are an input
        if "twistlock" in inputs and not self.tick_handles_job:
            raise ValueError(f"lockstep_inputs: 'twistlock' but scenario {self.scenario.source} has no 'job:'")
        self.outlets = Outlets(self, self.tick.publishes)   # the one outbound path (msgs_py.ros.outlets)
        self.subs = {
            # raw: decoded by msgs_py.codecs (cheaper than rclpy's message objects)
            "crane": self.create_subscription(message_class(T.JOINT_RATE_CMD), T.JOINT_RATE_CMD.name,
                                              self._on_crane_cmd, qos_profile(T.JOINT_RATE_CMD), raw=True),
            "winch": self.create_subscription(message_class(T.WINCH_SPEED_CMD), T.WINCH_SPEED_CMD.name,
                                              self._on_winch_cmd, qos_profile(T.WINCH_SPEED_CMD), raw=True),
        }
        if self.tick_handles_job:
            self.subs["twistlock"] = self.create_subscription(message_class(T.TWISTLOCK_CMD), T.TWISTLOCK_CMD.name,
                                                              self._on_twistlock_cmd, qos_profile(T.TWISTLOCK_CMD),
                                                              raw=True)
        if self.sim.ballast is not None:
            self.subs["ballast"] = self.create_subscription(message_class(T.BALLAST_PUMP_CMD), T.BALLAST_PUMP_CMD.name,
                                                            self._on_ballast_cmd, qos_profile(T.BALLAST_PUMP_CMD),
                                                            raw=True)
        self.sub_target = self.create_subscription(message_class(T.LOADING_TARGET), T.LOADING_TARGET.name,
                                                   self._on_target, qos_profile(T.LOADING_TARGET))
        self.sub_stop = self.create_subscription(message_class(T.SIM_STOP), T.SIM_STOP.name, self._on_stop,
                                                 qos_profile(T.SIM_STOP), raw=True)
        self.stop_tick = None               # the last tick, once the launcher has asked for one
        self._publish([self.tick.target_message()])
        self._started = False
        self._gated = bool(g("wait_for_start"))
        self._gate_open = not self._gated
        self.sub_start = self.create_subscription(message_class(T.SIM_START), T.SIM_START.name, self._on_start,
                                                  qos_profile(T.SIM_START))
        self._wait_since = time.monotonic()
        self._ready_since = math.nan
        self._start_timer = self.create_timer(0.02, self._try_start)
        self._tick_timer = None
        self._watch_timer = None
        self._tick_wall = math.nan          # monotonic time the current tick's state went out
        self._republished = -math.inf       # monotonic time of the last start-up repeat
        self._watch_since = {n: 0.0 for n in inputs}
        self._gate_since = time.monotonic()
        self._malformed_seen: set[str] = set()
        self._absent: set[str] = set()      # inputs nobody published when the run started
        self.pacer: Pacer | None = None     # real-time mode, from the step of tick 0 on
        self._paused = False                # real time, a late start's first active tick: waited for as in lockstep
        # start-up only: has the FSM answered tick 0 (to name the node that did not answer)
        self._fsm_t0 = False
        self._fsm_probe = self.create_subscription(message_class(T.FSM_STATUS), T.FSM_STATUS.name,
                                                   self._on_fsm_probe, qos_profile(T.FSM_STATUS), raw=True)

    # -- start-up ------------------------------------------------------------------
    def _on_start(self, msg) -> None:
        if not self._gate_open:
            self._gate_open = True
            self._gate_since = time.monotonic()

    def _try_start(self) -> None:
        """Begin ticking once every required command publisher is matched (and, with
        ``wait_for_start``, the launcher has opened the start gate), then ``START_SETTLE``
        more: discovery is not symmetric, and the FSM must have matched this node's state
        publishers and received the latched target before tick 0, or a deterministic
        lockstep run starts a few ticks late (or waits on the watchdog)."""
        missing = [n for n in self.lockstep.inputs if self.subs[n].get_publisher_count() == 0]
        # start_timeout, not command_timeout: the launcher opens the gate once *it* has matched
        # every publisher, and this node's own match of one can come over a second later
        # (discovery is not symmetric: seen 1.5 s with a UDP-only Fast DDS profile that was tried,
        # where a 1 s wait started the run without the crane controller and its watchdog held the
        # job at t = 0.2 s)
        if missing and self._gate_open and self._gated and time.monotonic() - self._gate_since > self.start_timeout:
            # the launcher opened the gate without them (it waited start_timeout for an external
            # node that never came): start without; no tick-0 grace, the watchdog holds them
            self._absent = set(missing)
            for n in missing:
                self._diagnose("WARN", f"nothing publishes {COMMAND_TOPICS[n].name} {self.start_timeout:g} s after "
                                       f"the start gate opened: starting without {_OWNERS[n]}")
            missing = []
        if not self._gate_open:
            missing.append("start gate")
        # the settle counts from the gate's opening, not from this node's own match of its inputs:
        # it is also the time the other nodes have to match each other (the crane and the winch
        # the FSM's status, which is not sent again); run beside the launcher's settle, a crane
        # built last missed the FSM's answer to tick 0 and the run started without it
        if not missing and not math.isfinite(self._ready_since):
            self._ready_since = time.monotonic()
        if not missing and time.monotonic() - self._ready_since < START_SETTLE and not self._absent:
            return
        if missing:
            if time.monotonic() - self._wait_since > 5.0:
                self.get_logger().info("waiting for: " + ", ".join(
                    COMMAND_TOPICS[n].name if n in COMMAND_TOPICS else T.SIM_START.name for n in missing))
                self._wait_since = time.monotonic()
            return
        self._start_timer.cancel()
        self._started = True
        self.wall_start = time.perf_counter()
        self.get_logger().info(f"scenario '{self.scenario.name}': {self.scenario.duration:.1f} s, "
                               f"{'real-time' if self.realtime else 'lockstep'}")
        self._publish_watchdog()
        self._publish_state()
        # tick 0 is the lockstep's in both modes: real time starts once it is answered (_step)
        self._watch_timer = self.create_timer(min(0.05, self.command_timeout / 4), self._on_watch)

    def _on_fsm_probe(self, data: bytes) -> None:
        if decode_stamp_ns(data) == 0:
            self._fsm_t0 = True

    def _start_clock(self) -> None:
        """Real-time mode, tick 0 stepped: from now on one tick per control period."""
        self._watch_timer.cancel()
        self.pacer = Pacer(self.sim.control_period)
        self.pacer.start(time.monotonic())
        self._tick_timer = self.create_timer(self.sim.control_period, self._on_realtime_tick)

    def _pause_clock(self) -> None:
        """Real time, the state of the tick a late start leaves STANDBY at is out: wait for its
        answers as tick 0 is waited for (:meth:`Lockstep.wait_allowance`), the clock held."""
        self.destroy_timer(self._tick_timer)
        self._tick_timer = None
        self._paused = True
        self.pacer.pause(time.monotonic())
        self._watch_timer = self.create_timer(min(0.05, self.command_timeout / 4), self._on_watch)

    def _resume_clock(self) -> None:
        """That tick is stepped: one tick per control period again from now."""
        self.destroy_timer(self._watch_timer)
        self._watch_timer = None
        self._paused = False
        self.pacer.resume(time.monotonic())
        self._tick_timer = self.create_timer(self.sim.control_period, self._on_realtime_tick)

    # -- commands ------------------------------------------------------------------
    def _on_crane_cmd(self, data: bytes) -> None:
        try:
            js = decode_joint_state(data, T.CRANE_JOINTS)
            torque = decode_rotator_torque(data) if self.tick.rotator else None
        except MsgsError as exc:
            return self._malformed("crane", exc)
        # a run with the rotator holds (rates, its torque: None if the command has none) as the crane's command
        self._receive("crane", decode_stamp_ns(data), (js.velocity, torque) if self.tick.rotator else js.velocity)

    def _on_winch_cmd(self, data: bytes) -> None:
        try:
            js = decode_joint_state(data, (T.WINCH_JOINT,))
        except MsgsError as exc:
            return self._malformed("winch", exc)
        self._receive("winch", decode_stamp_ns(data), float(js.velocity[0]) if len(js.velocity) else math.nan)

    def _on_twistlock_cmd(self, data: bytes) -> None:
        try:
            request = decode_twistlock_cmd(data)
        except MsgsError as exc:
            return self._malformed("twistlock", exc)
        self._receive("twistlock", decode_stamp_ns(data), request)

    def _on_ballast_cmd(self, data: bytes) -> None:
        try:
            js = decode_joint_state(data, (T.BALLAST_JOINT,))
        except MsgsError as exc:
            return self._malformed("ballast", exc)
        self._receive("ballast", decode_stamp_ns(data), float(js.velocity[0]) if len(js.velocity) else math.nan)

    def _malformed(self, name: str, exc: Exception) -> None:
        """A command that cannot be read (a foreign controller's wrong joint names, say) is
        no answer: reported once per input, the watchdog does the rest."""
        if name not in self._malformed_seen:
            self._malformed_seen.add(name)
            self._diagnose("WARN", f"command on {COMMAND_TOPICS[name].name} ignored: {exc}")

    def _receive(self, name: str, stamp_ns: int, value) -> None:
        if self.finished or not self._started or name not in self.lockstep.slots:
            return
        try:
            self.lockstep.receive(name, stamp_ns, value)
        except ValueError as exc:
            self._diagnose("WARN", str(exc))
            return
        # lockstep, or real time's tick 0 and a late start's first active tick
        if (self.pacer is None or self._paused) and self.lockstep.ready():
            self._step()

    def _on_watch(self) -> None:
        """Lockstep timeout: step without the commands that did not come in time.  Until
        every input has answered once, and at the tick the FSM leaves STANDBY at (a scenario's
        ``start_time``), the wait is ``start_timeout`` (:meth:`Lockstep.wait_allowance`)."""
        timeout = self.lockstep.wait_allowance(self.command_timeout, self.start_timeout, self._absent)
        now = time.monotonic()
        if self.lockstep.silent(self._absent):
            # a node whose subscriptions matched only after the state went out (discovery is
            # not symmetric) never saw it: send this tick's state again; nodes that already
            # answered it drop the repeat (StampSync ignores stamps they have completed)
            if now - max(self._tick_wall, self._republished) > START_REPUBLISH:
                self._republished = now
                self._publish_state(repeat=True)
        if not self.finished and now - self._tick_wall > timeout:
            if self.sim.tick == 0:
                self._report_silent_start(timeout)
            self._step(count_late=True)

    def _report_silent_start(self, waited: float) -> None:
        """Tick 0 closes without an input's answer: name the node that did not answer."""
        silent = [s.name for s in self.lockstep.slots.values() if s.stamp_ns < 0 and s.missed == 0]
        if not silent:
            return
        who = ", ".join(f"{_OWNERS[n]} ({COMMAND_TOPICS[n].name})" for n in silent)
        why = "" if self._fsm_t0 else f"; fsm_node did not answer it either ({T.FSM_STATUS.name}), the controllers wait for it"
        self._diagnose("WARN", f"no answer to tick 0 after {waited:g} s from {who}{why}; starting without: the "
                               f"watchdog holds an input's actuators after {self.lockstep.watchdog_ticks} missed ticks")

    def _on_realtime_tick(self) -> None:
        if not self.finished and self.pacer.due(time.monotonic()):
            self._step(count_late=True)

    def _on_target(self, msg) -> None:
        top = messages.point_to_numpy(msg).xyz
        if np.all(np.isfinite(top)) and not np.allclose(top, self.sim.params.container.top_centre):
            self.sim.move_container(top)

    def _on_stop(self, data: bytes) -> None:
        """``/revolt_sim/stop``: the run's last tick (the launcher sends it when the operation
        is complete, ``settle`` s ahead); when the run is already past it, the tick being
        answered is the last."""
        self.stop_tick = tick_at(ns_to_seconds(decode_time_ns(data)), self.period_ns)

    @property
    def last_tick(self) -> int:
        """The tick whose state is the run's last (answered like any other, then the run ends)."""
        return self.end_tick if self.stop_tick is None else min(self.end_tick, self.stop_tick)

    # -- stepping --------------------------------------------------------------------
    def _step(self, count_late: bool = False) -> None:
        held = self.lockstep.advance(count_late=count_late)
        self._report_watchdog()
        if self.sim.tick >= self.last_tick:     # the last tick is answered: the run ends here
            self._finish()
            return
        rates = held.get("crane")
        winch = held.get("winch")
        flow = held.get("ballast")
        twistlock = held.get("twistlock")            # None: no request (or the FSM is silent)
        torque = None
        if self.tick.rotator and rates is not None:
            rates, torque = rates
        rates = np.zeros(3) if rates is None else rates     # None: lost (or not yet sent): hold
        winch = 0.0 if winch is None else winch
        flow = 0.0 if flow is None else flow                # a silent ballast node: the pump stops
        try:
            issues = self.tick.step(rates, winch, flow, twistlock, rotator_torque=torque)
        except SimulationDiverged as exc:
            self._diagnose("ERROR", f"simulation diverged, run stopped with the last finite state: {exc}")
            self.exit_code = 3
            self._finish()
            return
        for text in issues:
            self._diagnose("WARN", text)
        self._publish_state()
        if self.sim.tick == 1 and self._fsm_probe is not None:
            self.destroy_subscription(self._fsm_probe)
            self._fsm_probe = None
            if self.realtime:
                self._start_clock()
        if self._paused:
            self._resume_clock()
        elif self.pacer is not None and self.sim.tick == self.lockstep.start_tick:
            self._pause_clock()

    def _report_watchdog(self) -> None:
        events, self.lockstep.events[:] = list(self.lockstep.events), []
        if not events:
            return
        n = self.lockstep.watchdog_ticks
        for name, what, tick in events:
            t = tick * self.sim.control_period
            self._watch_since[name] = t
            topic = COMMAND_TOPICS[name].name
            if what == "lost":
                self._diagnose("ERROR", f"{_OWNERS[name]} commands stopped: no {topic} for {n} ticks at t = {t:.2f} s; "
                                        f"the simulator holds the {name} actuators")
            else:
                self._diagnose("OK", f"{_OWNERS[name]} commands resumed on {topic} at t = {t:.2f} s")
        self._publish_watchdog()

    def _publish_watchdog(self) -> None:
        self._publish([self.tick.watchdog_message([
            WatchdogEntry(s.name, COMMAND_TOPICS[s.name].name, s.lost, s.missed, self._watch_since[s.name])
            for s in self.lockstep.slots.values()])])

    def stop(self) -> None:
        """Stop ticking now (a launcher that ends the run early, e.g. on a failure)."""
        if not self.finished:
            self._finish()

    def _finish(self) -> None:
        self.finished = True
        self.wall_end = time.perf_counter()
        for timer in (self._tick_timer, self._watch_timer):
            if timer is not None:
                timer.cancel()
        extra = {}
        if self.pacer is not None:      # wall-clock facts: real-time runs only (lockstep bags stay reproducible)
            st = self.pacer.stats()
            extra = {"realtime_pace": f"{st['pace']:.4f}", "slipped_ticks": str(st["slipped"]),
                     **{f"tick_lateness_{q}_ms": f"{st['lateness_' + q] * 1e3:.2f}" for q in ("median", "p99", "max")}}
        self._publish([self.tick.finished_message(self.lockstep.late_counts(), extra)])

    def _diagnose(self, level: str, message: str) -> None:
        self.get_logger().warning(message)
        self._publish([self.tick.diagnostic(level, message)])

    # -- state -----------------------------------------------------------------------
    def _publish(self, msgs) -> None:
        self.outlets.publish(msgs)

    def _live(self, spec) -> bool:
        return self.outlets.live(spec)

    def _publish_state(self, repeat: bool = False) -> None:
        """The tick's messages (:meth:`SimTick.state_messages`: canonical CDR, published as
        bytes); ``repeat``: the lockstep state topics again (start-up, see :meth:`_on_watch`),
        without /clock, markers or excitations and without restarting the tick's timeout."""
        if not repeat:
            self._tick_wall = time.monotonic()
        self._publish(self.tick.state_messages(repeat=repeat, wanted=self._live))


def main(args=None) -> int:
    return node_main(lambda: RevoltSimNode(), args)


if __name__ == "__main__":
    raise SystemExit(main())
