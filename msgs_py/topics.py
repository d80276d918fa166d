"""Topic table: every topic of the project with its message type, QoS, owner and meaning.

This is the only module that spells topic names (DESIGN §5).  Nodes, the recorder and the
plotter import the :class:`TopicSpec` constants below; ``TOPICS`` maps name -> spec.

QoS (see :class:`Qos`):

* ``STATE`` / ``COMMAND`` / ``DEBUG``: reliable, volatile, keep-last 10.  Lockstep stepping
  (DESIGN §6) has at most one message per topic in flight per tick, so 10 is ample.
* ``CLOCK``: reliable, keep-last 10 (rclpy's own ``/clock`` subscriber is best effort, depth 1,
  which is compatible with a reliable publisher).
* ``LATCHED``: reliable, transient-local, keep-last 1 — ``/loading/target`` and ``/fsm/state``,
  so that a node or recorder that joins late still gets the current value.

Controller debug topics (so that every thesis figure, ch. 8, can be drawn from a bag) live
under the owning node's namespace: ``/crane_control/*``, ``/winch/*``, ``/revolt_sim/*``.
Plain data, no rclpy and no generated message classes (DESIGN §8, messages layer): the
rclpy profile and the message class of a row come from :func:`msgs_py.ros.qos_profile` and
:func:`msgs_py.ros.message_class`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Joint names of the crane (DESIGN §2), in the order of q = [θ1, θ2, θ3].
CRANE_JOINTS: tuple[str, str, str] = ("slew", "luff", "knuckle")
#: Joint name of the winch (position = unstretched wire length).
WINCH_JOINT = "winch"
#: The spreader rotator's name in ``/crane/joint_rate_cmd`` (effort = torque command), only in a
#: run with the rotator.
ROTATOR_JOINT = "spreader_rotator"
#: Inertial frame id and ship body frame id.
WORLD_FRAME = "world"
SHIP_FRAME = "revolt"
SPREADER_FRAME = "spreader"
#: Values of ``/fsm/state`` (DESIGN §5); fallback states may be added by fsm_node.
FSM_STATES: tuple[str, ...] = ("STANDBY", "CRANE_TRANSPORT", "SWAY_COMPENSATION",
                               "WIRE_CONTROL", "HOLD", "ABORTED")


@dataclass(frozen=True)
class Qos:
    """A QoS profile as plain data (rclpy's profile: :func:`msgs_py.ros.qos_profile`).

    Attributes
    ----------
    depth : int
        Keep-last history depth (messages).
    reliable : bool
        Reliable (True) or best-effort delivery.
    transient_local : bool
        Transient-local durability (late joiners get the last ``depth`` messages).
    """

    depth: int = 10
    reliable: bool = True
    transient_local: bool = False

    def to_rosbag2(self) -> dict[str, Any]:
        """The profile as rosbag2 writes it in ``offered_qos_profiles`` (metadata v9)."""
        zero = {"sec": 0, "nsec": 0}  # rmw default: "unspecified" (no deadline/lifespan)
        return {
            "history": "keep_last", "depth": self.depth,
            "reliability": "reliable" if self.reliable else "best_effort",
            "durability": "transient_local" if self.transient_local else "volatile",
            "deadline": zero, "lifespan": zero,
            "liveliness": "automatic", "liveliness_lease_duration": zero,
            "avoid_ros_namespace_conventions": False,
        }


STATE = Qos(depth=10)
COMMAND = Qos(depth=10)
DEBUG = Qos(depth=10)
CLOCK = Qos(depth=10)
LATCHED = Qos(depth=1, transient_local=True)


@dataclass(frozen=True)
class TopicSpec:
    """One row of the topic table.

    Attributes
    ----------
    name : str
        Absolute topic name.
    type_name : str
        Message type ``pkg/msg/Type``.
    qos : Qos
        Profile used by the publisher and by every subscriber.
    owner : str
        Node that publishes it.
    doc : str
        Content, fields and units.
    """

    name: str
    type_name: str
    qos: Qos
    owner: str
    doc: str


# --- DESIGN §5 (do not rename) ----------------------------------------------------------------
CLOCK_TOPIC = TopicSpec("/clock", "rosgraph_msgs/msg/Clock", CLOCK, "revolt_sim_node",
                        "simulation time")
SHIP_ODOM = TopicSpec(
    "/revolt/odom", "nav_msgs/msg/Odometry", STATE, "revolt_sim_node",
    "ship body-origin pose in world (orientation from roll/pitch/yaw, zyx), twist in body "
    "frame (m/s, rad/s); child_frame_id 'revolt'")
CRANE_JOINT_STATES = TopicSpec(
    "/crane/joint_states", "sensor_msgs/msg/JointState", STATE, "revolt_sim_node",
    "names slew, luff, knuckle; position rad, velocity rad/s")
CRANE_TIP = TopicSpec("/crane/tip", "geometry_msgs/msg/PointStamped", STATE,
                      "revolt_sim_node", "measured crane tip position in world (m)")
SPREADER_ODOM = TopicSpec(
    "/spreader/odom", "nav_msgs/msg/Odometry", STATE, "revolt_sim_node",
    "spreader CoG position in world (m) and velocity (m/s, world axes: the spreader does not "
    "rotate); child_frame_id 'spreader'. In a run with the spreader rotator: orientation = "
    "the spreader's world yaw about +z (roll, pitch 0) and angular.z = its yaw rate (rad/s); the "
    "linear velocity stays in world axes")
WINCH_STATE = TopicSpec(
    "/winch/state", "sensor_msgs/msg/JointState", STATE, "revolt_sim_node",
    "name winch: position = unstretched wire length (m), velocity = payout (m/s), "
    "effort = wire tension (N)")
LOADING_TARGET = TopicSpec("/loading/target", "geometry_msgs/msg/PointStamped", LATCHED,
                           "scenario / user", "container top centre in world (m)")
FSM_STATE = TopicSpec("/fsm/state", "std_msgs/msg/String", LATCHED, "fsm_node",
                      "current FSM state, one of FSM_STATES (published on change)")
JOINT_RATE_CMD = TopicSpec("/crane/joint_rate_cmd", "sensor_msgs/msg/JointState", COMMAND,
                           "crane_control_node", "velocity = commanded joint rates (rad/s). In a run "
                           "with the spreader rotator a fourth name spreader_rotator: its effort "
                           "= the rotator's torque command (N m about world +z), its velocity 0 and the "
                           "crane joints' efforts 0 (unused): the command stays one lockstep input")
WINCH_SPEED_CMD = TopicSpec("/winch/speed_cmd", "sensor_msgs/msg/JointState", COMMAND,
                            "winch_node", "name winch, velocity = commanded payout (m/s)")
MARKERS = TopicSpec("/visualization/markers", "visualization_msgs/msg/MarkerArray",
                    Qos(depth=5), "revolt_sim_node",
                    "ship, crane links, wire, spreader, container; in a sea state also the sea "
                    "surface around the ship (ns 'sea', TRIANGLE_LIST)")
DIAGNOSTICS = TopicSpec("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                        Qos(depth=10), "any node", "faults and warnings")

# --- controller / simulator debug topics (for the thesis figures, ch. 8) ------------------------
TIP_SETPOINT = TopicSpec(
    "/crane_control/tip_setpoint", "geometry_msgs/msg/PointStamped", DEBUG,
    "crane_control_node", "desired crane tip (end-effector) position x_d in world (m), the "
    "setpoint station keeping tracks (improved mode: the transport's world path until t_f); "
    "figs 39-41, 63-71, 85-87")
TIP_ERROR = TopicSpec(
    "/crane_control/tip_error", "geometry_msgs/msg/Vector3Stamped", DEBUG,
    "crane_control_node", "station-keeping error e = x_d - x_m in world (m); figs 64, 67, 70")
STATION_KEEPING_CMD = TopicSpec(
    "/crane_control/station_keeping_cmd", "geometry_msgs/msg/Vector3Stamped", DEBUG,
    "crane_control_node", "station-keeping tip velocity command u_sk in world (m/s); "
    "figs 65, 68, 71")
SWAY_ERROR = TopicSpec(
    "/crane_control/sway_error", "geometry_msgs/msg/Vector3Stamped", DEBUG,
    "crane_control_node", "sway error e_sway = spreader - crane tip in world, x and y used, "
    "z = 0 (m); figs 54, 56, 58, 61")
SWAY_CMD = TopicSpec(
    "/crane_control/sway_cmd", "geometry_msgs/msg/Vector3Stamped", DEBUG,
    "crane_control_node", "sway-compensation tip velocity command u_sway in world (m/s), zero in "
    "every state with --no-sway-comp; figs 59, 62")
JOINT_REFERENCE = TopicSpec(
    "/crane_control/joint_reference", "trajectory_msgs/msg/JointTrajectory", DEBUG,
    "crane_control_node", "point-to-point reference: joint_names slew, luff, knuckle; one point "
    "with positions q_r (rad), velocities q̇_r (rad/s), accelerations q̈_r (rad/s²), "
    "time_from_start 0; figs 42-50, 91-99")
P2P_GOAL = TopicSpec(
    "/crane_control/p2p_goal", "trajectory_msgs/msg/JointTrajectory", LATCHED,
    "crane_control_node", "point-to-point constraints (Table 7/8): points[0] = q_i, q̇_i, q̈_i "
    "at time 0, points[1] = q_f, q̇_f, q̈_f at time_from_start t_f; published per motion")
WINCH_LENGTH_REF = TopicSpec(
    "/winch/length_ref", "sensor_msgs/msg/JointState", DEBUG, "winch_node",
    "name winch: position = desired unstretched wire length δ_d (m), velocity = its rate "
    "(m/s), from the reference filter incl. heave compensation; figs 75, 79")
WINCH_LENGTH_ERROR = TopicSpec(
    "/winch/length_error", "sensor_msgs/msg/JointState", DEBUG, "winch_node",
    "name winch: position = e_wire = δ_d - δ_m (m), velocity = rate error (m/s); figs 76, 80")
WINCH_CMD_COMPONENTS = TopicSpec(
    "/winch/cmd_components", "geometry_msgs/msg/Vector3Stamped", DEBUG, "winch_node",
    "parts of /winch/speed_cmd (m/s): x = the reference filter's rate fed forward, "
    "y = the winch PID's output (its reference holds the heave offset), z = the heave "
    "offset's rate fed forward (0 without the winch's heave compensation, --no-heave-comp / "
    "--heave-comp crane); x + y + z is the command (x = z = 0 in thesis mode); figs 77, 81")
SPREADER_SETPOINT = TopicSpec(
    "/winch/spreader_setpoint", "geometry_msgs/msg/PointStamped", DEBUG, "winch_node",
    "where the wire reference puts the spreader CoG (m, world): x, y of the measured tip, "
    "z = z_tip - L_ref (1 + m g / EA); while wire control runs; figs 74, 78")
EXCITATION = TopicSpec(
    "/revolt_sim/excitation", "geometry_msgs/msg/WrenchStamped", DEBUG, "revolt_sim_node",
    "scenario excitation on the ship, world axes: force (N), torque (N·m); fig 73 (heave forcing)")
SPREADER_FORCE = TopicSpec(
    "/revolt_sim/spreader_force", "geometry_msgs/msg/WrenchStamped", DEBUG, "revolt_sim_node",
    "scenario excitation on the spreader (the §8.3 impulse), world axes: force (N), torque 0; fig 52")

FSM_STATUS = TopicSpec(
    "/fsm/status", "diagnostic_msgs/msg/DiagnosticArray", COMMAND, "fsm_node",
    "FSM decision for the tick it answers, every tick (lockstep: the controllers wait for the "
    "status stamped t_k before they command tick k): status[0].name 'fsm', message = state, "
    "values reason, since (s, sim time the state was entered) and the controllers it enables, "
    "transport, sway, station_keeping, wire_control = '1' / '0' (sway = the sway phase's "
    "feedback; with --no-sway-comp the crane keeps its sway term at zero under it)")

SIM_START = TopicSpec(
    "/revolt_sim/start", "std_msgs/msg/Empty", LATCHED, "loading_run",
    "start gate: with wait_for_start, the simulator publishes its first tick only after this "
    "(the launcher sends it once the recorder has matched every publisher)")

SIM_STOP = TopicSpec(
    "/revolt_sim/stop", "builtin_interfaces/msg/Time", LATCHED, "loading_run",
    "the run's last tick (sim time): the simulator answers it like any other, then publishes "
    "'finished' on /diagnostics and stops (the launcher sends it when the operation is "
    "complete, --settle s ahead; a run without it ends at the scenario's duration)")

WATCHDOG = TopicSpec(
    "/revolt_sim/watchdog", "diagnostic_msgs/msg/DiagnosticArray", LATCHED, "revolt_sim_node",
    "command watchdog, published when it changes: one status per command input, name "
    "'watchdog/crane' or 'watchdog/winch', message 'alive' or 'lost' (level ERROR: no command "
    "for watchdog_ticks ticks, the simulator holds that actuator), values topic, missed "
    "(consecutive ticks), since (s, sim time of the change)")

# --- environment (DESIGN §9) ----------------------------------------------------------------------
WAVE_ELEVATION = TopicSpec(
    "/environment/wave_elevation", "geometry_msgs/msg/PointStamped", STATE, "revolt_sim_node",
    "wave elevation at the probe point, world (m): x, y = the probe, fixed at the ship's initial "
    "midship (body-origin) position, z = ζ(x, y, t) there; every tick, only in a run with a sea state "
    "(truth of the wave model: no controller reads it)")
WIND = TopicSpec(
    "/environment/wind", "geometry_msgs/msg/Vector3Stamped", STATE, "revolt_sim_node",
    "the wind at 10 m above the sea, world (m/s): x, y = its velocity (mean plus gust, blowing "
    "towards), z = 0; the value the plant holds over the tick; every tick, only in a run with wind "
    "(truth of the wind model: no controller reads it)")

# --- anti-heeling ballast (only in a run whose scenario has a ``ballast:`` block) -----------------
#: Joint name of the ballast transfer (position = water moved to port).
BALLAST_JOINT = "ballast_transfer"
BALLAST_STATE = TopicSpec(
    "/ballast/state", "sensor_msgs/msg/JointState", STATE, "revolt_sim_node",
    "name ballast_transfer: position = water moved from the starboard to the port wing tank "
    "since the design load (kg; negative: to starboard), velocity = the pump's flow (kg/s, + to "
    "port), effort = the tanks' heeling moment about the world x axis (N·m)")
BALLAST_PUMP_CMD = TopicSpec(
    "/ballast/pump_cmd", "sensor_msgs/msg/JointState", COMMAND, "ballast_node",
    "name ballast_transfer, velocity = commanded pump flow (kg/s, + to port); a lockstep input "
    "of the simulator in a ballast run")

#: Every topic of the project, by name (DESIGN §5 first, then debug topics; new rows go last:
#: a bag's channel ids follow this order).
TOPICS: dict[str, TopicSpec] = {t.name: t for t in (
    CLOCK_TOPIC, SHIP_ODOM, CRANE_JOINT_STATES, CRANE_TIP, SPREADER_ODOM, WINCH_STATE,
    LOADING_TARGET, FSM_STATE, JOINT_RATE_CMD, WINCH_SPEED_CMD, MARKERS, DIAGNOSTICS,
    TIP_SETPOINT, TIP_ERROR, STATION_KEEPING_CMD, SWAY_ERROR, SWAY_CMD, JOINT_REFERENCE,
    P2P_GOAL, WINCH_LENGTH_REF, WINCH_LENGTH_ERROR, WINCH_CMD_COMPONENTS, SPREADER_SETPOINT,
    EXCITATION, SPREADER_FORCE, FSM_STATUS, SIM_START, SIM_STOP, WATCHDOG, WAVE_ELEVATION, WIND,
    BALLAST_STATE, BALLAST_PUMP_CMD)}


# --- containers and the loading job (DESIGN §10) ----------------------------------------------------
CONTAINER_POSES = TopicSpec(
    "/containers/poses", "geometry_msgs/msg/PoseArray", STATE, "revolt_sim_node",
    "every container of the scenario, in the order of its containers: list, world: position = the "
    "bottom-face centre (m), orientation = the container's yaw composed with the ship's attitude for a "
    "ship-borne one (a stacked one follows the box below, one on the hook the spreader); every tick, "
    "only in a run whose scenario has containers")
TOPICS[CONTAINER_POSES.name] = CONTAINER_POSES

# --- the loading job (only in a run whose scenario has a ``job:``) -------------------------------
#: Joint name of the twistlocks in their command and state.
TWISTLOCK_JOINT = "twistlocks"
#: ``/spreader/twistlocks`` position codes, in order (model/twistlocks.py's phases).
TWISTLOCK_PHASES = ("UNLOCKED", "LOCKING", "LOCKED", "UNLOCKING")
#: ``/spreader/twistlock_cmd`` position codes: request -> value.
TWISTLOCK_REQUESTS = {"lock": 1.0, "unlock": -1.0, None: 0.0}
TWISTLOCK_STATE = TopicSpec(
    "/spreader/twistlocks", "sensor_msgs/msg/JointState", STATE, "revolt_sim_node",
    "name twistlocks: position = the interlock's phase, 0 UNLOCKED, 1 LOCKING, 2 LOCKED, 3 UNLOCKING; "
    "velocity = the index (in the scenario's containers:) of the container the pins engage, -1 none; "
    "every tick, only in a job run")
TWISTLOCK_CMD = TopicSpec(
    "/spreader/twistlock_cmd", "sensor_msgs/msg/JointState", COMMAND, "fsm_node",
    "name twistlocks: position = the request, 1 lock, -1 unlock, 0 none (the plant's interlock decides); "
    "every tick, a lockstep input of the simulator in a job run")
TOPICS[TWISTLOCK_STATE.name] = TWISTLOCK_STATE
TOPICS[TWISTLOCK_CMD.name] = TWISTLOCK_CMD
#: The job's phases on ``/fsm/state`` besides FSM_STATES (fsm_node.job).
JOB_STATES: tuple[str, ...] = ("LOCK", "HOIST", "TRANSPORT_LOADED", "SET_DOWN", "UNLOCK", "HOIST_EMPTY")
#: The job's phases that haul the wire in off a target: HOIST (a locked box) and HOIST_EMPTY.
JOB_HOIST_STATES: tuple[str, ...] = (JOB_STATES[1], JOB_STATES[5])

#: Topics with a message at every control tick of a run (when the run publishes them at all): the
#: simulator's state and truth topics, the lockstep commands, the FSM's status (a bag's
#: completeness is checked on these: bags.completeness).
TICK_TOPICS: tuple[str, ...] = tuple(s.name for s in (
    CLOCK_TOPIC, SHIP_ODOM, CRANE_JOINT_STATES, CRANE_TIP, SPREADER_ODOM, WINCH_STATE,
    JOINT_RATE_CMD, WINCH_SPEED_CMD, FSM_STATUS, EXCITATION, SPREADER_FORCE,
    WAVE_ELEVATION, WIND, BALLAST_STATE, BALLAST_PUMP_CMD, CONTAINER_POSES,
    TWISTLOCK_STATE, TWISTLOCK_CMD))
#: Topics with a message at every tick while the controller they describe runs (the crane's and
#: the winch's debug topics; a job's wire control runs once per move, with gaps between).
PHASE_TOPICS: tuple[str, ...] = tuple(s.name for s in (
    TIP_SETPOINT, TIP_ERROR, STATION_KEEPING_CMD, SWAY_ERROR, SWAY_CMD, JOINT_REFERENCE,
    WINCH_LENGTH_REF, WINCH_LENGTH_ERROR, WINCH_CMD_COMPONENTS, SPREADER_SETPOINT))


# --- landing on a moving deck (DESIGN §10; only in a job run; docs/landing.md) ------------------------
#: s, the horizons of ``/ship_motion/forecast``'s poses (pose i at t + FORECAST_HORIZONS[i]).
FORECAST_HORIZONS: tuple[float, ...] = tuple(0.5 * k for k in range(17))
LANDING_RELATIVE_ERROR = TopicSpec(
    "/landing/relative_error", "geometry_msgs/msg/Vector3Stamped", DEBUG, "fsm_node",
    "the spreader's bottom-face centre minus the job leg's landing point (m), in the target's own frame: "
    "header.frame_id 'world' for a quay target (world axes), 'revolt' for a deck target (the ship's body "
    "axes: the error a deck crew would see); every tick of a leg and of the job's phases on its target. "
    "Vector3Stamped, not PointStamped: it is a displacement between two points, not a position")
SHIP_MOTION_FORECAST = TopicSpec(
    "/ship_motion/forecast", "geometry_msgs/msg/PoseArray", DEBUG, "fsm_node",
    "the supervisor's forecast of the leg's deck target from the measured ship motion "
    "(control_common.ship_motion_prediction, /revolt/odom only), world: pose i = the target point's "
    "predicted position (m) and the ship's predicted attitude (quaternion) at header.stamp + "
    "FORECAST_HORIZONS[i] (0, 0.5, ..., 8 s); published each time the landing or lift-off asks the "
    "predictor (every forecast_interval), only over a deck target once the predictor is warm")
TOPICS[LANDING_RELATIVE_ERROR.name] = LANDING_RELATIVE_ERROR
TOPICS[SHIP_MOTION_FORECAST.name] = SHIP_MOTION_FORECAST

@dataclass(frozen=True)
class ServiceSpec:
    """One service of the project: absolute name, ``pkg/srv/Type``, owner, meaning."""

    name: str
    type_name: str
    owner: str
    doc: str


FSM_RESUME = ServiceSpec(
    "/fsm/resume", "std_srvs/srv/Trigger", "fsm_node",
    "leave HOLD and continue the operation from a safe state (transport re-planned from the "
    "current joints; sway, wire control restart); refused (success false, message why) while "
    "a fault persists")
FSM_ABORT = ServiceSpec(
    "/fsm/abort", "std_srvs/srv/Trigger", "fsm_node",
    "stop the operation: ABORTED (everything off, joints stopped, winch holding) until a new "
    "/loading/target arrives")
#: Every service of the project, by name.
SERVICES: dict[str, ServiceSpec] = {s.name: s for s in (FSM_RESUME, FSM_ABORT)}


def topic(name: str) -> TopicSpec:
    """Return the spec of ``name``; ``KeyError`` with the known names if it is not in the table."""
    try:
        return TOPICS[name]
    except KeyError:
        raise KeyError(f"unknown topic {name!r}; known: {', '.join(TOPICS)}") from None


def qos_text(q: Qos) -> str:
    """A profile in words, e.g. ``reliable, depth 10, transient local`` (volatile unless said)."""
    return ("reliable" if q.reliable else "best effort") + f", depth {q.depth}" \
        + (", transient local" if q.transient_local else "")


def table() -> str:
    """Every topic and service of the project as a Markdown table (name, type, publisher,
    QoS, content): ``python -m msgs_py.topics``.  DESIGN §5 lists the contract's topics;
    this prints those and every one the project added, from the one table above."""
    rows = ["| topic | type | from | QoS | content |", "|---|---|---|---|---|"]
    for t in TOPICS.values():
        rows.append(f"| `{t.name}` | {t.type_name} | {t.owner} | {qos_text(t.qos)} | {t.doc} |")
    rows += ["", "| service | type | server | meaning |", "|---|---|---|---|"]
    rows += [f"| `{s.name}` | {s.type_name} | {s.owner} | {s.doc} |" for s in SERVICES.values()]
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
