"""Record a headless closed-loop run (:mod:`revolt_sim_node.runs.closed_loop`) as the node graph's bag.

``loading_run`` records what the four nodes publish; the headless loop runs the same tick
code without ROS.  :class:`ClosedLoopBag` builds, tick by tick, the messages those nodes
would publish (same topics, types, QoS, stamps and publishing conditions, via
:mod:`msgs_py.ros.messages`) and feeds them serialized to the recorder's own
:class:`bags.recording.RecordingSession`, so a headless bag reads exactly like a recorded
one and every metric is computed from a bag either way (issue 5).  It mirrors
``revolt_sim_node/node.py``, ``crane_control_node/node.py``, ``winch_node/node.py`` and
``fsm_node/node.py``; ``tests/test_reproduction.py`` checks that a ``loading_run`` bag and a
headless bag of the same scenario give the same metrics.
"""
from __future__ import annotations

from pathlib import Path

from rclpy.serialization import serialize_message

from msgs_py import topics as T
from msgs_py.ros import message_class, messages

from bags.recording import RecordingSession
from bags.writer import BagWriter

from ..visualization import scene

#: Ticks between ``/visualization/markers`` (the simulator node's ``markers_every`` default).
MARKERS_EVERY = 5


class ClosedLoopBag:
    """Bag of a headless run: call :meth:`state`, :meth:`fsm`, :meth:`crane`, :meth:`winch`
    each tick (in that order), then :meth:`close`."""

    def __init__(self, path: str | Path, scenario, *, markers_every: int = MARKERS_EVERY):
        self.path = Path(path)
        self.scenario = scenario
        self.markers_every = int(markers_every)
        # the recorder's session and settings (bags.recorder.Recorder defaults)
        self.session = RecordingSession(BagWriter(self.path), reorder_window_s=0.2, chunk_period_s=1.0)
        for spec in T.TOPICS.values():
            self.session.add_topic(spec.name, spec.type_name, [spec.qos])
        self._fsm_state = None
        self._trajectory = None
        self._started = False

    def _put(self, spec, msg) -> None:
        # raw rclpy bytes, as a raw subscription hands them to the recorder (it normalizes)
        self.session.on_message(spec.name, serialize_message(msg))

    def state(self, sim) -> None:
        """What ``revolt_sim_node`` publishes at the current tick (t_k)."""
        t = sim.time
        if not self._started:   # construction: target (latched); monitor: start gate
            self._put(T.LOADING_TARGET, messages.point_stamped(0.0, self.scenario.target))
            self._put(T.SIM_START, message_class(T.SIM_START)())
            self._started = True
        eta, nu = sim.ship_pose, sim.ship_twist
        self._put(T.CLOCK_TOPIC, messages.clock(t))
        self._put(T.SHIP_ODOM, messages.odometry(t, eta[0:3], eta[3:6], nu[0:3], nu[3:6]))
        self._put(T.CRANE_JOINT_STATES, messages.crane_joint_state(t, sim.joint_angles, sim.joint_rates))
        self._put(T.CRANE_TIP, messages.point_stamped(t, sim.crane_tip))
        self._put(T.SPREADER_ODOM, messages.odometry(t, sim.spreader_position, (0.0, 0.0, 0.0), sim.spreader_velocity,
                                                     (0.0, 0.0, 0.0), child_frame_id=T.SPREADER_FRAME))
        self._put(T.WINCH_STATE, messages.winch_state(t, sim.wire_length, sim.winch_speed, sim.wire_tension))
        if self.markers_every and sim.tick % self.markers_every == 0:
            self._put(T.MARKERS, messages.marker_array(t, scene(sim)))
        w = self.scenario.ship_wrench(t)
        self._put(T.EXCITATION, messages.wrench_stamped(t, w[0:3], w[3:6]))
        self._put(T.SPREADER_FORCE, messages.wrench_stamped(t, self.scenario.spreader_force(t), (0.0, 0.0, 0.0)))

    def fsm(self, t: float, d) -> None:
        """What ``fsm_node`` publishes for decision ``d`` (:class:`fsm_node.tick.FsmDecision`)."""
        self._put(T.FSM_STATUS, messages.fsm_status(t, d.state, d.reason, d.since, d.enabled))
        if d.state != self._fsm_state:
            self._fsm_state = d.state
            self._put(T.FSM_STATE, messages.fsm_state(d.state))
            self._put(T.DIAGNOSTICS, messages.diagnostic_array(t, [("OK", "fsm_node", d.state, {"reason": d.reason})]))

    def crane(self, t: float, out, controller) -> None:
        """What ``crane_control_node`` publishes for ``out`` (:class:`CraneTickOutput`)."""
        self._put(T.JOINT_RATE_CMD, messages.joint_rate_cmd(t, out.joint_rates))
        if out.tip_setpoint is not None:
            self._put(T.TIP_SETPOINT, messages.point_stamped(t, out.tip_setpoint))
        cmd = out.command.tip if out.command is not None else None
        if cmd is not None:
            for spec, value in ((T.TIP_ERROR, cmd.e_station_keeping), (T.STATION_KEEPING_CMD, cmd.u_station_keeping),
                                (T.SWAY_ERROR, cmd.e_sway), (T.SWAY_CMD, cmd.u_sway)):
                self._put(spec, messages.vector3_stamped(t, value))
        if out.q_ref is not None:
            self._put(T.JOINT_REFERENCE, messages.joint_reference(t, out.q_ref, out.qd_ref, out.qdd_ref))
        traj = controller.trajectory
        if traj is not None and traj is not self._trajectory:
            self._trajectory = traj
            c = traj.constraints
            self._put(T.P2P_GOAL, messages.p2p_goal(t, c.q_i, c.qd_i, c.qdd_i, c.q_f, c.qd_f, c.qdd_f, traj.duration))

    def winch(self, t: float, rate: float, cmd, controller) -> None:
        """What ``winch_node`` publishes for payout ``rate`` and ``cmd`` (None while holding)."""
        self._put(T.WINCH_SPEED_CMD, messages.winch_speed_cmd(t, rate))
        if cmd is None:
            return
        self._put(T.WINCH_LENGTH_REF, messages.winch_length_ref(t, cmd.length_reference, controller.filter.v_d))
        self._put(T.WINCH_LENGTH_ERROR, messages.winch_length_error(t, cmd.error, 0.0))
        self._put(T.WINCH_CMD_COMPONENTS, messages.vector3_stamped(t, (0.0, controller.pid.output, 0.0)))

    def finished(self, sim, wall_time: float) -> None:
        """The simulator's end-of-scenario diagnostic (it reached its duration)."""
        self._put(T.DIAGNOSTICS, messages.diagnostic_array(sim.time, [("OK", "revolt_sim_node", "finished", {
            "sim_time": f"{sim.time:.3f}", "wall_time": f"{wall_time:.3f}"})]))

    def close(self) -> Path:
        self.session.close()
        return self.path
