"""Typed, frozen parameters of the crane controller, loaded from ``params/crane_control.yaml``.

Values, units and sources live in the YAML file; this module only declares the shapes and
loads them with the project's one loader (:mod:`revolt_model.parameters`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from revolt_model.parameters import ParameterError, load_dataclasses  # noqa: F401  (re-export)

from control_common.pid import PIDGains
from control_common.transport import TransportParams

DEFAULT_CRANE_CONTROL_FILE = Path(__file__).resolve().parent / "params" / "crane_control.yaml"

SWAY_MODES = ("thesis", "improved")
#: ``sway_control.ship_feedforward``: off (thesis); on: the joints cancel the ship-induced tip
#: velocity on every axis; horizontal: on x and y only, so the tip rides the ship vertically
#: (the crane's part of heave compensation off: ``--no-heave-comp`` / ``--heave-comp winch``).
SHIP_FEEDFORWARD = ("off", "on", "horizontal")


@dataclass(frozen=True)
class SwayControlParams:
    """Which sway / station-keeping law runs, and the improved law's tuning."""
    mode: str                   # "thesis" (eq. 95–100, app. N PIDs) or "improved"
    damping_ratio: float        # -, ζ_s of the pendulum mode under the improved sway law
    engage_time: float          # s, improved sway term's gain ramps in over this after it switches on
    min_pendulum_length: float  # m, lower bound on ℓ in ω0 = sqrt(g / ℓ) (bounds the gain)
    ship_feedforward: str       # one of SHIP_FEEDFORWARD: joints cancel the ship-induced tip velocity
    offset_time_constant: float = 0.0   # s, low-pass of the load's hanging offset (improved; 0 = off)
    deck_velocity_gain: float = 0.0     # 1/s, k_v: the load's velocity relative to a deck target damped in the lean

    def __post_init__(self):
        if self.ship_feedforward not in SHIP_FEEDFORWARD:
            raise ValueError(f"sway_control.ship_feedforward must be one of {', '.join(SHIP_FEEDFORWARD)}, "
                             f"got {self.ship_feedforward!r}")
        if self.mode not in SWAY_MODES:
            raise ValueError(f"sway_control.mode must be one of {', '.join(SWAY_MODES)}, got {self.mode!r}")
        if not (math.isfinite(self.engage_time) and self.engage_time >= 0.0):
            raise ValueError(f"sway_control.engage_time must be >= 0 s, got {self.engage_time!r}")
        if not self.min_pendulum_length > 0.0:
            raise ValueError(f"sway_control.min_pendulum_length must be > 0 m, got {self.min_pendulum_length!r}")
        if not (math.isfinite(self.offset_time_constant) and self.offset_time_constant >= 0.0):
            raise ValueError(f"sway_control.offset_time_constant must be >= 0 s, got {self.offset_time_constant!r}")
        if not (math.isfinite(self.deck_velocity_gain) and self.deck_velocity_gain >= 0.0):
            raise ValueError(f"sway_control.deck_velocity_gain must be >= 0 1/s, got {self.deck_velocity_gain!r}")


@dataclass(frozen=True)
class JointRateMapParams:
    """Tip velocity → joint rates: damped least squares and per-joint rate limits."""
    dls_sigma_min: float             # m/rad, singular values of R·J below this are damped
    dls_damping_max: float           # m/rad, damping λ at a singular value of 0
    rate_limit: tuple[float, float, float]  # rad/s, |q̇| limits [slew, luff, knuckle]

    def __post_init__(self):
        if not self.dls_sigma_min > 0.0:
            raise ValueError(f"joint_rates.dls_sigma_min must be > 0 m/rad, got {self.dls_sigma_min!r}")
        if not self.dls_damping_max > 0.0:
            raise ValueError(f"joint_rates.dls_damping_max must be > 0 m/rad, got {self.dls_damping_max!r}")
        if len(self.rate_limit) != 3 or not all(v > 0.0 for v in self.rate_limit):
            raise ValueError(f"joint_rates.rate_limit must be 3 positive rad/s values, got {self.rate_limit!r}")


@dataclass(frozen=True)
class SetpointParams:
    tip_clearance: float  # m, tip setpoint height above the container top (F.1 r_tip_container)


@dataclass(frozen=True)
class CraneControlParams:
    """All crane-controller parameters; ``provenance[section][name] = (unit, source)``."""
    sway_control: SwayControlParams
    station_keeping_pid: PIDGains           # thesis mode, app. N.1 (x, y, z)
    sway_pid: PIDGains                      # thesis mode, app. N.2 (x, y)
    station_keeping_pid_improved: PIDGains  # improved mode (x, y, z)
    joint_rates: JointRateMapParams
    transport: TransportParams
    setpoint: SetpointParams
    provenance: dict | None = dataclasses.field(default=None, compare=False, repr=False)


_SECTIONS = {
    "sway_control": SwayControlParams,
    "station_keeping_pid": PIDGains,
    "sway_pid": PIDGains,
    "station_keeping_pid_improved": PIDGains,
    "joint_rates": JointRateMapParams,
    "transport": TransportParams,
    "setpoint": SetpointParams,
}


def load_crane_control_params(path: str | Path | None = None) -> CraneControlParams:
    """Defaults from ``crane_control.yaml``, optionally overlaid with the YAML file at ``path``.

    Raises :class:`ParameterError` (a ``ValueError``) naming the file and the bad key.
    """
    objects, provenance = load_dataclasses(DEFAULT_CRANE_CONTROL_FILE, _SECTIONS, path)
    return CraneControlParams(**objects, provenance=provenance)
