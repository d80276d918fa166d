"""Actuator model of the plant: every command is validated and limited before it is applied.

The joints and the winch are velocity sources (DESIGN §3), but real ones: a command that
is not 3 finite numbers (joints) or one finite number (winch) is ignored and the actuator
held (zero rate); rates beyond ``actuators.joint_rate_max`` / ``winch_speed_max`` are
clamped; luff and knuckle stop at their ranges, the tip at ``tip_deck_clearance`` above the
deck, the wire at ``wire_length_min``.  The slew ring is continuous (no range).  Limits come
from ``params/model.yaml`` (section ``actuators``).  Every change is reported as a
:class:`CommandIssue`; :meth:`Simulation.step_checked` applies this before each tick.

One tick of ZOH is looked ahead: a rate is cut to what reaches the limit at the end of the
tick (control period ``dt``), so a joint never passes its limit by more than round-off.
A joint already outside its range (a start pose) may only move back in.
"""
from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

from .params import ActuatorParams

JOINTS = ("slew", "luff", "knuckle")
#: Issue kinds, in the order they are checked.
KINDS = ("invalid", "rate_clamped", "joint_limit", "deck", "wire_limit", "torque_clamped")


class CommandIssue(NamedTuple):
    kind: str       # one of KINDS
    message: str    # what was wrong and what was applied instead


class CheckedCommand(NamedTuple):
    joint_rates: np.ndarray      # rad/s, applied
    winch_speed: float           # m/s, applied
    issues: tuple[CommandIssue, ...]


def _as_rates(value) -> tuple[np.ndarray | None, str]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None, f"joint-rate command {value!r} is not 3 numbers"
    if arr.shape != (3,):
        return None, f"joint-rate command has shape {arr.shape}, expected (3,)"
    if not all(map(math.isfinite, arr.tolist())):      # np.isfinite's test, cheaper on 3 numbers
        return None, f"joint-rate command is not finite: {arr.tolist()}"
    return arr, ""


def _as_speed(value) -> tuple[float | None, str]:
    if isinstance(value, (list, tuple, np.ndarray)) and np.ndim(value) != 0:
        return None, f"winch command {value!r} is not one number"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None, f"winch command {value!r} is not a number"
    if not math.isfinite(v):
        return None, f"winch command is not finite: {v!r}"
    return v, ""


def _check_limited(value, limit: float, *, what: str, unit: str, held: str, clamped: str,
                   ) -> tuple[float, CommandIssue | None]:
    """A one-number actuator command as the actuator applies it: not one finite number -> 0
    (``invalid``, "``held`` held at 0"); beyond ±``limit`` -> clamped (issue kind ``clamped``)."""
    v, why = _as_speed(value)
    if v is None:
        return 0.0, CommandIssue("invalid", why.replace("winch command", what) + f"; {held} held at 0")
    if abs(v) > limit:
        c = math.copysign(limit, v)
        return c, CommandIssue(clamped, f"{what} {v:.6g} {unit} beyond the {held}'s {limit:.6g} {unit}; "
                                        f"applied {c:.6g} {unit}")
    return v, None


def check_ballast_flow(value, max_flow: float) -> tuple[float, CommandIssue | None]:
    """The anti-heeling pump's command (kg/s, + to port) as the pump applies it: not one
    finite number -> 0 (``invalid``); beyond ±``max_flow`` -> clamped (``rate_clamped``)."""
    return _check_limited(value, max_flow, what="ballast pump command", unit="kg/s", held="pump",
                          clamped="rate_clamped")


def check_rotator_torque(value, max_torque: float) -> tuple[float, CommandIssue | None]:
    """The spreader rotator's torque command (N m, about world +z) as the rotator applies it:
    not one finite number -> 0 (``invalid``); beyond ±``max_torque`` -> clamped (``torque_clamped``)."""
    return _check_limited(value, max_torque, what="rotator torque command", unit="N m", held="rotator",
                          clamped="torque_clamped")


def joint_limit_violations(q, limits: ActuatorParams, tip_height: Callable[[np.ndarray], float]) -> list[str]:
    """Why joint angles ``q`` (rad) lie outside the plant's limits ([] if they do not).

    ``tip_height(q)`` is the tip's body-frame z (m), from the crane's forward kinematics.
    """
    q = np.asarray(q, dtype=float)
    out = []
    for i, rng in ((1, limits.luff_range), (2, limits.knuckle_range)):
        if not rng[0] <= q[i] <= rng[1]:
            out.append(f"{JOINTS[i]} {q[i]:.3f} rad outside its range [{rng[0]:.3f}, {rng[1]:.3f}] rad")
    z = float(tip_height(q))
    if z < limits.tip_deck_clearance:
        out.append(f"tip {z:.3f} m above the deck, below the clearance {limits.tip_deck_clearance:.3f} m")
    return out


def check_command(joint_rates, winch_speed, *, q, wire_length: float, dt: float, limits: ActuatorParams,
                  tip_height: Callable[[np.ndarray], float]) -> CheckedCommand:
    """Validate and limit one tick's command; see the module docstring.

    q : joint angles now (rad); wire_length : unstretched length now (m); dt : tick (s);
    tip_height(q) : tip body-frame z (m).  Never raises for a bad command.
    """
    issues: list[CommandIssue] = []
    q = np.asarray(q, dtype=float)
    qd, why = _as_rates(joint_rates)
    if qd is None:
        issues.append(CommandIssue("invalid", f"{why}; joints held (0 rad/s)"))
        qd = np.zeros(3)
    v, why = _as_speed(winch_speed)
    if v is None:
        issues.append(CommandIssue("invalid", f"{why}; winch held (0 m/s)"))
        v = 0.0

    # each rate within ±its limit (np.clip's selection, on the 3 floats: no arithmetic, the same numbers)
    rates = qd.tolist()
    clamped = [min(max(rate, -float(r)), float(r)) for rate, r in zip(rates, limits.joint_rate_max)]
    for i, (rate, c) in enumerate(zip(rates, clamped)):
        if c != rate:
            issues.append(CommandIssue("rate_clamped", f"{JOINTS[i]} rate {rate:.4g} rad/s clamped to {c:.4g} rad/s"))
    qd = np.array(clamped)

    for i, (lo, hi) in ((1, limits.luff_range), (2, limits.knuckle_range)):
        low = (lo - q[i]) / dt if q[i] >= lo else 0.0     # outside: may only move back in
        high = (hi - q[i]) / dt if q[i] <= hi else 0.0
        r = min(max(qd[i], low), high)
        if r != qd[i]:
            issues.append(CommandIssue("joint_limit", f"{JOINTS[i]} at {q[i]:.4f} rad: rate {qd[i]:.4g} rad/s would "
                                                      f"leave [{lo:.3f}, {hi:.3f}] rad, limited to {r:.4g} rad/s"))
            qd[i] = r

    z_min = limits.tip_deck_clearance
    z_now = float(tip_height(q))
    z_next = float(tip_height(q + qd * dt))
    if z_next < z_min and z_next < z_now:
        s = max(0.0, (z_now - z_min) / (z_now - z_next)) if z_now > z_min else 0.0
        issues.append(CommandIssue("deck", f"tip {z_now:.3f} m above the deck would go below the clearance "
                                           f"{z_min:.3f} m: luff and knuckle rates scaled by {s:.3f}"))
        qd[1:] *= s

    vmax = limits.winch_speed_max
    if abs(v) > vmax:
        issues.append(CommandIssue("rate_clamped", f"winch speed {v:.4g} m/s clamped to ±{vmax:.4g} m/s"))
        v = math.copysign(vmax, v)
    L_min = limits.wire_length_min
    if v < 0.0 and wire_length + v * dt < L_min:
        w = min(0.0, (L_min - wire_length) / dt) if wire_length > L_min else 0.0
        issues.append(CommandIssue("wire_limit", f"haul-in {v:.4g} m/s at {wire_length:.3f} m of wire would pass the "
                                                 f"minimum {L_min:.3f} m, limited to {w:.4g} m/s"))
        v = w
    return CheckedCommand(qd, float(v), tuple(issues))
