# Point-to-point constraints of the thesis (§8.2 Table 7, §8.5 Table 8, app. P), one entry
# per joint [slew, luff, knuckle].
#
# Slew sign convention: the thesis measures its base angle from the stern and turns
# the other way; this project's slew θ1 (DESIGN §2: θ1 = 0 boom forward, about body +z)
# is θ1_ours = π − θ1_thesis.  So slew angles map q → π − q and slew rates and
# accelerations change sign; luff and knuckle values are unchanged.
#   Table 7 slew: q_i 0 → π, q_f 1.326 → π − 1.326 = 1.815593, q̈_i 0.1 → −0.1, q̈_f −0.1 → +0.1.
#   Table 8 slew: as Table 7 but q̈_f −0.05 → +0.05 and t_f = 15 s (app. P qf_ddot_base, tf_base).
# q_f of both tables is the thesis' IK result for its target; at run time q_i comes from
# the joint states and q_f from the IK (PointToPointConstraints.with_endpoints).

table7:
  q_i: {value: [3.141592653589793, 0.663, -0.995], unit: rad, allow_negative: true, source: "Table 7 q_i (0, 0.663, -0.995); slew 0 -> pi - 0 = pi"}
  qd_i: {value: [0.0, 0.0, 0.0], unit: rad/s, allow_negative: true, source: "Table 7 q̇_i"}
  qdd_i: {value: [-0.1, 0.1, 0.1], unit: rad/s^2, allow_negative: true, source: "Table 7 q̈_i (0.1, 0.1, 0.1); slew sign flipped: 0.1 -> -0.1"}
  q_f: {value: [1.815592653589793, 0.702, -1.006], unit: rad, allow_negative: true, source: "Table 7 q_f (1.326, 0.702, -1.006); slew 1.326 -> pi - 1.326"}
  qd_f: {value: [0.0, 0.0, 0.0], unit: rad/s, allow_negative: true, source: "Table 7 q̇_f"}
  qdd_f: {value: [0.1, -0.1, -0.1], unit: rad/s^2, allow_negative: true, source: "Table 7 q̈_f (-0.1, -0.1, -0.1); slew sign flipped: -0.1 -> +0.1"}
  t_f: {value: [10.0, 10.0, 10.0], unit: s, source: "Table 7 t_f"}

table8:
  q_i: {value: [3.141592653589793, 0.663, -0.995], unit: rad, allow_negative: true, source: "Table 8 q_i (0, 0.663, -0.995); slew 0 -> pi"}
  qd_i: {value: [0.0, 0.0, 0.0], unit: rad/s, allow_negative: true, source: "Table 8 q̇_i; app. P qi_dot_*"}
  qdd_i: {value: [-0.1, 0.1, 0.1], unit: rad/s^2, allow_negative: true, source: "Table 8 q̈_i (0.1, 0.1, 0.1); app. P qi_ddot_*; slew sign flipped"}
  q_f: {value: [1.815592653589793, 0.702, -1.006], unit: rad, allow_negative: true, source: "Table 8 q_f (1.326, 0.702, -1.006); slew 1.326 -> pi - 1.326"}
  qd_f: {value: [0.0, 0.0, 0.0], unit: rad/s, allow_negative: true, source: "Table 8 q̇_f; app. P qf_dot_*"}
  qdd_f: {value: [0.05, -0.1, -0.1], unit: rad/s^2, allow_negative: true, source: "Table 8 q̈_f (-0.05, -0.1, -0.1); app. P qf_ddot_*; slew sign flipped: -0.05 -> +0.05"}
  t_f: {value: [15.0, 10.0, 10.0], unit: s, source: "Table 8 t_f; app. P tf_base = 15, tf_joint1 = tf_joint2 = 10"}
