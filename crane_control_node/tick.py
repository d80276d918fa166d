"""One control tick of the crane side, from measurements and the FSM decision (pure).

``crane_control_node`` maps its topics onto :meth:`CraneTick.tick` through :data:`INPUTS`
and :func:`tick_inputs`, and publishes what :class:`CraneOutputs` says; the headless closed
loop (:mod:`loading_runs.closed_loop`) uses the same three, so both engines run
the same code on the same bytes.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from msgs_py import topics as T
from msgs_py.records import (status_duration, status_move, status_payload, status_slot, status_target,
                              status_target_frame)
from msgs_py.codecs import (decode_crane_joints, decode_fsm_status, decode_odometry, encode_joint_rate_cmd,
                            encode_joint_reference, encode_p2p_goal, encode_point_stamped, encode_vector3_stamped)
from revolt_model import ModelParams, tip_in_world
from revolt_model.rotations import cross, rot_zyx

from .config import CraneControlParams
from .crane_controller import CraneCommand, CraneController
from .sway_control import ship_induced_tip_velocity, smoothstep
from .spreader_yaw_control import SpreaderYawController, YawCommand, load_inertia, slot_world_yaw
from control_common.inverse_kinematics import UnreachableTarget, tip_setpoint_above
from control_common.ship_motion_prediction import ShipMotionPredictor
from control_common.transport import TransportPlanner


#: rad, the largest joint offset from a job leg's planned start at which its transport still
#: plays the leg's time law (project choice: the landing phases before a leg hold the tip over
#: its target, the joints off the pose planned at the levelled ship: 0.011-0.054 rad in the legs
#: of job_unload_3 and job_load_3; their slews are 1.0-2.2 rad, so a crane stopped by a HOLD
#: past the first tenth of one is beyond it)
LAW_START_TOLERANCE = 0.15

#: s, the deck target's acceleration for the pendulum reference is taken from the ship-motion
#: forecast this far ahead (a central difference over ±DECK_ACCELERATION_STEP): the measured twist's
#: finite difference is no estimate of it (the moored hull's fender contacts put 2 m/s² of tick-to-tick
#: sway acceleration into the deck's motion, which no hanging load can follow), the predictor's AR model
#: on 0.5 s samples is smooth, and the lead makes up the loop's lag (project choice: 0.25 s, ~13 deg of
#: the 7 s peak period)
DECK_ACCELERATION_LEAD = 0.25
DECK_ACCELERATION_STEP = 0.25
#: ticks between two of those forecasts (a forecast costs ~13 predictor updates; 0.2 s is 10 deg of the 7 s peak period); the acceleration is
#: the straight line between the one at the forecast's tick and the one DECK_ACCELERATION_EVERY ticks on
DECK_ACCELERATION_EVERY = 10
#: The job's hoists off a target (fsm_node.job): the load rises off the deck point, so its offset
#: from it is no longer corrected onto it.  Fed back through the shortening pendulum, that
#: correction drove a slew limit cycle (±0.3 rad/s, 3.7 s) while a box was hoisted 14 -> 5 m off
#: the rolling deck, and the swing's pull a growing bounce (1.49-1.75 x the hook load)
HOISTING = T.JOB_HOIST_STATES


@dataclass(frozen=True)
class CraneTickOutput:
    joint_rates: np.ndarray          # rad/s command
    tip: np.ndarray                  # measured tip, world (m), from the joints and the ship pose
    tip_setpoint: np.ndarray | None  # desired tip, world (m)
    command: CraneCommand | None     # controller details (None when idle)
    q_ref: np.ndarray | None         # point-to-point reference of this tick (rad, rad/s, rad/s²)
    qd_ref: np.ndarray | None
    qdd_ref: np.ndarray | None
    rotator_torque: float | None = None   # N m, the spreader rotator's command (None: a run without it)
    yaw: YawCommand | None = None         # the yaw controller's details (None: no rotator or no target)


class CraneTick:
    def __init__(self, model_params: ModelParams, dt: float, params: CraneControlParams, planner: TransportPlanner, *,
                 sway_compensation: bool = True, station_keeping: bool = True, wire_length: float | None = None,
                 rotator=None, time_laws=None, leg_starts=None):
        """``params``: the crane controller's parameters (the run's profile,
        :mod:`loading_runs.profile`); ``planner``: the transport planner (the FSM
        checks reach with the same one).  ``sway_compensation`` false removes the sway term
        in every state (during the transport and the lowering too, where the improved FSM
        runs it; the thesis' runs without sway compensation, §8.3); the other loops the FSM
        enables keep running.  ``station_keeping`` false switches crane-tip station keeping
        off in every state (the crane standing still while the wire is controlled, §8.4).
        Whether the crane takes part in heave compensation is in ``params``
        (``sway_control.ship_feedforward``, set by the run profile).

        ``rotator`` (a run with the spreader rotator): ``(slot_yaw rad, frame)`` of the
        load's slot (``world`` or ``ship``); the tick then also commands the rotator's torque
        (:mod:`.spreader_yaw_control`) in every FSM state but ABORTED, from the spreader's
        measured yaw, for a load of :attr:`yaw_payload_mass` kg on the twistlocks (0: the empty
        spreader; whoever locks a container sets it).  In a job run the job's ``/fsm/status``
        takes over both, leg by leg: its slot yaw (``slot``, :func:`msgs_py.records.status_slot`)
        and its locked box (``payload_mass``); ``rotator`` is then the slot only between legs.

        ``time_laws`` (a job paced to the ballast pump): each leg's
        :class:`~control_common.trajectory.TimeLaw` (pick and place of each move in order; None:
        the uniform pace of ``/fsm/status``' duration), played by the leg's first transport if the
        crane starts it within :data:`LAW_START_TOLERANCE` of the leg's planned start joints
        (``leg_starts``, rad, in the same order); a transport started again (RESUME after a HOLD,
        also by a respawned node) goes from where the crane stopped at the uniform pace."""
        self.params = params
        self.model = planner.model
        self.controller = CraneController(params, planner, dt)
        self.sway_compensation = bool(sway_compensation)
        self.station_keeping = bool(station_keeping)
        self.wire_length = float(wire_length if wire_length is not None else model_params.wire.initial_length)
        self.spreader_mass = model_params.spreader.mass     # kg: the hook's own load (a job's status adds a box)
        self._transport_since = math.nan
        self.time_laws = None if time_laws is None else list(time_laws)
        self.leg_starts = None if leg_starts is None else [np.asarray(q, float) for q in leg_starts]
        self._laws_played: set[int] = set()      # the legs whose time law a transport has begun
        self.plan_error = ""       # why the last transport could not be planned ("" = planned)
        self.dt = float(dt)
        self._last_target = None   # the last tick's target (a job's moves with the ship)
        #: m: a target that moved more than this in one tick is a new one (a job's next leg), not a moving one
        self.target_jump = 0.5
        self.model_params = model_params
        self.rotator = None if rotator is None else (float(rotator[0]), str(rotator[1]))
        self.yaw_controller = None if rotator is None else SpreaderYawController.for_model(model_params)
        self.yaw_payload_mass = 0.0   # kg, the container on the twistlocks (its box's inertia joins the spreader's)
        self._deck = None          # (v m/s, a m/s², shift m, target m, weight) of the last tick's deck target (_deck_motion)
        #: the ship's motion forecast from /revolt/odom (control_common.ship_motion_prediction), fed every tick
        self.predictor = ShipMotionPredictor(self.dt)
        self._acc = None           # (a now m/s², a DECK_ACCELERATION_EVERY ticks on, ticks since) of the deck target
        self._handover = None      # (t s, v m/s world): the deck point's velocity the tip rode with when it left it
        self._idle = True          # the last tick's crane ran no loop (STANDBY, HOLD): its tip rode with the ship

    @property
    def transport_duration(self) -> float:
        return self.controller.planner.duration

    def tick(self, t: float, *, state: str, since: float, enabled: dict, eta, nu, q, spreader,
             target, payload_mass: float = 0.0, duration: float | None = None, spreader_yaw: float = 0.0,
             spreader_yaw_rate: float = 0.0, slot=None, move: int | None = None,
             target_frame: str | None = None, spreader_velocity=None) -> CraneTickOutput:
        """``spreader_yaw`` (rad, world) and ``spreader_yaw_rate`` (rad/s): measured, read only
        in a run with the rotator; ``spreader_velocity`` (m/s, world, ``/spreader/odom``'s twist;
        None: not measured): read over a deck target (:meth:`_deck_motion`); ``payload_mass`` (kg) and ``duration`` (s): a job's locked box and
        its leg's paced transport, from ``/fsm/status``; ``slot`` ((yaw rad, frame) or None): a job
        leg's slot yaw, from ``/fsm/status``, instead of the scenario's ``rotator``; ``move``: the
        job's move, from ``/fsm/status`` (picks its leg's time law); ``target_frame`` ('world' |
        'ship' | None): the frame the job's target lives in, from ``/fsm/status`` — over a ``ship``
        target the tip and the sway loop make the load follow that point of the deck
        (:meth:`_deck_motion`), over any other they hold it still in the world."""
        # the forecast is for a job's deck targets: fed in a job run only (its status names a target frame)
        if target_frame is not None and np.all(np.isfinite(eta)) and (
                self.predictor.time is None or t > self.predictor.time):
            self.predictor.update(t, eta)
        out = self._crane(t, state=state, since=since, enabled=enabled, eta=eta, nu=nu, q=q, spreader=spreader,
                          target=target, payload_mass=payload_mass, duration=duration, move=move,
                          target_frame=target_frame, spreader_velocity=spreader_velocity)
        if self.rotator is None:
            return out
        return self._with_rotator(out, state, eta, nu, target, spreader_yaw, spreader_yaw_rate,
                                  slot if slot is not None else self.rotator, payload_mass or self.yaw_payload_mass)

    def _leg_law(self, move: int | None, payload_mass: float, q):
        """The time law of the job leg whose transport begins at joints ``q`` (rad; the place leg
        carries a box), once: None for a leg without one, outside a job, or a leg's transport
        started again (here, or away from the leg's planned start: after a HOLD mid-transport)."""
        if self.time_laws is None or move is None:
            return None
        leg = 2 * move + (1 if payload_mass > 0.0 else 0)
        if leg >= len(self.time_laws) or leg in self._laws_played:
            return None
        if self.leg_starts is not None and (
                leg >= len(self.leg_starts)
                or float(np.max(np.abs(np.asarray(q, float) - self.leg_starts[leg]))) > LAW_START_TOLERANCE):
            return None
        self._laws_played.add(leg)
        return self.time_laws[leg]

    def _with_rotator(self, out: CraneTickOutput, state: str, eta, nu, target, yaw: float,
                      rate: float, slot, payload_mass: float) -> CraneTickOutput:
        """The tick's output with the rotator's torque toward ``slot`` (yaw rad, frame) for a load
        of ``payload_mass`` kg on the twistlocks: 0 without a target or in ABORTED."""
        if target is None or state == "ABORTED":
            return dataclasses.replace(out, rotator_torque=0.0)
        ref, rate_ref = slot_world_yaw(slot[0], slot[1], eta, nu)
        cmd = self.yaw_controller.update(ref, rate_ref, yaw, rate, load_inertia(self.model_params, payload_mass))
        return dataclasses.replace(out, rotator_torque=cmd.torque, yaw=cmd)

    def _target_rate(self, target) -> np.ndarray | None:
        """m/s, world: the target's motion since the last tick (a job's box or slot on deck rides
        the ship), None for a still or new one (the latched /loading/target never moves)."""
        last, self._last_target = self._last_target, np.asarray(target, float).copy()
        if last is None:
            return None
        step = self._last_target - last
        if not step.any() or float(np.linalg.norm(step)) > self.target_jump:
            return None
        return step / self.dt

    def _deck_motion(self, target, eta, nu, tip, spreader, hanging: bool, spreader_velocity=None):
        """The deck target's motion from the measured ship pose η and twist ν (``/revolt/odom``;
        DESIGN §9: measured signals only): (setpoint velocity m/s, pendulum reference m), world.

        The target point r = Rᵀ(p − η₁) of the body moves at v = R(ν₁ + ν₂ × r) (the same rigid-body
        kinematics as :func:`.sway_control.ship_induced_tip_velocity`); its acceleration a comes
        from the crane's own ship-motion forecast of the point (:data:`DECK_ACCELERATION_LEAD`;
        none before the predictor's warm-up).  While the load hangs free under the sway loop
        (``hanging``), it follows the point only if the wire leans by the pendulum's own lag: a
        load of pendulum length ℓ accelerating at a hangs d = −(ℓ/g) a off the tip (horizontal; the
        small-angle pendulum p̈ = −(g/ℓ)(p − p_tip) solved for the tip: p_tip = p + (ℓ/g) p̈, exact for
        any motion, the flat-output form of the pendulum).  That d is the sway loop's reference (it
        damps the swing about it) and the tip's setpoint moves by −d; the setpoint velocity is
        v plus the rate of that shift.  Landed or locked (not ``hanging``) the tip just follows v.

        The forecast acceleration is a quarter second late at the sea's peak, and a 14 m pendulum
        swings near that period: so the lean also damps the load's measured velocity relative to
        the point, d += (ℓ/g) k_v (v_load − v) (``sway_control.deck_velocity_gain``), the
        flat-output lean of a load asked to close that velocity at k_v.  The tip's setpoint
        velocity does not carry this term's rate (measured velocities step at the moored hull's
        fender knocks: their rate fed forward drove the load a metre off)."""
        eta = np.asarray(eta, float)
        nu = np.asarray(nu, float)
        p = np.asarray(target, float)
        R = rot_zyx(eta[3], eta[4], eta[5])
        r = R.T @ (p - eta[0:3])
        v = R @ (nu[0:3] + cross(nu[3:6], r))
        last = self._deck
        if last is not None and float(np.linalg.norm(p - last[3])) > self.target_jump:
            last = None                                   # a new leg's target: no rate across the jump
        a = np.zeros(3)
        if self.predictor.ready:
            j = self._acc[2] + 1 if self._acc is not None and last is not None else DECK_ACCELERATION_EVERY
            if j >= DECK_ACCELERATION_EVERY:       # a forecast every few ticks, a line between them
                h, s, T = DECK_ACCELERATION_LEAD, DECK_ACCELERATION_STEP, DECK_ACCELERATION_EVERY * self.dt
                f = self.predictor.deck_point_forecast(r, (h - s, h, h + s, h - s + T, h + T, h + s + T)).position
                self._acc = ((f[2] - 2.0 * f[1] + f[0]) / (s * s), (f[5] - 2.0 * f[4] + f[3]) / (s * s), 0)
                j = 0
            a0, a1, _ = self._acc
            self._acc = (a0, a1, j)
            a = a0 + (a1 - a0) * (j / DECK_ACCELERATION_EVERY)
        if last is None:
            weight = 0.0
        else:
            # the pendulum reference fades in and out over the sway loop's engage time (a landing, a
            # lift-off, the predictor's warm-up: no step in the tip's setpoint)
            step = self.dt / max(self.params.sway_control.engage_time, self.dt)
            on = hanging and self.predictor.ready
            weight = min(1.0, last[4] + step) if on else max(0.0, last[4] - step)
        d = np.zeros(3)
        if weight > 0.0:
            ell = max(float(np.linalg.norm(np.asarray(spreader, float) - np.asarray(tip, float))),
                      self.params.sway_control.min_pendulum_length)
            d[0:2] = -smoothstep(weight, 1.0) * (ell / self.model_params.environment.gravity) * a[0:2]
        shift_rate = np.zeros(3) if last is None else (last[2] - d) / self.dt
        self._deck = (v, a, d, p, weight)
        k_v = self.params.sway_control.deck_velocity_gain
        if weight > 0.0 and k_v > 0.0 and spreader_velocity is not None:
            v_rel = np.asarray(spreader_velocity, float) - v
            if math.isfinite(v_rel[0]) and math.isfinite(v_rel[1]):
                lean = smoothstep(weight, 1.0) * (ell / self.model_params.environment.gravity) * k_v
                return v + shift_rate, d + np.array([lean * v_rel[0], lean * v_rel[1], 0.0])
        return v + shift_rate, d

    def _start_from_the_ship(self, t: float, enabled: dict, nu, q, R, target_frame) -> None:
        """A job's crane starting its loops (STANDBY or HOLD left): until now its joints stood
        still and the tip rode with the ship, at 15 m above the deck by up to ~0.6 m/s in a sea.
        The ship feed-forward would hold the tip still in the world from this tick on: that step
        jerked the hanging empty spreader's wire to 1.8 × its weight.  The tip keeps the velocity
        it had to fade out (:meth:`_carried_velocity`).  A job run only (its status names a target
        frame): the thesis' case studies keep their plant and their bags."""
        active = bool(enabled.get("transport") or enabled.get("sway") or enabled.get("station_keeping"))
        start, self._idle = active and self._idle, not active
        ff = self.params.sway_control.ship_feedforward
        if not start or target_frame is None or ff == "off" or not np.all(np.isfinite(nu)):
            return
        v = ship_induced_tip_velocity(nu, R, self.model.crane_tip(q))
        if ff == "horizontal":           # the tip rides the ship's vertical motion anyway
            v = np.array([v[0], v[1], 0.0])
        self._handover = (t, v)

    def _hand_over(self, t: float) -> None:
        """The tip leaves the deck point it rode with (a target off the deck, or none): keep the
        point's last velocity to fade out (:meth:`_carried_velocity`), if it was a number."""
        if self._deck is not None and np.all(np.isfinite(self._deck[0])):
            self._handover = (t, self._deck[0])
        self._deck = None

    def _carried_velocity(self, t: float):
        """m/s, world: the deck point's velocity the tip still carries ``t`` s into the leg after
        a deck target (None: none).  Over a deck target the tip rides with the point; the next
        leg's transport starts from rest in the world, and that step in the tip's velocity (the
        deck heaves at up to ~0.5 m/s here) jerked the empty spreader's slack-taut wire to 1.8 ×
        its weight.  The velocity fades out over ``sway_control.engage_time`` (a quintic: no step
        in the tip's rate or acceleration)."""
        if self._handover is None:
            return None
        t0, v0 = self._handover
        fade = 1.0 - smoothstep(max(0.0, t - t0), self.params.sway_control.engage_time)
        if fade <= 0.0:
            self._handover = None
            return None
        return fade * v0

    def _crane(self, t: float, *, state: str, since: float, enabled: dict, eta, nu, q, spreader,
               target, payload_mass: float = 0.0, duration: float | None = None,
               move: int | None = None, target_frame: str | None = None, spreader_velocity=None) -> CraneTickOutput:
        eta = np.asarray(eta, float)
        q = np.asarray(q, float)
        R = rot_zyx(eta[3], eta[4], eta[5])
        tip = tip_in_world(eta, q, self.model.P)
        if target is None:
            self._hand_over(t)
            self._acc = None
            return CraneTickOutput(np.zeros(3), tip, None, None, None, None, None)
        tip_sp = tip_setpoint_above(target, self.params.setpoint.tip_clearance)
        setpoint_velocity = self._target_rate(target)
        load_reference = load_error = None
        if target_frame == "ship":
            if state not in HOISTING:
                load_error = np.asarray(spreader, float) - np.asarray(target, float)
            setpoint_velocity, load_reference = self._deck_motion(target, eta, nu, tip, spreader,
                                                                  hanging=bool(enabled.get("sway")),
                                                                  spreader_velocity=spreader_velocity)
        else:
            self._hand_over(t)
        self._start_from_the_ship(t, enabled, nu, q, R, target_frame)
        carry = self._carried_velocity(t)
        if enabled.get("transport") and since != self._transport_since:
            self._transport_since = since
            try:       # the FSM checks reach before it starts; this keeps the joints still if it could not
                self.controller.start_transport(since, q, tip_sp, eta, self.wire_length, payload_mass, duration,
                                                time_law=self._leg_law(move, payload_mass, q))
                self.plan_error = ""
            except UnreachableTarget as exc:
                self.controller.trajectory = None
                self.plan_error = str(exc)
        cmd = self.controller.update(t, q_c=q, R=R, tip=tip, spreader=np.asarray(spreader, float), tip_setpoint=tip_sp,
                                     transport=bool(enabled.get("transport")),
                                     sway=bool(enabled.get("sway")), sway_damping=self.sway_compensation,
                                     station_keeping=bool(enabled.get("station_keeping")) and self.station_keeping,
                                     ship_twist=np.asarray(nu, float), setpoint_velocity=setpoint_velocity,
                                     load_reference=load_reference, load_error=load_error,
                                     carry_velocity=carry)
        q_ref = qd_ref = qdd_ref = None
        if self.controller.trajectory is not None:
            q_ref, qd_ref, qdd_ref = self.controller.trajectory.evaluate(max(0.0, t - self.controller.t_transport))
        return CraneTickOutput(cmd.joint_rates, tip, cmd.tip_setpoint, cmd, q_ref, qd_ref, qdd_ref)


# -- what the crane side reads and publishes (one description: node and headless loop) ----------

#: The tick's inputs, name -> (topic, decoder of its CDR bytes): ``crane_control_node``
#: subscribes to these, and the headless closed loop decodes the simulator's and the FSM's
#: bytes with the same decoders, so both feed :meth:`CraneTick.tick_inputs` the same values.
INPUTS = {
    "ship": (T.SHIP_ODOM, decode_odometry),
    "joints": (T.CRANE_JOINT_STATES, decode_crane_joints),
    "spreader": (T.SPREADER_ODOM, decode_odometry),
    "fsm": (T.FSM_STATUS, decode_fsm_status),
}


def tick_inputs(logic: CraneTick, t: float, inputs: dict, target) -> CraneTickOutput:
    """:meth:`CraneTick.tick` from the decoded :data:`INPUTS` of tick ``t`` (s)."""
    ship, fsm, spreader = inputs["ship"], inputs["fsm"], inputs["spreader"]
    eta = np.concatenate([ship.position, ship.rpy])
    nu = np.concatenate([ship.linear, ship.angular])
    return logic.tick(t, state=fsm.state, since=fsm.since, enabled=fsm.enabled, eta=eta, nu=nu,
                      q=inputs["joints"].position, spreader=spreader.position, target=status_target(fsm, target),
                      payload_mass=status_payload(fsm, logic.spreader_mass), duration=status_duration(fsm),
                      spreader_yaw=float(spreader.rpy[2]), spreader_yaw_rate=float(spreader.angular[2]),
                      slot=status_slot(fsm), move=status_move(fsm), target_frame=status_target_frame(fsm),
                      spreader_velocity=spreader.linear)


class CraneOutputs:
    """What ``crane_control_node`` publishes for each tick's output, as (topic, CDR bytes):
    ``/crane/joint_rate_cmd`` always (with the rotator's torque as a fourth name in a run with
    the rotator); the setpoints and errors (``/crane_control/*``) when
    the tick has them and ``wanted(topic)`` (the node: someone subscribes); the
    point-to-point goal once per planned move."""

    COMMAND = T.JOINT_RATE_CMD
    DEBUG = (T.TIP_SETPOINT, T.TIP_ERROR, T.STATION_KEEPING_CMD, T.SWAY_ERROR, T.SWAY_CMD, T.JOINT_REFERENCE,
             T.P2P_GOAL)

    def __init__(self):
        self._trajectory = None

    def messages(self, t: float, out: CraneTickOutput, trajectory, wanted=lambda spec: True) -> list:
        msgs = [(T.JOINT_RATE_CMD, encode_joint_rate_cmd(t, out.joint_rates, out.rotator_torque))]
        if out.tip_setpoint is not None and wanted(T.TIP_SETPOINT):
            msgs.append((T.TIP_SETPOINT, encode_point_stamped(t, out.tip_setpoint)))
        cmd = out.command.tip if out.command is not None else None
        if cmd is not None:
            for spec, value in ((T.TIP_ERROR, cmd.e_station_keeping), (T.STATION_KEEPING_CMD, cmd.u_station_keeping),
                                (T.SWAY_ERROR, cmd.e_sway), (T.SWAY_CMD, cmd.u_sway)):
                if wanted(spec):
                    msgs.append((spec, encode_vector3_stamped(t, value)))
        if out.q_ref is not None and wanted(T.JOINT_REFERENCE):
            msgs.append((T.JOINT_REFERENCE, encode_joint_reference(t, out.q_ref, out.qd_ref, out.qdd_ref)))
        if trajectory is not None and trajectory is not self._trajectory:
            self._trajectory = trajectory
            c = trajectory.constraints
            msgs.append((T.P2P_GOAL, encode_p2p_goal(t, c.q_i, c.qd_i, c.qdd_i, c.q_f, c.qd_f, c.qdd_f,
                                                     trajectory.duration)))
        return msgs
