"""The simulator's side of one tick, without ROS: step the plant with checked commands and
say what ``revolt_sim_node`` publishes (pure; DESIGN §8 layer 3, beside the controllers' ticks).

:class:`SimTick` is the one description of the simulator's messages: the node publishes the
``(topic, CDR bytes)`` pairs it returns, and the headless closed loop
(:mod:`loading_runs.closed_loop`) records the same pairs and decodes the controllers'
inputs from them, so both engines put the same bytes in a bag and feed the controllers the
same values (the quaternion of an odometry, for one, is what the controllers read back).

What is published when:

* once, at construction: ``/loading/target`` (latched);
* at the start and on every watchdog change: ``/revolt_sim/watchdog``;
* every tick k: ``/clock`` (every ``clock_every`` ticks), the state topics stamped t_k,
  ``/visualization/markers`` every ``markers_every`` ticks (with the sea surface in a sea
  state), ``/revolt_sim/excitation`` when the scenario has an excitation,
  ``/revolt_sim/spreader_force``, ``/environment/wave_elevation`` when the run has a sea
  state (``sim.waves``: ζ at the probe, the ship's initial midship x, y), ``/environment/wind``
  when the run has wind (``sim.wind``: the wind at 10 m the plant holds over the tick),
  ``/containers/poses`` when the scenario has containers (``scenario.containers``, DESIGN §10:
  :attr:`SimTick.yard`, their world poses at the tick's ship pose, a box on the hook at the
  spreader's yaw; they are also drawn in
  ``/visualization/markers``, ns ``containers``); in a run with the spreader rotator
  (``sim.yaw_plant``, :attr:`SimTick.rotator`) ``/spreader/odom`` carries the spreader's world
  yaw and yaw rate (otherwise identity and zero, the bytes of before);
* on a command issue that starts (a clamp, a non-finite value, ...): a WARN on
  ``/diagnostics``; at the end: the ``finished`` diagnostic (sim-time facts only);
* in a moored run (``sim.mooring``): each berth limit (:mod:`revolt_model.berth`, the
  scenario's ``berth_limits``) the first time it is exceeded, a WARN on ``/diagnostics``
  (``berth limit exceeded at t = ...: ...``), and the run's berth peaks and limits in the
  ``finished`` diagnostic's values (``berth_*``).
"""
from __future__ import annotations

from typing import Callable, Iterable

from msgs_py import topics as T
from msgs_py.codecs import (encode_ballast_state, encode_clock, encode_command_watchdog, encode_crane_joint_state,
                            encode_diagnostic_array, encode_marker_array, encode_odometry, encode_point_stamped,
                            encode_pose_array, encode_twistlock_state, encode_vector3_stamped, encode_winch_state, encode_wrench_stamped)
from msgs_py.records import WatchdogEntry

from revolt_model import Simulation
from revolt_model.berth import BerthLimits, BerthMonitor
from revolt_model.containers import ContainerYard, deck_slots
from revolt_model.handling import LoadHandling
from .visualization import container_boxes, scene

#: ``(topic, serialized message)``: what a tick hands to its publishers or to a bag.
Message = tuple[T.TopicSpec, bytes]
#: Which optional topics to build (the node: those someone subscribes to; a bag: all).
Wanted = Callable[[T.TopicSpec], bool]
EVERY = lambda spec: True  # noqa: E731

#: Ticks between ``/visualization/markers`` (10 Hz at the 20 ms control period).
MARKERS_EVERY = 5
NODE_NAME = "revolt_sim_node"
#: The simulator's command inputs: lockstep input name -> topic (``ballast`` only in a run with
#: anti-heeling ballast: :attr:`SimTick.command_inputs`).
COMMAND_TOPICS = {"crane": T.JOINT_RATE_CMD, "winch": T.WINCH_SPEED_CMD, "ballast": T.BALLAST_PUMP_CMD,
                  "twistlock": T.TWISTLOCK_CMD}
#: The command inputs of every run.
BASE_COMMAND_INPUTS = ("crane", "winch")
#: The state topics of a tick, in the order they go out (the lockstep inputs of the others).
STATE_TOPICS = (T.SHIP_ODOM, T.CRANE_JOINT_STATES, T.CRANE_TIP, T.SPREADER_ODOM, T.WINCH_STATE)


class SimTick:
    """One simulation and the scenario's loads on it; see the module docstring.

    :attr:`PUBLISHES`: every topic the simulator node advertises.

    ``scenario``: anything with ``target``, ``excitation`` (truthy if the ship is excited),
    ``ship_wrench(t)`` (6, N / N m, world) and ``spreader_force(t)`` (3, N, world).  The sea
    is ``sim.waves`` (a :class:`~revolt_model.waves.WaveField`, None in calm water);
    :attr:`wave_probe` is the world (x, y) of ``/environment/wave_elevation``, the ship's
    body origin when the tick is built (its initial midship).

    :attr:`publishes`: what this run's node advertises (:attr:`PUBLISHES`, plus
    :attr:`SEA_PUBLISHES` with a sea state, :attr:`WIND_PUBLISHES` with wind: a calm run's graph
    is what it was)."""

    PUBLISHES = (T.CLOCK_TOPIC,) + STATE_TOPICS + (T.MARKERS, T.EXCITATION, T.SPREADER_FORCE, T.DIAGNOSTICS,
                                                    T.WATCHDOG, T.LOADING_TARGET)
    #: Published only in a run with a sea state.
    SEA_PUBLISHES = (T.WAVE_ELEVATION,)
    #: Published only in a run with wind.
    WIND_PUBLISHES = (T.WIND,)
    #: Published only in a run with anti-heeling ballast (its state is a lockstep input of ballast_node).
    BALLAST_PUBLISHES = (T.BALLAST_STATE,)
    #: Published only in a run whose scenario has containers (DESIGN §10).
    CONTAINERS_PUBLISHES = (T.CONTAINER_POSES,)
    #: Published only in a job run (a scenario with ``job:``): the twistlocks, an input of fsm_node.
    JOB_PUBLISHES = (T.TWISTLOCK_STATE,)

    def __init__(self, sim: Simulation, scenario, *, markers_every: int = MARKERS_EVERY, clock_every: int = 1):
        if clock_every < 1:
            raise ValueError(f"clock_every must be >= 1 tick, got {clock_every}")
        self.sim = sim
        self.scenario = scenario
        self.markers_every = max(0, int(markers_every))
        self.clock_every = int(clock_every)
        self.issue_counts: dict[str, int] = {}
        self._issue_kinds: set[str] = set()
        self.waves = getattr(sim, "waves", None)
        self.wave_probe = None if self.waves is None else (float(sim.ship_pose[0]), float(sim.ship_pose[1]))
        self.wind = getattr(sim, "wind", None)
        self.ballast = getattr(sim, "ballast", None) is not None
        self.yard = container_yard(sim.params, getattr(scenario, "containers", ()))
        # the loading job: the plant handles the containers (model/handling.py)
        self.handling = LoadHandling(sim, self.yard, run_deck_slots(scenario)) \
            if getattr(scenario, "job", ()) and self.yard else None
        #: the run has the spreader rotator (its yaw in /spreader/odom, its torque in /crane/joint_rate_cmd)
        self.rotator = getattr(sim, "yaw_plant", None) is not None
        #: a moored run's berth limits, checked every tick (None without a mooring)
        self.berth = None
        if getattr(sim, "mooring", None) is not None:
            self.berth = BerthMonitor(getattr(scenario, "berth_limits", None) or BerthLimits(), sim.mooring,
                                      sim.params.ship.cog_body, float(getattr(scenario, "start_time", 0.0) or 0.0))

    @property
    def publishes(self) -> tuple:
        """Every topic this run's simulator advertises."""
        return (self.PUBLISHES + (self.SEA_PUBLISHES if self.waves is not None else ())
                + (self.WIND_PUBLISHES if self.wind is not None else ())
                + (self.BALLAST_PUBLISHES if self.ballast else ())
                + (self.CONTAINERS_PUBLISHES if self.yard is not None else ())
                + (self.JOB_PUBLISHES if self.handling is not None else ()))

    @property
    def command_inputs(self) -> tuple[str, ...]:
        """The command inputs of this run (:data:`COMMAND_TOPICS` keys): crane and winch, and
        the ballast pump's in a run with ballast."""
        return BASE_COMMAND_INPUTS + (("ballast",) if self.ballast else ()) + (
            ("twistlock",) if self.handling is not None else ())

    # -- what goes out ---------------------------------------------------------------
    def target_message(self) -> Message:
        """``/loading/target`` (latched), stamped 0."""
        return T.LOADING_TARGET, encode_point_stamped(0.0, self.scenario.target)

    def state_messages(self, *, repeat: bool = False, wanted: Wanted = EVERY) -> list[Message]:
        """The tick's messages, stamped t_k.  ``repeat``: only the state topics again (the
        node's start-up repeat for a subscriber that matched late)."""
        sim = self.sim
        t, tick = sim.time, sim.tick
        eta, nu = sim.ship_pose, sim.ship_twist
        out: list[Message] = []
        if not repeat and tick % self.clock_every == 0:
            out.append((T.CLOCK_TOPIC, encode_clock(t)))
        out += [
            (T.SHIP_ODOM, encode_odometry(t, eta[0:3], eta[3:6], nu[0:3], nu[3:6])),
            (T.CRANE_JOINT_STATES, encode_crane_joint_state(t, sim.joint_angles, sim.joint_rates)),
            (T.CRANE_TIP, encode_point_stamped(t, sim.crane_tip)),
            (T.SPREADER_ODOM, self._spreader_odometry(t)),
            (T.WINCH_STATE, encode_winch_state(t, sim.wire_length, sim.winch_speed, sim.wire_tension)),
        ]
        if self.handling is not None:       # a job run: both are fsm_node's inputs every tick
            out.append((T.CONTAINER_POSES, self._container_poses(t, eta)))
            st = self.handling.state
            out.append((T.TWISTLOCK_STATE, encode_twistlock_state(
                t, st.phase, -1 if st.container is None else self.yard.ids.index(st.container))))
        if self.ballast:
            out.append((T.BALLAST_STATE, encode_ballast_state(t, sim.ballast_transfer, sim.ballast_flow,
                                                              sim.ballast_moment)))
        if repeat:
            return out
        if self.markers_every and tick % self.markers_every == 0 and wanted(T.MARKERS):
            prims = scene(sim)
            if self.yard is not None:
                prims += container_boxes(self.yard, eta, sim.spreader_position, sim.spreader_yaw)
            out.append((T.MARKERS, encode_marker_array(t, prims)))
        if self.scenario.excitation and wanted(T.EXCITATION):
            w = self.scenario.ship_wrench(t)
            out.append((T.EXCITATION, encode_wrench_stamped(t, w[0:3], w[3:6])))
        if wanted(T.SPREADER_FORCE):
            out.append((T.SPREADER_FORCE, encode_wrench_stamped(t, self.scenario.spreader_force(t), (0.0, 0.0, 0.0))))
        if self.waves is not None and wanted(T.WAVE_ELEVATION):
            x, y = self.wave_probe
            out.append((T.WAVE_ELEVATION, encode_point_stamped(t, (x, y, self.waves.elevation(x, y, t)))))
        if self.wind is not None and wanted(T.WIND):
            vx, vy = self.wind.velocity(t)
            out.append((T.WIND, encode_vector3_stamped(t, (vx, vy, 0.0))))
        if self.yard is not None and self.handling is None and wanted(T.CONTAINER_POSES):
            out.append((T.CONTAINER_POSES, self._container_poses(t, eta)))
        return out

    def _container_poses(self, t: float, eta) -> bytes:
        """``/containers/poses``: every container's world pose (a box on the hook at the spreader's yaw)."""
        sim = self.sim
        return encode_pose_array(t, *self.yard.world_poses(eta, sim.spreader_position, spreader_yaw=sim.spreader_yaw))

    def _spreader_odometry(self, t: float) -> bytes:
        """``/spreader/odom``: without the rotator no orientation and no rate (the bytes of a run
        without it); with it the spreader's world yaw and yaw rate."""
        sim = self.sim
        if not self.rotator:
            return encode_odometry(t, sim.spreader_position, (0.0, 0.0, 0.0), sim.spreader_velocity, (0.0, 0.0, 0.0),
                                   child_frame_id=T.SPREADER_FRAME)
        return encode_odometry(t, sim.spreader_position, (0.0, 0.0, sim.spreader_yaw), sim.spreader_velocity,
                               (0.0, 0.0, sim.spreader_yaw_rate), child_frame_id=T.SPREADER_FRAME)

    def watchdog_message(self, entries: Iterable[WatchdogEntry]) -> Message:
        """``/revolt_sim/watchdog``: every command input's state, stamped now."""
        return T.WATCHDOG, encode_command_watchdog(self.sim.time, entries)

    def diagnostic(self, level: str, message: str, values: dict | None = None) -> Message:
        """A ``/diagnostics`` status of the simulator, stamped now."""
        return T.DIAGNOSTICS, encode_diagnostic_array(self.sim.time, [(level, NODE_NAME, message, values or {})])

    def finished_message(self, late: dict[str, int], extra: dict[str, str] | None = None) -> Message:
        """The end-of-run diagnostic: sim-time facts only (wall time would make two runs'
        bags differ): sim time, late commands per input, command issues per kind; then
        ``extra`` (a real-time run's pace and tick lateness: wall-clock facts, which only a
        real-time run, not reproducible anyway, adds)."""
        values = {"sim_time": f"{self.sim.time:.3f}", **{f"late_{k}": str(v) for k, v in late.items()},
                  **{f"command_{k}": str(v) for k, v in sorted(self.issue_counts.items())},
                  **(self.berth.values() if self.berth is not None else {}), **(extra or {})}
        return self.diagnostic("OK", "finished", values)

    # -- stepping --------------------------------------------------------------------
    def step(self, joint_rates, winch_speed: float, ballast_flow: float = 0.0, twistlock: str | None = None,
             rotator_torque=None) -> list[str]:
        """Integrate one tick with the held commands through the actuator checks (``twistlock``: the
        job's request to the twistlocks; ``rotator_torque``, N m: the rotator's, decoded from
        ``/crane/joint_rate_cmd`` in a run with it; None = 0); returns
        the command issues that start this tick, as text for a WARN on ``/diagnostics``
        (:meth:`diagnostic`).  Raises :class:`~revolt_model.SimulationDiverged`
        (the state stays at the last finite one)."""
        sim = self.sim
        t = sim.time
        if self.handling is not None:      # the twistlocks and the surface under the load, for this tick
            self.handling.update(t, twistlock)
        extra = {"rotator_torque": 0.0 if rotator_torque is None else rotator_torque} if self.rotator else {}
        cmd = sim.step_checked(joint_rates, winch_speed, external=self.scenario.ship_wrench(t),
                               spreader_force=self.scenario.spreader_force(t), ballast_flow=ballast_flow, **extra)
        out = []
        kinds = {i.kind for i in cmd.issues}
        for i in cmd.issues:
            self.issue_counts[i.kind] = self.issue_counts.get(i.kind, 0) + 1
            if i.kind not in self._issue_kinds:
                out.append(f"command {i.kind} at t = {t:.2f} s: {i.message}")
        self._issue_kinds = kinds
        if self.berth is not None:
            eta = sim.ship_pose
            out += [e.text for e in self.berth.update(sim.time, eta, *sim.mooring.loads(eta, sim.ship_twist))]
        return out


def container_yard(params, containers) -> ContainerYard | None:
    """The :class:`~revolt_model.containers.ContainerYard` of a scenario's
    ``containers`` (items with ``id``, ``mass``, ``frame``, ``position``, ``yaw``), or None
    without any (the run publishes no ``/containers/poses``)."""
    if not containers:
        return None
    return ContainerYard.from_poses(params, [(c.id, c.mass, c.frame, (*c.position, c.yaw)) for c in containers])


def run_deck_slots(scenario) -> tuple:
    """The ship's deck slots of a job run (:func:`revolt_model.containers.deck_slots`): where its
    ``containers`` stand on the deck and where its ``job`` takes boxes onto it."""
    return deck_slots([(c.position, c.yaw, c.frame) for c in getattr(scenario, "containers", ())]
                      + [(m.position, m.yaw, m.frame) for m in getattr(scenario, "job", ())])
