"""Records of the topics' content as plain Python/numpy (no ROS), and the key/value protocols
carried in ``diagnostic_msgs/DiagnosticArray`` (``/fsm/status``, ``/revolt_sim/watchdog``).

Both readers return these records: the parsers of message objects
(:mod:`msgs_py.ros.messages`, ``*_to_numpy``) and the raw CDR decoders
(:mod:`msgs_py.codecs`, ``decode_*``); the constructors below (:func:`odometry_arrays`,
:func:`joint_state_arrays`, :func:`fsm_status_record`, :func:`watchdog_records`) are the one
place where fields become records, so both give the same records and the same errors.

Conventions (DESIGN §2): SI units, radians, rpy zyx (R = Rz(ψ)Ry(θ)Rx(φ)), quaternions
[x, y, z, w]; times ``t`` in seconds.  Arrays are float copies.

Diagnostic statuses are written as ``(level, name, message, values)`` tuples (level one of
:data:`DIAGNOSTIC_LEVELS`, values a mapping of str) and read as ``(name, message, [(key,
value), ...])`` tuples.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from msgs_py.errors import ConversionError
from revolt_model.rotations import rpy_from_quaternion


class Stamped(NamedTuple):
    """A stamped 3-vector: ``t`` (s), ``xyz`` (3,), ``frame_id``."""

    t: float
    xyz: np.ndarray
    frame_id: str


class OdometryArrays(NamedTuple):
    """Odometry as arrays: position (m, parent frame), rpy (rad), quaternion [x,y,z,w],
    linear (m/s) and angular (rad/s) velocity in the child frame."""

    t: float
    position: np.ndarray
    rpy: np.ndarray
    quaternion: np.ndarray
    linear: np.ndarray
    angular: np.ndarray
    frame_id: str
    child_frame_id: str


class JointStateArrays(NamedTuple):
    """JointState as arrays; absent fields are empty arrays."""

    t: float
    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class JointReferenceArrays(NamedTuple):
    """Joint reference q_r (rad), q̇_r (rad/s), q̈_r (rad/s²) at time ``t`` (s)."""

    t: float
    names: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


class P2PGoalArrays(NamedTuple):
    """Point-to-point constraints: initial/final q, q̇, q̈ and duration t_f (s)."""

    t: float
    names: tuple[str, ...]
    q_i: np.ndarray
    qd_i: np.ndarray
    qdd_i: np.ndarray
    q_f: np.ndarray
    qd_f: np.ndarray
    qdd_f: np.ndarray
    t_f: float


class Wrench(NamedTuple):
    """Force (N) and torque (N·m) at ``t`` (s) in ``frame_id``."""

    t: float
    force: np.ndarray
    torque: np.ndarray
    frame_id: str


def odometry_arrays(t: float, position, quaternion, linear, angular, frame_id: str,
                    child_frame_id: str) -> OdometryArrays:
    """:class:`OdometryArrays` from the fields of an Odometry (rpy from the quaternion)."""
    quat = np.array(quaternion, dtype=float)
    if not any(quat):        # a zero quaternion is no rotation: rpy NaN, the measurement the FSM holds on
        rpy = np.full(3, np.nan)
    else:
        rpy = np.array(rpy_from_quaternion(*quat.tolist()))       # euler_from_quaternion's scalar path
    return OdometryArrays(t, np.array(position, dtype=float), rpy, quat,
                          np.array(linear, dtype=float), np.array(angular, dtype=float),
                          frame_id, child_frame_id)


def joint_state_arrays(t: float, have: list[str], position, velocity, effort,
                       names: Sequence[str] | None = None) -> JointStateArrays:
    """:class:`JointStateArrays` from the fields of a JointState, reordered to ``names``
    if given; ConversionError if a requested name is missing."""
    n = len(have)
    order = list(range(n))
    identity = True
    if names is not None:
        try:
            order = [have.index(n) for n in names]
        except ValueError:
            raise ConversionError(f"joint state has names {have}, wanted {list(names)}") from None
        identity = order == list(range(n))
    return JointStateArrays(t, tuple(have) if identity else tuple(have[i] for i in order),
                            _pick(position, order, identity, n), _pick(velocity, order, identity, n),
                            _pick(effort, order, identity, n))


def _pick(values: Any, order: list, identity: bool, n: int) -> np.ndarray:
    """``values`` as a new float array in ``order`` (empty stays empty)."""
    if identity and type(values) is tuple and len(values) == n:
        return np.array(values, dtype=float)       # the decoders' tuples: one new array, as arr[order]
    arr = np.asarray(values, dtype=float)
    if not arr.size:
        return arr
    return arr.copy() if identity and arr.size == n else arr[order]     # copy: same as arr[order]


# --- diagnostics -------------------------------------------------------------------------------

#: ``diagnostic_msgs/DiagnosticStatus`` levels by name (the message's ``byte level``).
DIAGNOSTIC_LEVELS: dict[str, int] = {"OK": 0, "WARN": 1, "ERROR": 2, "STALE": 3}

#: A status to write: (level name, name, message, {key: value}).
StatusOut = tuple[str, str, str, Mapping[str, Any]]
#: A status as read: (name, message, [(key, value), ...]).
StatusIn = tuple[str, str, Sequence[tuple[str, str]]]


# --- /fsm/status (lockstep) -------------------------------------------------------------------

class FsmStatus(NamedTuple):
    t: float          # s, the tick this decision answers
    state: str
    reason: str
    since: float      # s, when the state was entered
    enabled: dict     # controller name -> bool (transport, sway, station_keeping, wire_control)
    job: dict = {}    # the loading job's values (JOB_VALUES), only in a job run: str -> str


#: The loading job's values in ``/fsm/status`` (fsm_node.job; only in a run with a ``job:``):
#: the leg's landing point (m, world), the wire length to haul in to (m, or ''), the hook's
#: load (kg), the twistlock request ('lock' | 'unlock' | ''), the move (0-based), the leg's
#: paced transport (s, or ''), and the yaw the load is to have for the leg: ``slot_yaw``
#: (rad, ``repr`` of the float) in ``slot_frame`` ('world' | 'ship'; both '' without a leg) —
#: the picked container's for the pick leg, the destination slot's for the place leg (the
#: spreader rotator's reference).  The landing's values (docs/landing.md): ``target_frame``
#: ('world' | 'ship' | ''), the frame the leg's target lives in (a ``ship`` target is a point of the
#: ship's body: the controllers follow it from the measured ship pose and its rate, DESIGN §10);
#: ``standoff`` (m, or ''): the winch holds the spreader's bottom this far above the target (the hover);
#: ``winch_speed`` (m/s, or ''): the winch moves its reference at this speed relative to the target
#: towards its length (the final drop, positive: paying out; the lift-off, negative: hauling in)
#: instead of the reference filter.
JOB_VALUES = ("target_x", "target_y", "target_z", "wire_target", "hook_mass", "twistlock", "move", "duration",
              "slot_yaw", "slot_frame", "target_frame", "standoff", "winch_speed")
#: The controllers an FSM status enables or disables, in the order of its values.
FSM_CONTROLLERS = ("transport", "sway", "station_keeping", "wire_control")
#: ``DiagnosticStatus.name`` of the one status of ``/fsm/status``.
FSM_STATUS_NAME = "fsm"


def fsm_status_diagnostics(state: str, reason: str, since: float, enabled: Mapping[str, bool],
                           job: Mapping[str, str] | None = None) -> list[StatusOut]:
    """The one status of ``/fsm/status``: level OK, name ``fsm``, message = state; values
    reason, since (``repr`` of the float, s) and ``'1'``/``'0'`` per :data:`FSM_CONTROLLERS`,
    then (a job run) the :data:`JOB_VALUES`."""
    values = {"reason": str(reason), "since": repr(float(since))}
    values.update({k: "1" if enabled.get(k, False) else "0" for k in FSM_CONTROLLERS})
    if job:
        values.update({k: str(job.get(k, "")) for k in JOB_VALUES})
    return [("OK", FSM_STATUS_NAME, str(state), values)]


def fsm_status_record(t: float, statuses: Sequence[StatusIn]) -> FsmStatus:
    """:class:`FsmStatus` from the statuses of ``/fsm/status`` stamped ``t``;
    ConversionError if it is not an FSM status."""
    if len(statuses) != 1 or statuses[0][0] != FSM_STATUS_NAME:
        raise ConversionError(f"not an FSM status: {len(statuses)} statuses")
    _, message, pairs = statuses[0]
    values = dict(pairs)
    job = {k: values[k] for k in JOB_VALUES if k in values}
    try:
        since = float(values.get("since", "nan"))
    except ValueError:         # a foreign or damaged status: named, as any other malformed message
        raise ConversionError(f"FSM status: 'since' is not a number of seconds: {values['since']!r}") from None
    return FsmStatus(t, message, values.get("reason", ""), since, {k: values.get(k) == "1" for k in FSM_CONTROLLERS},
                     job)


def status_target(status: FsmStatus, fallback):
    """The landing point the controllers aim at: the job's leg target in ``status`` (a job run),
    else ``fallback`` (the latched ``/loading/target``)."""
    job = status.job
    if job and job.get("target_z"):
        return np.array([float(job["target_x"]), float(job["target_y"]), float(job["target_z"])])
    return fallback


def status_payload(status: FsmStatus, spreader_mass: float) -> float:
    """kg locked under the spreader: the job's hook load in ``status`` minus the spreader (0
    outside a job)."""
    v = status.job.get("hook_mass", "") if status.job else ""
    return max(0.0, float(v) - spreader_mass) if v else 0.0


def status_duration(status: FsmStatus) -> float | None:
    """s, the job leg's transport duration (paced to the ballast pump), or None (the planner's).
    Where the plan warps the leg's pace (``ballast_control.schedule_pace``) the crane plays its
    time law over this duration, not a uniform pace: a controller of its own must too, or lead
    the list over its bound."""
    v = status.job.get("duration", "") if status.job else ""
    return float(v) if v else None


def status_move(status: FsmStatus) -> int | None:
    """The job's move (0-based; the number of moves once done) in ``status``, or None (no job)."""
    v = status.job.get("move", "") if status.job else ""
    return int(v) if v else None


def status_slot(status: FsmStatus) -> tuple[float, str] | None:
    """(yaw rad, frame 'world' | 'ship'): the yaw the job's leg aligns the load with, or None
    (no job, or between legs)."""
    job = status.job
    if not job or not job.get("slot_yaw") or not job.get("slot_frame"):
        return None
    return float(job["slot_yaw"]), job["slot_frame"]


def status_target_frame(status: FsmStatus) -> str | None:
    """The frame the job's leg target lives in ('world' | 'ship'), or None (no job, no leg)."""
    v = status.job.get("target_frame", "") if status.job else ""
    return v or None


def status_landing(status: FsmStatus) -> tuple[float | None, float | None]:
    """(standoff m, winch speed m/s) of the job's landing or lift-off, each None where not set."""
    job = status.job or {}
    a, b = job.get("standoff", ""), job.get("winch_speed", "")
    return (float(a) if a else None), (float(b) if b else None)


def status_wire_target(status: FsmStatus) -> float | None:
    """The wire length the job hauls in to (HOIST, HOIST_EMPTY), or None."""
    v = status.job.get("wire_target", "") if status.job else ""
    return float(v) if v else None


# --- /revolt_sim/watchdog (simulator -> FSM) --------------------------------------------------

class WatchdogEntry(NamedTuple):
    name: str         # command input: "crane" | "winch"
    topic: str        # the command topic
    lost: bool        # True: the simulator holds this actuator itself
    missed: int       # consecutive ticks without a command
    since: float      # s, sim time of the last change


def watchdog_diagnostics(entries: Iterable[WatchdogEntry]) -> list[StatusOut]:
    """One status per command input: level ERROR and message ``lost`` while it is lost, else
    OK ``alive``; name ``watchdog/<input>``; values topic, missed, since."""
    return [("ERROR" if e.lost else "OK", f"watchdog/{e.name}", "lost" if e.lost else "alive",
             {"topic": str(e.topic), "missed": str(int(e.missed)), "since": repr(float(e.since))})
            for e in entries]


def watchdog_records(statuses: Sequence[StatusIn]) -> list[WatchdogEntry]:
    """Entries of ``/revolt_sim/watchdog``; ConversionError if a status is not a watchdog one."""
    out = []
    for name, message, pairs in statuses:
        if not name.startswith("watchdog/"):
            raise ConversionError(f"not a watchdog status: {name!r}")
        values = dict(pairs)
        out.append(WatchdogEntry(name.split("/", 1)[1], values.get("topic", ""), message == "lost",
                                 int(values.get("missed", "0")), float(values.get("since", "nan"))))
    return out


# --- containers (DESIGN §10) -----------------------------------------------------------------------
class PoseArrays(NamedTuple):
    """A ``geometry_msgs/PoseArray`` as arrays: ``t`` (s), ``positions`` (n, 3) m,
    ``quaternions`` (n, 4) [x, y, z, w], ``frame_id``."""

    t: float
    positions: np.ndarray
    quaternions: np.ndarray
    frame_id: str
