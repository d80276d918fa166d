"""Result summary of a loading run, from time series (pure; the same code reads live topics
or a recorded bag).

Definitions (the thesis, §8.5, reports these by eye from its figures):

* phase start times: first sim time of each FSM state;
* touchdown: first sample where the spreader's bottom is within ``touch_tol`` of the
  container top (and over it); the thesis lands at ≈ 45 s;
* landing error: distance from the spreader's bottom centre to the container top centre at
  touchdown (m);
* overshoot: how far the spreader's bottom went below the container top after touchdown
  (m) — the thesis' "overshoots by approximately 10 cm" (no contact there);
* residual sway: largest horizontal spreader–tip offset over the last pendulum period before
  touchdown (m) — the thesis' "still oscillates in x and y";
* peak and final roll (deg), sim and wall time (s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunSummary:
    phase_start: dict = field(default_factory=dict)   # state -> s
    touchdown_time: float = math.nan                  # s
    landing_error: float = math.nan                   # m
    landing_error_xy: float = math.nan                # m
    overshoot: float = math.nan                       # m
    residual_sway: float = math.nan                   # m
    peak_roll_deg: float = math.nan
    final_roll_deg: float = math.nan
    sim_time: float = 0.0                             # s
    wall_time: float = math.nan                       # s
    final_state: str = ""

    @property
    def landed(self) -> bool:
        return math.isfinite(self.touchdown_time)

    def lines(self) -> list[str]:
        rtf = self.sim_time / self.wall_time if self.wall_time and math.isfinite(self.wall_time) else math.nan
        out = ["phase start times [s]: " + ", ".join(f"{k} {v:.2f}" for k, v in self.phase_start.items())]
        if self.landed:
            out.append(f"touchdown at {self.touchdown_time:.2f} s; landing error {self.landing_error * 100:.1f} cm "
                       f"(horizontal {self.landing_error_xy * 100:.1f} cm); overshoot {self.overshoot * 100:.1f} cm; "
                       f"residual sway at touchdown {self.residual_sway * 100:.1f} cm")
        else:
            out.append("no touchdown")
        out.append(f"roll: peak {self.peak_roll_deg:.2f} deg, final {self.final_roll_deg:.2f} deg")
        out.append(f"final state {self.final_state}; sim time {self.sim_time:.2f} s, wall time {self.wall_time:.2f} s "
                   f"({rtf:.1f}x real time)")
        return out


def summarize(*, t, spreader, tip, roll, fsm_times, fsm_states, container_top, spreader_height,
              container_size, pendulum_length=None, wall_time=math.nan, gravity=9.81,
              touch_tol=0.001) -> RunSummary:
    """Summary from sampled series.

    t : (n,) s; spreader, tip : (n, 3) m world; roll : (n,) rad;
    fsm_times, fsm_states : FSM state changes (s, names); container_top : (3,) m;
    container_size : (length, width) m of the container top (for 'over it').
    """
    t = np.asarray(t, float)
    s = np.asarray(spreader, float).reshape(-1, 3)
    tp = np.asarray(tip, float).reshape(-1, 3)
    roll = np.asarray(roll, float)
    top = np.asarray(container_top, float)
    out = RunSummary()
    for ts, name in zip(fsm_times, fsm_states):
        out.phase_start.setdefault(str(name), float(ts))
    out.final_state = str(fsm_states[-1]) if len(fsm_states) else ""
    out.sim_time = float(t[-1]) if len(t) else 0.0
    out.wall_time = float(wall_time)
    if len(roll):
        out.peak_roll_deg = float(np.degrees(np.max(np.abs(roll))))
        out.final_roll_deg = float(np.degrees(roll[-1]))
    if not len(t):
        return out
    bottom = s[:, 2] - 0.5 * spreader_height
    over = (np.abs(s[:, 0] - top[0]) < 0.5 * container_size[0]) & (np.abs(s[:, 1] - top[1]) < 0.5 * container_size[1])
    touching = np.nonzero(over & (bottom - top[2] <= touch_tol))[0]
    if len(touching):
        k = int(touching[0])
        out.touchdown_time = float(t[k])
        d = np.array([s[k, 0] - top[0], s[k, 1] - top[1], bottom[k] - top[2]])
        out.landing_error = float(np.linalg.norm(d))
        out.landing_error_xy = float(np.linalg.norm(d[0:2]))
        out.overshoot = float(max(0.0, np.max(top[2] - bottom[k:])))
        ell = pendulum_length if pendulum_length is not None else float(np.linalg.norm(s[k] - tp[k]))
        period = 2 * math.pi * math.sqrt(max(ell, 0.1) / gravity)
        window = (t >= t[k] - period) & (t <= t[k])
        out.residual_sway = float(np.max(np.linalg.norm(s[window, 0:2] - tp[window, 0:2], axis=1)))
    return out


def summary_from_bag(bag, scenario, model_params, *, wall_time=math.nan, end_time=None) -> RunSummary:
    """The summary of a recorded run (issue 5: every number from the bag, none from internal
    state).  ``end_time`` (s) cuts the series (completion + settle)."""
    from rclpy.serialization import deserialize_message

    from bags.reader import BagReader
    from msgs_py import topics as T
    from msgs_py.ros import message_class, messages

    decode = {T.SPREADER_ODOM.name: lambda m: messages.odometry_to_numpy(m).position,
              T.CRANE_TIP.name: lambda m: messages.point_to_numpy(m).xyz,
              T.SHIP_ODOM.name: lambda m: messages.odometry_to_numpy(m).rpy}
    rows = {n: ([], []) for n in decode}
    classes = {n: message_class(T.TOPICS[n]) for n in decode}
    for m in BagReader(bag).messages(list(decode)):
        msg = deserialize_message(m.data, classes[m.topic])
        rows[m.topic][0].append(messages.time_to_seconds(msg.header.stamp))
        rows[m.topic][1].append(decode[m.topic](msg))
    (t_s, v_s), (t_t, v_t), (t_o, v_o) = (
        (np.array(rows[n][0]), np.array(rows[n][1]).reshape(-1, 3))
        for n in (T.SPREADER_ODOM.name, T.CRANE_TIP.name, T.SHIP_ODOM.name))
    # align the three series on their common stamps (one row per tick each)
    t, i_s, i_t = np.intersect1d(t_s, t_t, return_indices=True)
    t, j, i_o = np.intersect1d(t, t_o, return_indices=True)
    i_s, i_t = i_s[j], i_t[j]
    keep = t <= (end_time if end_time is not None else math.inf) + 1e-9
    fsm_times, fsm_states = [], []
    cls = message_class(T.FSM_STATUS)
    for m in BagReader(bag).messages([T.FSM_STATUS.name]):
        st = messages.fsm_status_to_numpy(deserialize_message(m.data, cls))
        if (end_time is None or st.t <= end_time + 1e-9) and (not fsm_states or st.state != fsm_states[-1]):
            fsm_times.append(st.since)
            fsm_states.append(st.state)
    p = model_params
    return summarize(t=t[keep], spreader=v_s[i_s][keep], tip=v_t[i_t][keep], roll=v_o[i_o][keep, 0],
                     fsm_times=fsm_times, fsm_states=fsm_states, container_top=scenario.target,
                     spreader_height=p.spreader.height, container_size=(p.container.length, p.container.width),
                     wall_time=wall_time, gravity=p.environment.gravity)
