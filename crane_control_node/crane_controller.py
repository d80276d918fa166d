"""The crane side of one control tick: transport, sway damping, station keeping → joint rates.

Ties together the pure pieces so that the ROS node only maps topics onto :meth:`update`:

* transport (FSM CRANE_TRANSPORT): the quintic joint reference (app. P) from the joint
  state at :meth:`start_transport` to the IK of the tip target (body frame, at the ship
  pose of that moment, or at the predicted static heel of the final pose);
* feedback (SWAY_COMPENSATION / WIRE_CONTROL): :class:`SwayStationKeeping`'s tip velocity,
  mapped to joint rates through R·J(q) by damped least squares;
* optional ship feed-forward: the joints cancel the tip velocity the ship's motion causes
  (``sway_control.ship_feedforward``: ``on`` on every axis, ``horizontal`` on x and y only,
  so that the tip rides the ship vertically: the crane's part of heave compensation off).

Thesis mode (``crane_control.yaml``, ``transport.path: joint``): the joints play the
quintic's rates open loop (ideal velocity sources, body frame), and when the transport ends
the feedback takes over at once (§8.5).

Improved mode (``crane_control_improved.yaml``, ``transport.path: world``): the quintic
defines a tip path in the world frame, :class:`WorldPath` — the ship pose along it blends
from the pose at the start to the predicted equilibrium the IK was solved at, so the path
ends on the world setpoint even though the ship heels as the crane swings out.  The tip
tracks that path with the same station-keeping PI, the ship feed-forward and the path's
velocity as feed-forward; with the FSM's ``sway_in_transport`` the sway term damps the
swing about the lag the planned acceleration gives the load.  When the transport ends the
setpoint is already the world setpoint and nothing switches: the FSM only changes phase.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from revolt_model import ShipCraneModel, tip_in_world

from .config import CraneControlParams
from .sway_control import (SwayStationKeeping, TipCommand, joint_rates_from_tip_velocity, limit_joint_rates,
                           ship_induced_tip_velocity, smoothstep)
from control_common.trajectory import JointTrajectory, TimeLaw, WarpedTrajectory
from control_common.transport import TransportPlanner


#: -, 1/s: over a moving target the tip's setpoint moves by LOAD_ERROR_GAIN times the load's offset
#: from the target plus its integral over LOAD_ERROR_TIME s (project choice: the wind's gusts push the
#: 1.5 t spreader on 14 m of wire, a 1 kN/m pendulum, 0.3-0.4 m at 15-25 s periods, faster than the
#: side-load estimate's 10 s low-pass corrects; with the correction's rate fed forward the loop is the
#: sway-damped pendulum's, 57 deg of lag at its 0.5 rad/s crossover)
LOAD_ERROR_GAIN = 1.5
LOAD_ERROR_TIME = 2.0


@dataclass(frozen=True)
class CraneCommand:
    """One tick's output."""
    joint_rates: np.ndarray          # rad/s, [slew, luff, knuckle] command
    transport_rates: np.ndarray      # rad/s, quintic reference q̇ (0 when not transporting)
    feedback_rates: np.ndarray       # rad/s, from the tip controller (0 when off)
    tip: TipCommand | None           # tip-controller details (None when off)
    transport_done: bool             # the quintic has reached its t_f
    tip_setpoint: np.ndarray         # m, world: the setpoint station keeping tracked this tick


class WorldPath:
    """The transport's tip path in the world frame (improved mode), m, m/s, m/s².

    p(t) = c(η(t)) + R(η(t)) r(q_ref(t)): the crane tip r (body frame) on the quintic
    reference q_ref, carried by a ship pose that blends from the pose at the start of the
    move to the equilibrium pose the IK was solved at, η(t) = η_0 + S(τ)(η_f − η_0) with
    S the quintic smoothstep over the move's duration.  p(0) is the tip where it is, p(t_f)
    the world setpoint; velocity and acceleration by central differences (h = 0.05 s:
    O(h²), < 1 mm/s² on these quintics).
    """

    def __init__(self, model: ShipCraneModel, trajectory: JointTrajectory, t_start: float, eta_start, eta_final,
                 h: float = 0.05):
        self.model, self.trajectory, self.t_start, self.h = model, trajectory, float(t_start), float(h)
        self.eta_start = np.asarray(eta_start, dtype=float).copy()
        self.eta_final = np.asarray(eta_final, dtype=float).copy()

    @property
    def t_end(self) -> float:
        return self.t_start + self.trajectory.duration

    def position(self, t: float) -> np.ndarray:
        tau = max(0.0, float(t) - self.t_start)
        eta = self.eta_start + smoothstep(tau, self.trajectory.duration) * (self.eta_final - self.eta_start)
        q, _, _ = self.trajectory.evaluate(tau)
        return tip_in_world(eta, np.asarray(q, dtype=float), self.model.P)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, ṗ, p̈) at sim time ``t`` (s)."""
        h = self.h
        pm, p0, pp = (self.position(t + k * h) for k in (-1, 0, 1))
        return p0, (pp - pm) / (2.0 * h), (pp - 2.0 * p0 + pm) / (h * h)


class CraneController:
    """Crane-side controller; see the module docstring.

    Parameters
    ----------
    params : CraneControlParams
    planner : control_common.transport.TransportPlanner
        Plans the transport (the FSM checks reach with the same planner); its model gives
        the crane geometry and the tip Jacobian.
    dt : float, s, control period
    mode : "thesis" | "improved", optional (overrides the YAML)
    """

    def __init__(self, params: CraneControlParams, planner: TransportPlanner, dt: float, *, mode: str | None = None):
        self.params = params
        self.planner = planner
        self.model = planner.model
        self.dt = float(dt)
        self.tip_controller = SwayStationKeeping(params, dt, self.model.params.environment.gravity, mode=mode)
        self.mode = self.tip_controller.mode
        self.trajectory: JointTrajectory | None = None
        self.path: WorldPath | None = None      # improved mode (transport.path = world)
        self.t_transport = 0.0
        #: m, world xy: the load's mean hanging offset from the tip (improved mode, after the
        #: path): a low-pass of spreader − tip, None until it runs
        self.load_offset: np.ndarray | None = None
        #: m, world xy: over a moving target, the integral of the load's offset from it (see update)
        self.load_integral: np.ndarray | None = None
        self._correction: np.ndarray | None = None

    def start_transport(self, t: float, q_c, tip_target_world, eta, wire_length: float,
                        payload_mass: float = 0.0, duration: float | None = None,
                        time_law: TimeLaw | None = None) -> JointTrajectory:
        """Plan the point-to-point move at sim time ``t`` (s) from joints ``q_c`` (rad) to the
        world tip target (m), ship at pose ``eta``, ``wire_length`` m of wire out (for the
        heel prediction); paced uniformly to ``duration`` s, or played on ``time_law`` (the
        unpaced move on a non-uniform pace, :class:`~control_common.trajectory.WarpedTrajectory`).
        Raises ``UnreachableTarget``."""
        self.trajectory = self.path = None      # an unreachable new target leaves no old plan behind
        if time_law is not None:
            trajectory, eta_f = self.planner.plan(q_c, tip_target_world, eta, wire_length, payload_mass)
            self.trajectory = WarpedTrajectory(trajectory, time_law)
        else:
            self.trajectory, eta_f = self.planner.plan(q_c, tip_target_world, eta, wire_length, payload_mass,
                                                       duration)
        self.t_transport = float(t)
        if self.params.transport.path == "world":
            self.path = WorldPath(self.model, self.trajectory, t, eta, eta_f)
        return self.trajectory

    def update(self, t: float, *, q_c, R, tip, spreader, tip_setpoint, transport: bool, sway: bool,
               station_keeping: bool, ship_twist=None, sway_damping: bool = True,
               setpoint_velocity=None, load_reference=None, load_error=None, carry_velocity=None) -> CraneCommand:
        """Joint-rate command for sim time ``t`` (s) from the FSM's enable flags and the
        measurements: joints q_c (rad), R = R_world_body, and in the world frame the tip,
        the spreader CoG and the tip setpoint (m).  ``ship_twist`` ν (body frame, m/s and
        rad/s) is used by the ship feed-forward when ``sway_control.ship_feedforward`` is
        ``on`` or ``horizontal``.  ``sway_damping`` false (``--no-sway-comp``) keeps the sway
        term at zero while the FSM's ``sway`` flag still runs the rest of that phase's
        feedback (station keeping, the ship feed-forward): the switch removes the damping only.
        ``setpoint_velocity`` (m/s, world): the setpoint's own motion off the transport path (a
        job's target on deck moves with the ship), fed forward; None = a still setpoint.
        ``carry_velocity`` (m/s, world): a velocity the tip keeps on top of all that, the path's
        included (the deck point's, fading out as a leg leaves a deck target, :meth:`.tick.CraneTick._carried_velocity`);
        None = 0.
        ``load_reference`` (m, world, horizontal): the offset spreader − tip the load must hang at
        to follow a moving target (the pendulum's lag, :meth:`.tick.CraneTick._deck_motion`); the sway
        term damps the swing about it and the tip's setpoint moves by minus it (after the transport
        path; with the steady side-load offset below added).  None = 0.
        ``load_error`` (m, world): the load's measured offset from a moving target (spreader − target);
        given, the tip's setpoint moves by the integral of it (time constant
        :data:`LOAD_ERROR_TIME`, plus :data:`LOAD_ERROR_GAIN` times it; started from the steady side-load
        estimate) instead of
        by that estimate: over a target that drifts with a moored hull the load's own offset from it,
        not its lean from the tip, is what must vanish (the lean's estimate then only sets the sway
        term's reference).

        Path ``joint`` (thesis): q̇_ref while transporting, then (RJ)⁺(u_sway + u_sk − v_ship).
        Path ``world`` (improved): while the move runs (and after it, should the transport
        end early on the FSM's error margin) the setpoint is the :class:`WorldPath` p(t) and
        q̇ = (RJ)⁺(ṗ + u_sk + u_sway − v_ship), the sway term acting on the swing about the
        planned lag d_ref = −(ℓ/g) p̈ (horizontal); after t_f the setpoint is ``tip_setpoint``.
        """
        zero = np.zeros(3)
        q_c = np.asarray(q_c, dtype=float)
        R = np.asarray(R, dtype=float)
        tip = np.asarray(tip, dtype=float)
        done = self.trajectory is not None and t - self.t_transport >= self.trajectory.duration
        if not (transport or sway or station_keeping):
            self.path = None     # HOLD / STANDBY: a RESUME re-plans; never pick up a stale path
        on_path = self.path is not None and (transport or (bool(sway or station_keeping) and t < self.path.t_end))
        sk_on = bool(station_keeping and not transport) or on_path
        feedback_on = bool(sway or sk_on) and (not transport or on_path)

        qd_tr = zero
        if transport and self.trajectory is not None:
            _, qd_tr, _ = self.trajectory.evaluate(max(0.0, t - self.t_transport))
        p_sp, v_ff, d_ref = np.asarray(tip_setpoint, dtype=float), zero, None
        if setpoint_velocity is not None:
            v_ff = np.asarray(setpoint_velocity, dtype=float)
        if on_path:
            p_sp, v_ff, a_path = self.path.sample(t)
            ell = max(float(np.linalg.norm(np.asarray(spreader, dtype=float) - tip)),
                      self.params.sway_control.min_pendulum_length)
            d_ref = -(ell / self.tip_controller.gravity) * a_path
        if carry_velocity is not None:
            v_ff = v_ff + np.asarray(carry_velocity, dtype=float)
        tau = self.params.sway_control.offset_time_constant
        if self.mode == "improved" and tau > 0.0 and feedback_on and not on_path:
            # a steady side load (wind on the load) holds the spreader off the tip: estimate that
            # hanging offset (a low-pass far below the pendulum frequency), let the sway term damp
            # only the swing about it, and move the tip upwind by it so the load is over the target
            d = np.asarray(spreader, dtype=float) - tip
            ell = max(float(np.linalg.norm(d)), self.params.sway_control.min_pendulum_length)
            if load_reference is not None:         # the lean that follows a moving target is no side load
                d = d - np.asarray(load_reference, dtype=float)
            raw = d[0:2] / ell                     # the wire's horizontal slope (a side load holds it)
            if self.load_offset is None:       # from a load hanging straight (a swing averages out)
                self.load_offset = np.zeros(2)
            self.load_offset += (self.dt / tau) * (raw - self.load_offset)
            offset = ell * self.load_offset        # at the present wire length (the lowering)
            d_ref = np.array([offset[0], offset[1], 0.0])
            if load_reference is not None:
                d_ref = d_ref + np.array([load_reference[0], load_reference[1], 0.0])
            if load_error is not None:
                e_load = np.asarray(load_error, dtype=float)[0:2]
                if self.load_integral is None:          # bumpless: from the lean's estimate
                    self.load_integral = offset - LOAD_ERROR_GAIN * e_load
                    self._correction = None
                self.load_integral += (self.dt / LOAD_ERROR_TIME) * e_load
                correction = LOAD_ERROR_GAIN * e_load + self.load_integral
                shift = d_ref.copy()
                shift[0:2] += correction - offset
                p_sp = p_sp - shift
                if self._correction is not None:        # the correction's rate fed forward: the tip moves now
                    v_ff = v_ff.copy()
                    v_ff[0:2] -= (correction - self._correction) / self.dt
                self._correction = correction
            else:
                self.load_integral = None
                p_sp = p_sp - d_ref
        elif not feedback_on or on_path:
            self.load_offset = None
            self.load_integral = None
        if load_reference is not None and not on_path and feedback_on and d_ref is None:
            d_ref = np.array([load_reference[0], load_reference[1], 0.0])
            p_sp = p_sp - d_ref
        v_ship = None
        ship_ff = self.params.sway_control.ship_feedforward
        if feedback_on and ship_ff != "off":
            if ship_twist is None:
                raise ValueError(f"ship_feedforward is {ship_ff}: CraneController.update needs ship_twist ν")
            v_ship = ship_induced_tip_velocity(ship_twist, R, self.model.crane_tip(q_c))
            if ship_ff == "horizontal":      # the tip rides the ship's vertical motion
                v_ship = np.array([v_ship[0], v_ship[1], 0.0])
        # the sway term runs only where its output is used (not during a joint-path transport),
        # so its engage ramp and the thesis PIDs start when it really acts
        tip_cmd = self.tip_controller.update(p_sp, tip, spreader,
                                             sway=bool(sway and sway_damping) and (not transport or on_path),
                                             station_keeping=sk_on, sway_reference=d_ref)
        qd_fb = zero
        if feedback_on:
            qd_fb = joint_rates_from_tip_velocity(tip_cmd.v_cmd + v_ff, self.model.tip_jacobian(q_c), R,
                                                  self.params.joint_rates, v_ship)
        qd = qd_fb if on_path or (feedback_on and not transport) else qd_tr
        qd = limit_joint_rates(qd, self.params.joint_rates.rate_limit)
        return CraneCommand(joint_rates=qd, transport_rates=np.array(qd_tr, dtype=float), feedback_rates=qd_fb,
                            tip=tip_cmd if feedback_on else None, transport_done=bool(done), tip_setpoint=p_sp)
