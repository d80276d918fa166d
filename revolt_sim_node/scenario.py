"""Scenarios: initial conditions, target, excitation and switches of one run (pure, no rclpy).

A scenario file (``revolt_sim_node/scenarios/NAME.yaml`` or any path) says what the
thesis case study sets up; the plant parameters stay in ``params/model.yaml``.  Keys:

    name, description, thesis: text
    duration: s, simulated time limit
    initial: {joints: [slew, luff, knuckle] rad, wire_length: m}
    target: [x, y, z] m, world, container top centre
    fsm_start: STANDBY | CRANE_TRANSPORT | SWAY_COMPENSATION | WIRE_CONTROL
    sway_compensation, heave_compensation: bool (the thesis' "without compensation" runs)
    excitation: list of
        {kind: sinusoid, body: ship, axis: x|y|z|roll|pitch|yaw, amplitude: N or N m, period: s, start: s}
        {kind: pulse, body: spreader|ship, force: [N, N, N], start: s, duration: s}
    params: optional path (relative to the scenario file) of a model-parameter override
    controller: optional mapping passed to the controller nodes as parameters
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
FSM_START_STATES = ("STANDBY", "CRANE_TRANSPORT", "SWAY_COMPENSATION", "WIRE_CONTROL")
_AXES = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}


class ScenarioError(ValueError):
    """A scenario file is missing, malformed or has an out-of-range value."""


@dataclass(frozen=True)
class Excitation:
    kind: str                 # "sinusoid" | "pulse"
    on: str                   # "ship" | "spreader"
    axis: int = 2             # sinusoid: 0..5 (world x, y, z, roll, pitch, yaw)
    amplitude: float = 0.0    # N or N m
    period: float = 1.0       # s
    force: tuple = (0.0, 0.0, 0.0)  # pulse: N, world
    start: float = 0.0        # s
    duration: float = math.inf  # s


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    thesis: str
    duration: float
    joints: tuple
    wire_length: float
    target: tuple
    fsm_start: str = "CRANE_TRANSPORT"
    sway_compensation: bool = True
    heave_compensation: bool = True
    excitation: tuple = ()
    params_file: str | None = None
    controller: dict = field(default_factory=dict, compare=False)
    source: str = ""

    def ship_wrench(self, t: float) -> np.ndarray:
        """World-frame [F; M] on the ship at sim time t (N, N m)."""
        w = np.zeros(6)
        for e in self.excitation:
            if e.on != "ship" or not (e.start <= t < e.start + e.duration):
                continue
            if e.kind == "sinusoid":
                w[e.axis] += e.amplitude * math.sin(2 * math.pi * (t - e.start) / e.period)
            else:
                w[0:3] += e.force
        return w

    def spreader_force(self, t: float) -> np.ndarray:
        """World-frame force on the spreader at sim time t (N)."""
        f = np.zeros(3)
        for e in self.excitation:
            if e.on == "spreader" and e.kind == "pulse" and e.start <= t < e.start + e.duration:
                f += e.force
        return f


def scenario_names() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def resolve(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.exists():
            raise ScenarioError(f"scenario file not found: {p}")
        return p
    candidate = SCENARIO_DIR / f"{name_or_path}.yaml"
    if not candidate.exists():
        raise ScenarioError(f"unknown scenario '{name_or_path}' (known: {', '.join(scenario_names())})")
    return candidate


def _num(d, key, path, *, positive=False, default=None):
    if key not in d or d[key] is None:
        if default is not None:
            return default
        raise ScenarioError(f"{path}: '{key}' is missing")
    v = d[key]
    if isinstance(v, str):
        try:
            v = float(v)
        except ValueError:
            raise ScenarioError(f"{path}: '{key}' must be a number, got {d[key]!r}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ScenarioError(f"{path}: '{key}' must be a finite number, got {d[key]!r}")
    if positive and not v > 0:
        raise ScenarioError(f"{path}: '{key}' must be positive, got {v!r}")
    return float(v)


def _vec(d, key, n, path):
    v = d.get(key)
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ScenarioError(f"{path}: '{key}' must be a list of {n} numbers, got {v!r}")
    return tuple(_num({key: x}, key, path) for x in v)


def load_scenario(name_or_path: str, *, target=None, duration=None, sway_compensation=None,
                  heave_compensation=None) -> Scenario:
    """Load a scenario by name (``p2p``, ``integrated``, ...) or path; CLI overrides win."""
    path = resolve(name_or_path)
    try:
        d = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(d, dict):
        raise ScenarioError(f"{path}: top level must be a mapping")
    init = d.get("initial", {})
    if not isinstance(init, dict):
        raise ScenarioError(f"{path}: 'initial' must be a mapping")
    joints = _vec(init, "joints", 3, f"{path}: initial")
    wire = _num(init, "wire_length", f"{path}: initial", positive=True)
    tgt = _vec(d, "target", 3, path) if target is None else tuple(float(x) for x in target)
    if target is not None and (len(tgt) != 3 or not all(math.isfinite(x) for x in tgt)):
        raise ScenarioError(f"--target must be 3 finite numbers, got {target!r}")
    fsm_start = str(d.get("fsm_start", "CRANE_TRANSPORT"))
    if fsm_start not in FSM_START_STATES:
        raise ScenarioError(f"{path}: 'fsm_start' must be one of {', '.join(FSM_START_STATES)}, got {fsm_start!r}")
    excitations = []
    for i, e in enumerate(d.get("excitation", []) or []):
        where = f"{path}: excitation[{i}]"
        if not isinstance(e, dict):
            raise ScenarioError(f"{where} must be a mapping")
        kind, on = e.get("kind"), e.get("body")
        if on not in ("ship", "spreader"):
            raise ScenarioError(f"{where}: 'body' must be ship or spreader, got {on!r}")
        start = _num(e, "start", where, default=0.0)
        if kind == "sinusoid":
            if on != "ship":
                raise ScenarioError(f"{where}: a sinusoid acts on the ship")
            if e.get("axis") not in _AXES:
                raise ScenarioError(f"{where}: 'axis' must be one of {', '.join(_AXES)}, got {e.get('axis')!r}")
            excitations.append(Excitation(kind, on, axis=_AXES[e["axis"]], amplitude=_num(e, "amplitude", where),
                                          period=_num(e, "period", where, positive=True), start=start,
                                          duration=_num(e, "duration", where, positive=True, default=math.inf)))
        elif kind == "pulse":
            excitations.append(Excitation(kind, on, force=_vec(e, "force", 3, where), start=start,
                                          duration=_num(e, "duration", where, positive=True)))
        else:
            raise ScenarioError(f"{where}: 'kind' must be sinusoid or pulse, got {kind!r}")
    params_file = d.get("params")
    if params_file is not None:
        params_file = str((path.parent / params_file).resolve())
    return Scenario(
        name=str(d.get("name", path.stem)),
        description=str(d.get("description", "")),
        thesis=str(d.get("thesis", "")),
        duration=_num(d, "duration", path, positive=True) if duration is None else float(duration),
        joints=joints,
        wire_length=wire,
        target=tgt,
        fsm_start=fsm_start,
        sway_compensation=bool(d.get("sway_compensation", True)) if sway_compensation is None else sway_compensation,
        heave_compensation=bool(d.get("heave_compensation", True)) if heave_compensation is None else heave_compensation,
        excitation=tuple(excitations),
        params_file=params_file,
        controller=dict(d.get("controller", {}) or {}),
        source=str(path),
    )
