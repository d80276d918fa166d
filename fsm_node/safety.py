"""Faults that send the loading FSM to HOLD (pure; thesis §2.2 fallback states).

Each check returns human-readable reasons ([] = no fault); :class:`fsm_node.tick.FsmTick`
collects them every tick and calls :meth:`LoadingFSM.request_hold` with them.  Limits are
in ``params/fsm.yaml`` (section ``safety``) with their units and sources:

* any non-finite measurement or target;
* |roll| > ``roll_limit``;
* wire tension > ``tension_limit_factor`` · m g, or < ``slack_fault_fraction`` · m g while
  transporting or damping sway (a slack wire; in WIRE_CONTROL slack near the top is the
  touchdown);
* the target unreachable (:func:`reach_faults`: outside the workspace, eq. 58, or an IK
  solution outside the plant's joint limits);
* external faults (the simulator's command watchdog: a controller's commands stopped).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from control_common.inverse_kinematics import UnreachableTarget
from revolt_model.limits import joint_limit_violations
from revolt_model.params import ActuatorParams

from .fsm import State


@dataclass(frozen=True)
class SafetyParams:
    roll_limit: float             # rad, |φ| above it is a fault
    tension_limit_factor: float   # -, tension above this × m g is a fault
    slack_fault_fraction: float   # -, tension below this × m g while transporting is a fault

    def __post_init__(self):
        if not (0.0 < self.roll_limit < math.pi / 2):
            raise ValueError(f"safety.roll_limit must be in (0, pi/2) rad, got {self.roll_limit!r}")
        if not self.tension_limit_factor > 1.0:
            raise ValueError(f"safety.tension_limit_factor must be > 1 (the static load), got {self.tension_limit_factor!r}")
        if not 0.0 <= self.slack_fault_fraction < 1.0:
            raise ValueError(f"safety.slack_fault_fraction must be in [0, 1), got {self.slack_fault_fraction!r}")


def non_finite(values: Mapping[str, object]) -> list[str]:
    """Reasons for every named value that is not all finite numbers."""
    out = []
    for name, v in values.items():
        if v is None:
            continue
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            out.append(f"{name} is not numeric: {v!r}")
            continue
        if not all(map(math.isfinite, arr.ravel().tolist())):     # np.isfinite's test, cheaper on a few numbers
            out.append(f"non-finite {name}: {np.atleast_1d(arr).tolist()}")
    return out


def plant_faults(state: State, p: SafetyParams, *, roll: float | None, tension: float, weight: float) -> list[str]:
    """Roll and wire-tension faults in ``state`` (roll in rad, tension and weight in N)."""
    out = []
    if roll is not None and abs(roll) > p.roll_limit:
        out.append(f"roll {math.degrees(roll):.2f} deg beyond the limit {math.degrees(p.roll_limit):.2f} deg")
    if tension > p.tension_limit_factor * weight:
        out.append(f"wire tension {tension:.0f} N above the limit {p.tension_limit_factor:g}*m*g = "
                   f"{p.tension_limit_factor * weight:.0f} N")
    if state in (State.CRANE_TRANSPORT, State.SWAY_COMPENSATION) and tension < p.slack_fault_fraction * weight:
        out.append(f"wire slack while {state}: tension {tension:.0f} N < {p.slack_fault_fraction:g}*m*g = "
                   f"{p.slack_fault_fraction * weight:.0f} N")
    return out


def reach_faults(plan: Callable[[], np.ndarray], limits: ActuatorParams,
                 tip_height: Callable[[np.ndarray], float]) -> list[str]:
    """Why the target cannot be reached: ``plan()`` returns the final joints (rad) or raises
    :class:`UnreachableTarget` (its message gives the distance out of reach)."""
    try:
        q_f = plan()
    except UnreachableTarget as exc:
        return [f"target unreachable: {exc}"]
    bad = joint_limit_violations(q_f, limits, tip_height)
    return [f"target unreachable within the joint limits: {'; '.join(bad)}"] if bad else []
