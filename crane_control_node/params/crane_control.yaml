# Crane controller: sway compensation, crane-tip station keeping, tip-velocity → joint-rate
# map.  Every value with its unit and source (thesis §6.3, §7.8, app. N).  A YAML file passed
# to load_crane_control_params(path) may override any subset with the same shape.
#
# Units of the tip PIDs: error in m (world frame), output a tip-velocity command in m/s,
# so K is in 1/s (the thesis code writes "{}") and minI/maxI are in m/s.

sway_control:
  mode: {value: thesis, choices: [thesis, improved], unit: "-", source: "thesis = eq. 95-100 with the app. N.1/N.2 PIDs in parallel; improved = project law (sway_control.py): P-only scheduled pendulum damping + one slow station-keeping PI, engaged smoothly (engage_time)"}
  damping_ratio: {value: 0.85, unit: "-", source: "project choice (improved mode): sway gain k = 2*zeta*sqrt(g/l) damps the bare pendulum at zeta; with station keeping (K = 0.3 1/s) the slowest closed-loop mode keeps damping >= 0.43 for l = 5-15 m (sway_control.py). 0.7 settles an impulse to 5 cm in 1.29 periods, 0.85 in 0.66, 1.0 in 0.72 with less damped slow modes"}
  engage_time: {value: 2.0, unit: s, source: "project choice (improved mode): the sway term's gain ramps in (smoothstep) over this after the loop switches on. A load already swinging 1.6 m after a HOLD mid-transport met the full gain with a 3.8 m/s step in tip velocity, which slackened the wire; 2 s is under half a pendulum period (4.5 s at 5 m)"}
  min_pendulum_length: {value: 2.0, unit: m, source: "project choice: bounds the scheduled sway gain at 2*zeta*sqrt(g/2 m) = 3.1 1/s for a short wire"}
  ship_feedforward: {value: "off", choices: ["off", "on", "horizontal"], unit: "-", source: "off = thesis (the PIDs alone fight the ship's roll at the tip); on = project: feed the ship-induced tip velocity R(v_b + w_b x r_tip) forward into the joint rates (sway_control.ship_induced_tip_velocity), which holds the tip still against the ship's heave, roll and pitch (the crane's part of heave compensation: alone it leaves 3.4 mm of a 0.5 m heave at the tip, wire_lowering); horizontal = its x and y only, the tip rides the ship vertically (the run profile sets it for loading_run --no-heave-comp / --heave-comp winch)"}
  offset_time_constant: {value: 0.0, unit: s, source: "0 = off (thesis). Improved mode (project): the time constant of a low-pass of the load's horizontal offset from the tip (spreader - tip, measured) after the transport path; a steady side load (wind on the spreader) holds the load off the tip by that offset, and the controller lets the sway term damp only the swing about it and moves the tip setpoint upwind by it, so the load, not the tip, ends over the target"}
  deck_velocity_gain: {value: 0.5, unit: 1/s, source: "project choice: over a deck target (a job's frame: ship leg) the wire also leans by (l/g) k_v (v_load - v_target), so the hanging load's velocity relative to the deck point (both measured: /spreader/odom, and /revolt/odom's twist at the point's lever arm) decays at k_v, besides the pendulum's own damping about the lean. The deck's acceleration fed forward is a forecast (ship_motion_prediction), ~0.25 s late at the 7 s peak; with the 14.3 m pendulum tuned to that peak (7.6 s) it left the loaded box swaying sigma 12 cm across its slot (move_load_waves, seed 1). 0.5 1/s landed it on its first drop there; 1.0 1/s landed it too, but on the empty spreader's lift-off the wire snatched to 98 kN"}

station_keeping_pid:
  K: {value: 1.0, unit: 1/s, source: "app. N.1 K = 1"}
  Ti: {value: 1.0, unit: s, source: "app. N.1 Ti = 1.0"}
  Td: {value: 1.0, unit: s, source: "app. N.1 Td = 1.0"}
  N: {value: 1.0, unit: "-", source: "app. N.1 N = 1"}
  minI: {value: -2.0, unit: m/s, allow_negative: true, source: "app. N.1 minI = -2"}
  maxI: {value: 2.0, unit: m/s, source: "app. N.1 maxI = 2"}

sway_pid:
  K: {value: 1.0, unit: 1/s, source: "app. N.2 K = 1 (§6.3: same P and D gains as station keeping 'in order to not out-compete each other')"}
  Ti: {value: 1.0, unit: s, source: "app. N.2 Ti = 1.0"}
  Td: {value: 1.0, unit: s, source: "app. N.2 Td = 1.0"}
  N: {value: 1.0, unit: "-", source: "app. N.2 N = 1"}
  minI: {value: -2.0, unit: m/s, allow_negative: true, source: "app. N.2 minI = -2"}
  maxI: {value: 2.0, unit: m/s, source: "app. N.2 maxI = 2"}

station_keeping_pid_improved:
  # Slow outer loop under the sway damping: its bandwidth (K) well below the pendulum
  # frequency (0.8-1.4 rad/s for l = 5-15 m) so it does not undo the damping; pure PI
  # (Td = 0), one integrator per axis, so the equilibrium is unique (no integrator fight).
  K: {value: 0.3, unit: 1/s, source: "project choice: with damping_ratio 0.85 the slowest closed-loop mode (pendulum + sway term + this PI, sway_control.py) has damping >= 0.43 for l = 5-15 m (0.35 at 20 m; K = 0.5 would give 0.25 at 15 m); integrated run: lands 0.2 cm off centre, sway within 5 cm 0.43 periods after transport (K = 0.5: 0.92 periods)"}
  Ti: {value: 10.0, unit: s, source: "project choice: slow integral, removes steady offsets (ship heel) without exciting sway"}
  Td: {value: 0.0, unit: s, source: "project choice: no derivative (measured tip noise, the thesis' 'spikes' §8.3.3)"}
  N: {value: 1.0, unit: "-", source: "unused with Td = 0 (app. N default)"}
  minI: {value: -0.5, unit: m/s, allow_negative: true, source: "project choice: integral authority <= 0.5 m/s"}
  maxI: {value: 0.5, unit: m/s, source: "project choice"}

joint_rates:
  dls_sigma_min: {value: 1.0, unit: m/rad, source: "project choice: singular values of R*J are 6-25 m/rad in the working poses; damping only near stretched/folded poses"}
  dls_damping_max: {value: 1.0, unit: m/rad, source: "project choice (damped least squares, Chiaverini 1997): with lambda_max = sigma_min the gain per singular direction is 1/sigma above sigma_min and sigma/lambda_max^2 below, so |q̇| <= |v| / sigma_min"}
  rate_limit: {value: [0.3, 0.3, 0.3], unit: rad/s, source: "project choice: above the Table 7/8 peak rates (slew 0.19 rad/s); thesis actuators are ideal (no limit)"}

transport:
  ik_ship_pose: {value: current, choices: [current, predicted], unit: "-", source: "current = thesis (§8.2: IK of the target taken into the body frame at the pose when the move starts; the ship then heels as the crane swings out, which left ~4.8 m of tip error in our integrated run); predicted = project: solve the IK at the static equilibrium (heave, roll, pitch) of the final crane pose (revolt_model.static_equilibrium)"}
  accelerations: {value: table, choices: [table, directed, rest], unit: "-", source: "table = thesis (Table 7/8 start/end accelerations with their printed signs, written for one move); directed = same magnitudes, start acceleration along each joint's move and end acceleration against it (PointToPointConstraints.directed), so a target to starboard does not start the slew the wrong way; rest = project: zero start/end accelerations (minimum-jerk quintic): Table 8's start the slew with a 2 m/s^2 and stop it with a 1 m/s^2 step in tip acceleration (20 m radius), which swings the load 0.8-1.7 m in the integrated run"}
  path: {value: joint, choices: [joint, world], unit: "-", source: "joint = thesis (app. P: the quintic's joint rates drive the ideal velocity-source joints open loop, body frame; the ship's heel moves the tip off the world target); world = project: the quintic's tip path in the world frame, the ship pose along it blended from the start pose to the predicted equilibrium (crane_controller.WorldPath), tracked by the station-keeping PI with the path velocity and the ship motion fed forward, so the transport ends on the world setpoint at rest"}
  heel_iterations: {value: 10, unit: "-", source: "project choice: IK <-> equilibrium fixed point contracts ~0.3x per iteration at the thesis container pose (12 deg static heel): 10 iterations leave < 0.1 mm"}

setpoint:
  tip_clearance: {value: 15.0, unit: m, source: "F.1 r_tip_container = 15 (desired distance from crane tip to top of container)"}
