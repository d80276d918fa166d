# Supervisory FSM (thesis §6.5 eq. 106, Fig. 22, §7.7, app. M).  Every value with its unit
# and source; the thesis gives t_max only, the margins are project choices.

fsm:
  transport_error_margin: {value: 0.5, unit: m, source: "project choice: eq. 106 combined error margin ('an acceptable error margin which can be adjusted', §6.5; value not given). With Table 8 the ideal tip is within 0.5 m 1 s before t_f"}
  sway_time_max: {value: 15.0, unit: s, source: "§8.5 'Once 15 [s] pass the FSM then toggles off sway-compensation' (t_max, §6.5)"}
  touchdown_margin: {value: 0.05, unit: m, source: "project choice: spreader bottom within 5 cm of the container top (plant contact compresses 2.9 mm at rest; the thesis landed with a 10 cm overshoot, §8.5.3)"}
  slack_tension_fraction: {value: 0.5, unit: "-", source: "project choice: tension below half the spreader weight = the container carries it"}
  slack_clearance: {value: 0.3, unit: m, source: "project choice: slack counts as touchdown only this close to the container top (not a bounce in mid-air)"}
  sway_in_wire_control: {value: "off", choices: ["off", "on"], unit: "-", source: "off = thesis (sway control stops when wire control starts, §8.5); on = keep damping sway while lowering (suggested in §8.5.3)"}
  touchdown_rule: {value: slack, choices: [slack, clearance], unit: "-", source: "project choice: touchdown when the container carries the spreader (slack wire near the top); 'clearance' = the thesis' 'sufficiently close' rule (§7.7), which on a plant with contact stops the winch above the container"}
