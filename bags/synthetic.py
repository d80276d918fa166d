"""A deterministic fake run: every project topic with plausible signals, no simulator needed.

Used by the tests, the recorder benchmark and ``bag_plot`` demos until the real graph exists.
The signals are smooth closed-form functions of time (a quintic point-to-point motion, a
heaving/rolling ship, a lowering wire); they are *not* physics.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

import numpy as np

from msgs_py import topics as tp
from msgs_py.ros import messages

Q_I = np.array([0.0, 0.663, -0.995])     # Table 7 initial joint configuration (rad)
Q_F = np.array([1.326, 0.702, -1.006])   # Table 7 final joint configuration (rad)
T_F = 10.0                               # Table 7 motion time (s)
TARGET = np.array([8.0, 14.0, 2.591])    # container top centre (m), arbitrary


class Sample(NamedTuple):
    """One message of the fake run: stamp (s), topic spec, message object."""

    t: float
    spec: tp.TopicSpec
    msg: Any


def _quintic(t: float, tf: float) -> tuple[float, float, float]:
    s = min(max(t / tf, 0.0), 1.0)
    pos = 10 * s**3 - 15 * s**4 + 6 * s**5
    vel = (30 * s**2 - 60 * s**3 + 30 * s**4) / tf if 0 < t < tf else 0.0
    acc = (60 * s - 180 * s**2 + 120 * s**3) / tf**2 if 0 < t < tf else 0.0
    return pos, vel, acc


def fsm_state_at(t: float) -> str:
    """FSM state of the fake run at ``t`` (s)."""
    if t < 0.5:
        return "STANDBY"
    if t < 0.6 * T_F:
        return "CRANE_TRANSPORT"
    if t < 0.8 * T_F:
        return "SWAY_COMPENSATION"
    return "WIRE_CONTROL"


def synthetic_run(duration_s: float = 2.0, dt: float = 0.02,
                  markers_every: int = 5, diagnostics_every: int = 50) -> Iterator[Sample]:
    """Yield the messages of a fake run tick by tick (``/clock`` first in every tick)."""
    n = int(round(duration_s / dt))
    state = None
    for k in range(n + 1):
        t = k * dt
        s, sd, sdd = _quintic(t, T_F)
        q = Q_I + (Q_F - Q_I) * s
        qd, qdd = (Q_F - Q_I) * sd, (Q_F - Q_I) * sdd
        heave = 0.3 * np.sin(0.6 * t)
        rpy = np.array([0.02 * np.sin(0.5 * t), 0.01 * np.sin(0.4 * t), 0.1])
        tip = np.array([20 * np.cos(q[0]), 20 * np.sin(q[0]), 18.0 + heave])
        length = 2.5 + 7.5 * _quintic(t, T_F)[0]
        sway = np.array([0.2 * np.sin(1.1 * t), 0.1 * np.sin(0.9 * t), 0.0])
        spreader = tip - np.array([0, 0, length]) + sway
        length_ref = length + 0.01 * np.cos(t)
        yield Sample(t, tp.CLOCK_TOPIC, messages.clock(t))
        yield Sample(t, tp.SHIP_ODOM, messages.odometry(t, [0.1 * t, 0.0, heave], rpy,
                                                        [0.1, 0, 0.18 * np.cos(0.6 * t)], [0, 0, 0]))
        yield Sample(t, tp.CRANE_JOINT_STATES, messages.crane_joint_state(t, q, qd))
        yield Sample(t, tp.CRANE_TIP, messages.point_stamped(t, tip))
        yield Sample(t, tp.SPREADER_ODOM, messages.odometry(t, spreader, [0, 0, 0], [0, 0, 0],
                                                            [0, 0, 0], child_frame_id=tp.SPREADER_FRAME))
        yield Sample(t, tp.WINCH_STATE, messages.winch_state(t, length, 7.5 * sd, 14715.0))
        if k == 0:
            yield Sample(t, tp.LOADING_TARGET, messages.point_stamped(t, TARGET))
            yield Sample(t, tp.P2P_GOAL, messages.p2p_goal(t, Q_I, [0] * 3, [0.1] * 3, Q_F, [0] * 3,
                                                           [-0.1] * 3, T_F))
        if fsm_state_at(t) != state:
            state = fsm_state_at(t)
            yield Sample(t, tp.FSM_STATE, messages.fsm_state(state))
        yield Sample(t, tp.JOINT_RATE_CMD, messages.joint_rate_cmd(t, qd))
        yield Sample(t, tp.WINCH_SPEED_CMD, messages.winch_speed_cmd(t, 7.5 * sd))
        yield Sample(t, tp.TIP_SETPOINT, messages.point_stamped(t, tip + [0.05, -0.05, 0.0]))
        yield Sample(t, tp.TIP_ERROR, messages.vector3_stamped(t, [0.05, -0.05, 0.0]))
        yield Sample(t, tp.STATION_KEEPING_CMD, messages.vector3_stamped(t, [0.025, -0.025, 0.0]))
        yield Sample(t, tp.SWAY_ERROR, messages.vector3_stamped(t, sway))
        yield Sample(t, tp.SWAY_CMD, messages.vector3_stamped(t, 0.5 * sway))
        yield Sample(t, tp.JOINT_REFERENCE, messages.joint_reference(t, q, qd, qdd))
        yield Sample(t, tp.WINCH_LENGTH_REF, messages.winch_length_ref(t, length_ref, 7.5 * sd))
        yield Sample(t, tp.WINCH_LENGTH_ERROR, messages.winch_length_error(t, length_ref - length, 0))
        yield Sample(t, tp.WINCH_CMD_COMPONENTS, messages.vector3_stamped(t, [7.5 * sd, 0.01, heave]))
        yield Sample(t, tp.SPREADER_SETPOINT, messages.point_stamped(t, TARGET))
        yield Sample(t, tp.EXCITATION, messages.wrench_stamped(t, [1e5 * (k == 10), 0, 0], [0, 0, 0]))
        if markers_every and k % markers_every == 0:
            yield Sample(t, tp.MARKERS, _markers(t, tip, spreader))
        if diagnostics_every and k % diagnostics_every == 0:
            yield Sample(t, tp.DIAGNOSTICS, messages.diagnostic_array(t, [("OK", "synthetic", "", {})]))


def _markers(t: float, tip: np.ndarray, spreader: np.ndarray) -> Any:
    from visualization_msgs.msg import Marker, MarkerArray
    from geometry_msgs.msg import Point
    wire = Marker(header=messages.header(t), ns="wire", id=0, type=Marker.LINE_STRIP, action=0)
    wire.points = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in (tip, spreader)]
    wire.scale.x = 0.05
    wire.color.a = 1.0
    box = Marker(header=messages.header(t), ns="spreader", id=1, type=Marker.CUBE, action=0)
    box.pose.position.x, box.pose.position.y, box.pose.position.z = spreader.tolist()
    box.pose.orientation.w = 1.0
    box.scale.x, box.scale.y, box.scale.z = 6.096, 2.438, 0.305
    return MarkerArray(markers=[wire, box])
