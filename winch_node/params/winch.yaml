# Winch controller: wire-length reference filter, heave compensation and winch PID
# (thesis §6.4, §7.8.1, app. N.3, N.4).  Every value with its unit and source.
# Wire length L is the unstretched length (DESIGN §5 /winch/state position), payout
# rate L̇ > 0 lowers the spreader.

reference_filter:
  zeta: {value: 1.0, unit: "-", source: "app. N.3 zeta = 1"}
  omega: {value: 0.6283185307179586, unit: rad/s, source: "app. N.3 omega = 2*pi/10"}

winch_pid:
  # error in m (wire length), output a payout rate in m/s: K in 1/s, minI/maxI in m/s
  K: {value: 3.0, unit: 1/s, source: "app. N.4 K = 3"}
  Ti: {value: 1.0, unit: s, source: "app. N.4 Ti = 1.0"}
  Td: {value: 1.0, unit: s, source: "app. N.4 Td = 1.0"}
  N: {value: 1.0, unit: "-", source: "app. N.4 N = 1"}
  minI: {value: -2.0, unit: m/s, allow_negative: true, source: "app. N.4 minI = -2"}
  maxI: {value: 2.0, unit: m/s, source: "app. N.4 maxI = 2"}

heave_compensation:
  mode: {value: tip, choices: [tip, none], unit: "-", source: "tip = add the measured crane-tip rise since wire control began to the length reference (project; the thesis used ship heave, §6.4, and blamed its residual on pitch, §8.4.2); none = the thesis' 'without heave compensation' runs (§8.4.1, loading_run --no-heave-comp)"}

landing:
  slack: {value: 0.05, unit: m, source: "project choice: pay out 5 cm past the unloaded length so the container carries the spreader (the thesis has no contact and stops 'sufficiently close', §7.7)"}

feedforward:
  rate: {value: "off", choices: ["off", "on"], unit: "-", source: "off = thesis (app. N.4: the PID alone follows the filtered, heave-compensated reference and lags a 10 s heave); on = project (improved mode, winch_improved.yaml): add the reference's rate (filter rate + tip vertical speed) to the payout command"}
