"""Scenarios: initial conditions, target, excitation and switches of one run (pure, no rclpy).

A scenario file (``loading_runs/scenarios/NAME.yaml`` or any path) says what the
thesis case study sets up; the plant parameters stay in ``params/model.yaml``.  Its keys, their
types, units, defaults and limits are described once, by the models of
:mod:`loading_runs.scenario_schema` (the reference page ``docs/scenarios.md`` and the JSON
Schema ``docs/scenario.schema.json`` are generated from them).  :func:`load_scenario` reads a
file, resolves its ``base:`` chain (:func:`scenario_document`), sets the dotted overrides,
validates the result with :class:`~loading_runs.scenario_schema.ScenarioFile` (one
:class:`ScenarioError` naming the file and each bad field's path, e.g. ``job[1].to: expected 4
numbers, got 3``) and builds the :class:`Scenario` the runs use.  Beyond the schema:

* ``initial.joints: at_tip_setpoint``: the crane starts at the desired end-effector point
  above the target (tip setpoint = target + the crane controller's
  ``setpoint.tip_clearance``): the IK of that world point at the ship's static equilibrium
  for the resulting pose (IK <-> equilibrium iterated,
  :func:`control_common.transport.ik_at_static_heel`), so the run starts at rest with the tip
  on its setpoint.
* ``containers`` and ``job`` are played through at load time (:func:`containers_and_job`):
  each container on a support and clear of the others, each moved one liftable (within the
  crane's safe working load, nothing on top of it) and within the crane's reach at its
  pick-up and its destination, each destination free and supported when the move comes.
* ``rotator: true``: the slot's yaw is the first job move's destination yaw (its frame), or
  0 deg in the world without a job.  In a job run each leg's slot yaw comes from the job
  instead (fsm_node/job.py), and a locked container's yaw inertia joins the spreader's.
* ``--hs --tp --heading --seed`` override ``sea_state`` (:func:`add_sea_state_arguments`),
  creating a JONSWAP block (then ``--hs`` and ``--tp`` are needed) when the scenario has none.
* ``Scenario.sea_state`` / ``wind`` / ``current`` are None in calm water, still air, no
  current (the block absent, its spectrum ``none`` or its speed 0).
"""
from __future__ import annotations

import copy
import dataclasses
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from revolt_model.berth import BerthLimits
from revolt_model.simulation import HYDRODYNAMICS, MOORING  # noqa: F401  (the choices of ``hydrodynamics``, ``mooring``)
from revolt_model.waves import SeaState, SeaStateError, WaveField
from revolt_model.wind import CurrentSpec, WindField, WindSpec
from revolt_model.parameters import _SAFE_LOADER
# the schema (pydantic: ~0.3 s of CPU to import and build) is imported where a file is
# validated, not here: a node process of loading_run reads the launcher's validated scenario
# (scenario_from_json) and never needs it
from .scenario_names import (AT_TIP_SETPOINT, AXES, BALLAST_PACING, CONTAINER_SIZES, CONTROLLER_KEYS,  # noqa: F401
                             FSM_END_STATES, FSM_START_STATES, HEAVE_COMPENSATION)

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
_AXES = {a: i for i, a in enumerate(AXES)}
#: The sea-state keys the command line overrides (``--hs --tp --heading --seed``).
SEA_STATE_OVERRIDES = ("hs", "tp", "heading", "seed")


class ScenarioError(ValueError):
    """A scenario file is missing, malformed or has an out-of-range value."""


@dataclass(frozen=True)
class Excitation:
    kind: str                 # "sinusoid" | "pulse"
    on: str                   # "ship" | "spreader"
    axis: int = 2             # sinusoid: 0..5 (world x, y, z, roll, pitch, yaw)
    amplitude: float = 0.0    # N or N m
    period: float = 1.0       # s
    phase: float = 0.0        # rad, sinusoid phase at ``start``
    force: tuple = (0.0, 0.0, 0.0)  # pulse: N, world
    start: float = 0.0        # s
    duration: float = math.inf  # s


@dataclass(frozen=True)
class BallastSpec:
    """The scenario's ``ballast:`` block: the anti-heeling tanks are in the run (model.yaml
    ``ballast``, ``ballast_node`` controls them) and keep the list within ``list_limit``.

    list_limit : deg, the list the job must stay within (Sellars et al. 1997: shipboard crane
        operations stop beyond 5 deg).
    pacing : ``auto`` — the crane's transport is slowed to what the pump can follow and the job
        waits for the pre-heel (control_common.anti_heel.pace_move); ``none`` — the thesis'
        pace, the pump does what it can.
    """
    list_limit: float = 5.0
    pacing: str = "auto"


#: ``rotator: {frame: ...}``: the frames a slot's yaw may be given in.
ROTATOR_FRAMES = ("world", "ship")


@dataclass(frozen=True)
class RotatorSpec:
    """The scenario's ``rotator:`` block: the load's slot yaw the rotator aligns it with."""
    slot_yaw: float = 0.0      # rad (the file says degrees)
    frame: str = "world"       # one of ROTATOR_FRAMES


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
    fsm_end: str = "WIRE_CONTROL"
    start_time: float = 0.0                 # s, the FSM leaves STANDBY for fsm_start at this sim time
    sway_time_max: float | None = None      # s (inf: never), None = fsm.yaml's
    wire_target_length: float | None = None  # m, None = land on the target
    sway_compensation: bool = True
    heave_compensation: str = "all"          # one of HEAVE_COMPENSATION
    station_keeping: bool = True
    excitation: tuple = ()
    params_file: str | None = None
    controller: dict = field(default_factory=dict, compare=False)
    source: str = ""
    joints_from: str = "initial.joints"  # how the initial joints were set (for the report)
    choices: tuple = ()                  # the choices the thesis leaves open, as text
    sea_state: SeaState | None = None    # DESIGN §9; None = calm water
    hydrodynamics: str = "thesis"        # one of HYDRODYNAMICS
    mooring: str = "none"                # one of MOORING (DESIGN §9)
    wind: WindSpec | None = None         # DESIGN §9; None = still air
    current: CurrentSpec | None = None   # DESIGN §9; None = no current
    ballast: "BallastSpec | None" = None  # anti-heeling ballast; None = none
    containers: tuple = ()               # DESIGN §10: ContainerSpec, in the file's order
    job: tuple = ()                      # DESIGN §10: JobMove, in order
    rotator: "RotatorSpec | None" = None  # the spreader's yaw and its rotator; None = none
    berth_limits: BerthLimits = field(default_factory=BerthLimits)  # a moored run's limits (revolt_model.berth)

    def wind_field(self) -> WindField | None:
        """The seeded realisation of :attr:`wind`, or None in still air."""
        return None if self.wind is None else WindField.realise(self.wind)

    def wave_field(self, g: float) -> WaveField | None:
        """The seeded realisation of :attr:`sea_state` (``g``: m/s², the plant's gravity),
        or None in calm water."""
        return None if self.sea_state is None else WaveField.realise(self.sea_state, g=g)

    @property
    def expects_landing(self) -> bool:
        """Whether the run should end with the spreader on the container (its success test)."""
        return self.fsm_end == "WIRE_CONTROL" and self.wire_target_length is None

    def ship_wrench(self, t: float) -> np.ndarray:
        """World-frame [F; M] on the ship at sim time t (N, N m)."""
        w = np.zeros(6)
        for e in self.excitation:
            if e.on != "ship" or not (e.start <= t < e.start + e.duration):
                continue
            if e.kind == "sinusoid":
                w[e.axis] += e.amplitude * math.sin(2 * math.pi * (t - e.start) / e.period + e.phase)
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


def heave_compensation_value(v, where: str = "heave_compensation") -> str:
    """The :data:`HEAVE_COMPENSATION` value of ``v``: true -> ``all``, false -> ``none``, or
    one of the names.  :class:`ScenarioError` naming ``where`` otherwise."""
    if v is True or v is False:
        return "all" if v else "none"
    if isinstance(v, str) and v in HEAVE_COMPENSATION:
        return v
    raise ScenarioError(f"{where} must be true, false or one of {', '.join(HEAVE_COMPENSATION)}, got {v!r}")


class _Loader(_SAFE_LOADER):
    """The safe loader, reading ``1e6`` and ``3.15e8`` as numbers: YAML 1.1 (PyYAML) wants a dot
    in the mantissa and would give text, YAML 1.2 and JSON read them as floats."""


_Loader.add_implicit_resolver("tag:yaml.org,2002:float",
                              re.compile(r"^[-+]?[0-9][0-9_]*(\.[0-9_]*)?[eE][-+]?[0-9]+$"),
                              list("-+0123456789"))


def _read(path: Path) -> dict:
    """A scenario file's own YAML mapping (no ``base:`` resolved)."""
    try:
        d = yaml.load(path.read_text(), Loader=_Loader) or {}
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(d, dict):
        raise ScenarioError(f"{path}: top level must be a mapping")
    return d


def merge(base: dict, child: dict) -> dict:
    """``child`` over ``base``: a mapping in both merges key by key (recursively), anything else
    (a list, a value) replaces the base's; a ``None`` in the child removes the base's key."""
    out = copy.deepcopy(base)
    for k, v in child.items():
        if v is None and k in out:
            del out[k]
        elif isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _base_path(value, path: Path, chain: list[Path]) -> Path:
    """The file ``base: value`` of ``path`` names: a path (relative to ``path``'s folder) or a
    scenario name (a file of that folder, else a shipped scenario)."""
    where = " -> ".join(p.name for p in chain)
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(f"{path}: base: must be a scenario name or path, got {value!r} (chain {where})")
    p = Path(value)
    if p.suffix in (".yaml", ".yml") or len(p.parts) > 1:
        p = p if p.is_absolute() else path.parent / p
        if not p.exists():
            raise ScenarioError(f"{path}: base: file not found: {p} (chain {where})")
        return p
    for candidate in (path.parent / f"{value}.yaml", SCENARIO_DIR / f"{value}.yaml"):
        if candidate.exists():
            return candidate
    raise ScenarioError(f"{path}: base: unknown scenario {value!r} (chain {where}; known: {', '.join(scenario_names())})")


def _resolved(path: Path, chain: list[Path]) -> dict:
    d = _read(path)
    if "base" not in d:
        return d
    base_path = _base_path(d["base"], path, chain)
    if any(base_path.resolve() == p.resolve() for p in chain):
        names = " -> ".join(p.name for p in (*chain, base_path))
        raise ScenarioError(f"{chain[0]}: base: cycle {names}")
    base = _resolved(base_path, [*chain, base_path])
    base.pop("name", None)                   # a name is the file's own
    if base.get("params") is not None:       # relative to the file that says it
        base["params"] = str((base_path.parent / base["params"]).resolve())
    child = {k: v for k, v in d.items() if k != "base"}
    out = merge(base, child)
    return {"name": out.pop("name"), **out} if "name" in out else out


def base_chain(name_or_path) -> list[Path]:
    """The scenario's file and the files of its ``base:`` chain, the file first."""
    chain = [resolve(str(name_or_path))]
    while "base" in (d := _read(chain[-1])):
        nxt = _base_path(d["base"], chain[-1], chain)
        if any(nxt.resolve() == p.resolve() for p in chain):
            raise ScenarioError(f"{chain[0]}: base: cycle {' -> '.join(p.name for p in (*chain, nxt))}")
        chain.append(nxt)
    return chain


def scenario_document(name_or_path: str) -> tuple[Path, dict]:
    """The scenario file of a name or path and its YAML mapping with its ``base:`` chain
    resolved (:func:`merge`), unvalidated (:func:`load_scenario` validates)."""
    path = resolve(name_or_path)
    return path, _resolved(path, [path])


def _blocks_keys(cls) -> set:
    return set(cls.model_fields)


def _schema_keys() -> dict:
    """The key sets of the schema's blocks (see :data:`NESTED_KEYS`), built on first use."""
    from . import scenario_schema as schema
    return {"_TOP_KEYS": set(schema.ScenarioFile.model_fields) - {"base"},
            "NESTED_KEYS": {"initial": _blocks_keys(schema.Initial), "controller": _blocks_keys(schema.Controller),
                            "sea_state": _blocks_keys(schema.SeaStateBlock), "wind": _blocks_keys(schema.Wind),
                            "current": _blocks_keys(schema.Current),
                            "berth_limits": _blocks_keys(schema.BerthLimitsBlock)},
            "EXCITATION_KEYS": _blocks_keys(schema.Sinusoid) | _blocks_keys(schema.Pulse)}


#: ``_TOP_KEYS``: the top-level keys of a scenario file.  ``NESTED_KEYS``: the keys of the
#: mappings inside a scenario, for dotted overrides (``loading_sweep --set
#: controller.mode=thesis``): a block listed there may be set on a scenario whose file does
#: not have it, and a key it does not list is refused; a block not listed can only be
#: overridden where the file has the key.  ``EXCITATION_KEYS``: the keys of one ``excitation``
#: entry (``excitation.0.amplitude``).  Module attributes computed from the schema on first use.
_LAZY_KEYS: dict = {}


def _keys() -> dict:
    if not _LAZY_KEYS:
        _LAZY_KEYS.update(_schema_keys())
    return _LAZY_KEYS


def __getattr__(name: str):
    if name in ("_TOP_KEYS", "NESTED_KEYS", "EXCITATION_KEYS"):
        return _keys()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def apply_overrides(d: dict, overrides: dict, path="scenario") -> dict:
    """A copy of the scenario mapping ``d`` with each dotted key of ``overrides`` set
    (``duration``, ``controller.mode``, ``initial.wire_length``, ``excitation.0.amplitude``:
    an integer part indexes a list).  :class:`ScenarioError` naming the key for a key the
    scenario format does not have (an unknown top-level key, a key :data:`NESTED_KEYS` does
    not list, a list index out of range); the values are checked by :func:`load_scenario`."""
    keys = _keys()
    _TOP_KEYS, NESTED_KEYS, EXCITATION_KEYS = keys["_TOP_KEYS"], keys["NESTED_KEYS"], keys["EXCITATION_KEYS"]
    out = copy.deepcopy(d)
    for key, value in overrides.items():
        parts = str(key).split(".")
        if not all(parts):
            raise ScenarioError(f"{path}: override {key!r}: empty part in a dotted key")
        if parts[0] not in _TOP_KEYS:
            raise ScenarioError(f"{path}: unknown key {key!r} (known top-level keys: {', '.join(sorted(_TOP_KEYS))})")
        node, where = out, []
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            where.append(part)
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ScenarioError(f"{path}: unknown key {key!r}: {'.'.join(where[:-1])} has {len(node)} "
                                        f"entries, no {part!r}")
                part = int(part)
            elif not isinstance(node, dict):
                raise ScenarioError(f"{path}: unknown key {key!r}: {'.'.join(where[:-1])} is not a mapping")
            elif i >= 1:
                block = where[0]
                known = (NESTED_KEYS.get(block) if i == 1 else
                         EXCITATION_KEYS if block == "excitation" and i == 2 else None)
                if known is not None and part not in known:
                    raise ScenarioError(f"{path}: unknown key {key!r} (known in {'.'.join(where[:-1])}: "
                                        f"{', '.join(sorted(known))})")
                if known is None and part not in node:
                    raise ScenarioError(f"{path}: unknown key {key!r}: {'.'.join(where[:-1])} has no {part!r}")
            if last:
                node[part] = value
            else:
                if isinstance(node, dict) and node.get(part) is None:
                    if i == 0 and part in NESTED_KEYS:
                        node[part] = {}
                    else:
                        raise ScenarioError(f"{path}: unknown key {key!r}: the scenario has no {'.'.join(where)}")
                node = node[part]
    return out


def _plain(v):
    """``v`` with numpy scalars (a value set in code: a sweep's axis, an override) as the Python
    numbers they are, so the schema's strict number types take them."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v.item() if isinstance(v, np.generic) else v


def validated(d: dict, path) -> "schema.ScenarioFile":
    """``d`` checked against the schema; one :class:`ScenarioError`, each line
    ``FILE: field.path: reason``, otherwise."""
    from pydantic import ValidationError

    from . import scenario_schema as schema
    try:
        return schema.ScenarioFile.model_validate(_plain(d))
    except ValidationError as exc:
        raise ScenarioError("\n".join(f"{path}: {line}" for line in schema.error_lines(exc))) from None


def sea_state_value(block: "schema.SeaStateBlock | None", path, overrides: dict | None = None) -> SeaState | None:
    """The scenario's :class:`SeaState` (None: calm) from its validated ``sea_state`` block
    (None if absent) and the command line's ``overrides`` (keys of :data:`SEA_STATE_OVERRIDES`,
    None values ignored).  An override of a scenario without a sea state (or with spectrum
    ``none``) creates a JONSWAP block, which needs ``hs`` and ``tp``.  :class:`ScenarioError`
    naming the flags for a bad override."""
    base = None if block is None or block.spectrum == "none" else SeaState(**block.model_dump(exclude_none=True))
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    unknown = sorted(set(given) - set(SEA_STATE_OVERRIDES))
    if unknown:
        raise ScenarioError(f"sea-state overrides: unknown {', '.join(unknown)} (known: {', '.join(SEA_STATE_OVERRIDES)})")
    if not given:
        return base
    flags = "command line " + " ".join(f"--{k}" for k in given)
    if base is None:
        missing = [f"--{k}" for k in ("hs", "tp") if k not in given]
        if missing:
            raise ScenarioError(f"{flags}: {path} has no sea_state, so the override creates a JONSWAP sea "
                                f"and needs {' and '.join(missing)}")
        merged = dict(spectrum="jonswap", **given)
    else:
        merged = dict(base.as_mapping(), **given)
    try:
        return SeaState.from_mapping(merged, source=flags)
    except SeaStateError as exc:
        raise ScenarioError(str(exc)) from None


def _switch_block(v):
    """A ``ballast`` / ``rotator`` value: None for absent, false, ``none``; else true or the block."""
    return None if v is None or v is False or v == "none" else v


def _excitation(e) -> Excitation:
    if e.kind == "sinusoid":
        return Excitation("sinusoid", e.body, axis=_AXES[e.axis], amplitude=float(e.amplitude), period=float(e.period),
                          start=float(e.start), duration=math.inf if e.duration is None else float(e.duration),
                          phase=float(e.phase))
    return Excitation("pulse", e.body, force=tuple(map(float, e.force)), start=float(e.start),
                      duration=float(e.duration))


def load_scenario(name_or_path: str, *, target=None, duration=None, sway_compensation=None,
                  heave_compensation=None, sea_state: dict | None = None, overrides: dict | None = None,
                  check_database: bool = True) -> Scenario:
    """Load a scenario by name (``p2p``, ``integrated``, ...) or path, its ``base:`` chain
    resolved; CLI overrides win (``sea_state``: the ``--hs --tp --heading --seed`` values, see
    :func:`sea_state_value`).

    ``overrides``: dotted scenario keys and their values, set before validation
    (:func:`apply_overrides`; ``loading_sweep --set``).
    ``check_database``: read a ``cummins`` scenario's hydrodynamic database to check it (False:
    for a caller that has just checked it, loading the same file again).
    Raises :class:`ScenarioError` naming the file and the field's path for anything malformed.
    """
    path, d = scenario_document(name_or_path)
    if overrides:
        d = apply_overrides(d, overrides, path)
    if target is not None:
        tgt = tuple(float(x) for x in target)
        if len(tgt) != 3 or not all(math.isfinite(x) for x in tgt):
            raise ScenarioError(f"--target must be 3 finite numbers, got {target!r}")
        d = dict(d, target=list(tgt))
    if duration is not None:
        d = dict(d, duration=float(duration))
    m = validated(d, path)
    params_file = None
    if m.params is not None:
        params_file = str((path.parent / m.params).resolve())
        if not Path(params_file).exists():
            raise ScenarioError(f"{path}: params: file not found: {params_file}")
    sea = sea_state_value(m.sea_state, path, sea_state)
    wind = None if m.wind is None or m.wind.speed == 0.0 else WindSpec(**m.wind.model_dump())
    current = None if m.current is None or m.current.speed == 0.0 else CurrentSpec(**m.current.model_dump())
    hydrodynamics = m.hydrodynamics or ("thesis" if sea is None else "cummins")
    if sea is not None and hydrodynamics != "cummins":      # a command-line sea on a thesis file
        raise ScenarioError(f"{path}: hydrodynamics: thesis with a sea_state: Table 4's zero-frequency constants "
                            "cannot give a ship's response to waves (use cummins, DESIGN §9)")
    mooring = m.mooring or ("none" if sea is None else "quay")
    if m.berth_limits is not None and mooring != "quay":
        raise ScenarioError(f"{path}: berth_limits: needs the ship moored (mooring: quay), got mooring {mooring}")
    berth_limits = BerthLimits() if m.berth_limits is None else BerthLimits(**m.berth_limits.model_dump())
    if hydrodynamics == "cummins" and check_database:      # its database, read now: a missing or corrupt file stops the run here
        from revolt_model.hydro import HydroDataError, HydroDatabase
        try:
            HydroDatabase.load()
        except HydroDataError as exc:
            raise ScenarioError(f"{path}: hydrodynamics: cummins: {exc}") from None
    tgt = tuple(float(x) for x in m.target)
    wire = float(m.initial.wire_length)
    if m.initial.joints == AT_TIP_SETPOINT:
        joints = joints_at_tip_setpoint(tgt, wire, params_file, where=f"{path}: initial.joints")
        joints_from = AT_TIP_SETPOINT
    else:
        joints = tuple(float(v) for v in m.initial.joints)
        joints_from = "initial.joints"
    containers, job = containers_and_job(m.containers, m.job, path, params_file)
    ballast = _switch_block(m.ballast)
    if ballast is not None:
        ballast = BallastSpec() if ballast is True else BallastSpec(float(ballast.list_limit), ballast.pacing)
    rotator = _switch_block(m.rotator)
    if rotator is True:
        rotator = RotatorSpec(job[0].yaw, job[0].frame) if job else RotatorSpec()
    elif rotator is not None:
        rotator = RotatorSpec(math.radians(rotator.slot_yaw), rotator.frame)
    return Scenario(
        name=str(m.name if m.name is not None else path.stem),
        description=m.description,
        thesis=m.thesis,
        duration=float(m.duration),
        joints=joints,
        wire_length=wire,
        target=tgt,
        fsm_start=m.fsm_start,
        fsm_end=m.fsm_end,
        start_time=float(m.start_time),
        sway_time_max=None if m.sway_time_max is None else float(m.sway_time_max),
        wire_target_length=None if m.wire_target_length is None else float(m.wire_target_length),
        sway_compensation=m.sway_compensation if sway_compensation is None else sway_compensation,
        heave_compensation=heave_compensation_value(m.heave_compensation if heave_compensation is None
                                                    else heave_compensation),
        station_keeping=m.station_keeping,
        excitation=tuple(_excitation(e) for e in m.excitation or ()),
        params_file=params_file,
        controller=m.controller.model_dump(exclude_none=True) if m.controller is not None else {},
        source=str(path),
        joints_from=joints_from,
        choices=tuple(" ".join(c.split()) for c in m.choices or ()),
        sea_state=sea,
        hydrodynamics=hydrodynamics,
        mooring=mooring,
        wind=wind,
        current=current,
        ballast=ballast,
        containers=containers,
        job=job,
        rotator=rotator,
        berth_limits=berth_limits,
    )


# --- containers and the loading job (DESIGN §10) ----------------------------------------------


@dataclass(frozen=True)
class ContainerSpec:
    """One entry of ``containers:``."""
    id: str
    size: str          # one of CONTAINER_SIZES
    mass: float        # kg, gross
    position: tuple    # m, bottom-face centre in ``frame``
    yaw: float         # rad (the file says degrees)
    frame: str         # ship | world


@dataclass(frozen=True)
class JobMove:
    """One entry of ``job:``: move ``container`` to the bottom-face pose ``position``, ``yaw``."""
    container: str
    position: tuple    # m, in ``frame``
    yaw: float         # rad (the file says degrees)
    frame: str         # ship | world


# --- a validated scenario handed to the node processes ----------------------------------------

#: Marks a document of :func:`scenario_to_json` (and its layout's version).
SCENARIO_JSON_FORMAT = "loading_runs.Scenario/1"


def _dataclasses() -> dict:
    """The classes a :class:`Scenario` is made of, by name: all :func:`scenario_from_json` builds."""
    return {c.__name__: c for c in (Scenario, Excitation, BallastSpec, RotatorSpec, ContainerSpec, JobMove,
                                     SeaState, WindSpec, CurrentSpec, BerthLimits)}


def _encode(v):
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        if type(v).__name__ not in _dataclasses():
            raise TypeError(f"scenario_to_json: {type(v).__name__} is not part of a Scenario")
        return {"__dataclass__": type(v).__name__,
                "fields": {f.name: _encode(getattr(v, f.name)) for f in dataclasses.fields(v)}}
    if isinstance(v, tuple):
        return {"__tuple__": [_encode(x) for x in v]}
    if isinstance(v, list):
        return [_encode(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _encode(x) for k, x in v.items()}
    if isinstance(v, np.generic):
        return v.item()
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    raise TypeError(f"scenario_to_json: cannot write a {type(v).__name__} ({v!r})")


def _decode(v, classes: dict):
    if isinstance(v, list):
        return [_decode(x, classes) for x in v]
    if isinstance(v, dict):
        if "__tuple__" in v:
            return tuple(_decode(x, classes) for x in v["__tuple__"])
        if "__dataclass__" in v:
            cls = classes.get(v["__dataclass__"])
            if cls is None:
                raise ScenarioError(f"validated scenario: unknown block type {v['__dataclass__']!r}")
            return cls(**{k: _decode(x, classes) for k, x in v["fields"].items()})
        return {k: _decode(x, classes) for k, x in v.items()}
    return v


def scenario_to_json(scenario: Scenario) -> str:
    """``scenario`` (validated by :func:`load_scenario`) as a JSON document that
    :func:`scenario_from_json` turns back into an equal :class:`Scenario` without the schema:
    ``loading_run`` writes it into the run's folder so that its node processes do not each
    import pydantic and validate the file again.  Plain data (tuples, floats to the last bit,
    ``inf``), no code."""
    return json.dumps({"format": SCENARIO_JSON_FORMAT, "scenario": _encode(scenario)}, indent=1) + "\n"


def scenario_from_json(text: str, source: str = "validated scenario") -> Scenario:
    """The :class:`Scenario` of a :func:`scenario_to_json` document (``source`` names it in an
    error).  Builds only the scenario's own classes; :class:`ScenarioError` for anything else."""
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise ScenarioError(f"{source}: not JSON: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != SCENARIO_JSON_FORMAT:
        raise ScenarioError(f"{source}: format: not a validated scenario of this version "
                            f"(expected {SCENARIO_JSON_FORMAT!r}, got {doc.get('format') if isinstance(doc, dict) else doc!r})")
    try:
        out = _decode(doc.get("scenario"), _dataclasses())
    except TypeError as exc:
        raise ScenarioError(f"{source}: scenario: {exc}") from None
    if not isinstance(out, Scenario):
        raise ScenarioError(f"{source}: scenario: not a Scenario")
    return out


def node_scenario(name_or_path: str, validated_file: str = "", **overrides) -> Scenario:
    """A node's scenario: the launcher's validated copy ``validated_file`` (the node's
    ``scenario_json`` parameter, :func:`scenario_to_json`) when it has one, else
    ``name_or_path`` loaded and validated (:func:`load_scenario` with ``overrides``): a node
    started by hand."""
    if validated_file:
        try:
            text = Path(validated_file).read_text()
        except OSError as exc:
            raise ScenarioError(f"scenario_json: cannot read {validated_file}: {exc.strerror or exc}") from None
        return scenario_from_json(text, source=validated_file)
    return load_scenario(name_or_path, **overrides)


def _pose4(v) -> tuple[tuple, float]:
    x, y, z, yaw_deg = (float(a) for a in v)
    return (x, y, z), math.radians(yaw_deg)


def containers_and_job(containers, job, path, params_file=None) -> tuple[tuple, tuple]:
    """``(ContainerSpec, ...), (JobMove, ...)`` of a scenario's validated ``containers`` and
    ``job`` blocks (:class:`~loading_runs.scenario_schema.Container`,
    :class:`~loading_runs.scenario_schema.Move`; None: absent), checked against the plant before
    anything moves; one :class:`ScenarioError` naming the file, the key and the item index
    otherwise.  (The schema has checked the types, the ids' uniqueness and that every move
    names a container.)

    The checks use the ship at its design floating pose η0 = [0, 0, T_deck, 0, 0, 0] (as
    :func:`joints_at_tip_setpoint`), the plant parameters of ``params_file`` (model.yaml
    ``containers``: sizes, the safe working load, the support tolerances) and the crane's
    horizontal reach from its slew axis, L1 + L2 (eq. 58's outer bound, reached with the boom
    and the jib level; :mod:`control_common.inverse_kinematics`).
    The job is played through in order on a copy of the yard: a move's pick-up and
    destination are checked against where every container is when that move comes."""
    if not containers and not job:
        return (), ()
    from control_common.inverse_kinematics import world_to_body

    from revolt_model import load_params
    from revolt_model.containers import ContainerError, ContainerYard

    p = load_params(params_file)
    cp = p.containers
    eta0 = np.array([0.0, 0.0, p.ship.deck_height, 0.0, 0.0, 0.0])
    specs = []
    for i, c in enumerate(containers or ()):
        mass = cp.default_mass if c.mass is None else float(c.mass)
        if mass > cp.max_gross_mass_20ft:
            raise ScenarioError(f"{path}: containers[{i}]: 'mass' {mass:g} kg is above the {c.size} container's "
                                f"maximum gross mass {cp.max_gross_mass_20ft:g} kg (ISO 668)")
        position, yaw = _pose4(c.pose)
        specs.append(ContainerSpec(c.id, c.size, mass, position, yaw, c.frame))
    yard = ContainerYard.from_poses(p, [(s.id, s.mass, s.frame, (*s.position, s.yaw)) for s in specs])
    for i, s in enumerate(specs):
        where = f"{path}: containers[{i}] ({s.id})"
        _, pose = yard.pose_in_frame(s.id)
        others = yard.occupants(s.frame, (*s.position, s.yaw), eta0, exclude=[x.id for x in specs[i:]])
        if others:          # named at the later of the two
            raise ScenarioError(f"{where}: 'pose' overlaps container(s) {', '.join(others)}")
        if yard.on_top_of(s.id) is None and yard.support_of_slot(s.frame, pose, eta0, exclude=(s.id,)) is None:
            raise ScenarioError(f"{where}: 'pose' {_pose_text(s.position, s.yaw)} ({s.frame}) is not on a support: "
                                f"no deck, quay or container top within {100 * cp.support_tolerance:g} cm under it")

    def reach(world_point, what, where):
        b = world_to_body(world_point, eta0)
        rho = math.hypot(b[0], b[1])          # m, horizontal distance from the slew axis (body z through the origin)
        if rho > reach_max:
            raise ScenarioError(f"{where}: {what} is out of the crane's reach: {rho:.3f} m from its slew axis "
                                f"(horizontally) > its maximum reach L1 + L2 = {reach_max:.3f} m")

    reach_max = p.crane.L1 + p.crane.L2       # m, eq. 58's outer bound (inverse_kinematics' r_max)
    moves = []
    for i, m in enumerate(job or ()):
        cid, frame = m.container, m.frame
        spec = next(s for s in specs if s.id == cid)
        where = f"{path}: job[{i}] ({cid})"
        if spec.mass > cp.safe_working_load:
            raise ScenarioError(f"{where}: container {cid} is overweight: {spec.mass:g} kg > the crane's safe working "
                                f"load {cp.safe_working_load:g} kg (model.yaml containers.safe_working_load)")
        position, yaw = _pose4(m.to)
        reach(yard.top_centre(cid, eta0)[0], "its pick-up", where)
        top = np.array(position) + np.array([0.0, 0.0, cp.height_20ft])
        if frame == "ship":
            top = eta0[0:3] + top                      # η0 has no rotation
        reach(top, f"'to' {_pose_text(position, yaw)} ({frame})", where)
        try:
            yard.attach(cid, 0.0)
        except ContainerError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
        others = yard.occupants(frame, (*position, yaw), eta0, exclude=(cid,))
        if others:
            raise ScenarioError(f"{where}: 'to' {_pose_text(position, yaw)} ({frame}) is occupied by container(s) "
                                f"{', '.join(others)}")
        if yard.support_of_slot(frame, (*position, yaw), eta0, exclude=(cid,)) is None:
            raise ScenarioError(f"{where}: 'to' {_pose_text(position, yaw)} ({frame}) is not supported: no deck, "
                                f"quay or container top within {100 * cp.support_tolerance:g} cm under it (floating)")
        yard.set_down(cid, frame, (*position, yaw))
        moves.append(JobMove(cid, position, yaw, frame))
    return tuple(specs), tuple(moves)


def _pose_text(position, yaw) -> str:
    return f"[{', '.join(f'{v:g}' for v in position)}, {math.degrees(yaw):g} deg]"


def joints_at_tip_setpoint(target, wire_length: float, params_file: str | None = None, *,
                           where: str = "initial.joints") -> tuple:
    """Joint angles (rad) that put the tip on its setpoint above ``target`` (world, m) with
    the ship at its static equilibrium for that pose and ``wire_length`` m of wire out."""
    from crane_control_node.config import load_crane_control_params
    from control_common.transport import ik_at_static_heel
    from control_common.inverse_kinematics import UnreachableTarget, tip_setpoint_above

    from revolt_model import load_params

    p = load_params(params_file).replace(container__top_centre=tuple(target))
    cp = load_crane_control_params()
    tip_sp = tip_setpoint_above(np.asarray(target, float), cp.setpoint.tip_clearance)
    eta = np.array([0.0, 0.0, p.ship.deck_height, 0.0, 0.0, 0.0])
    try:
        q = ik_at_static_heel(p, tip_sp, eta, wire_length, iterations=int(cp.transport.heel_iterations))
    except UnreachableTarget as exc:
        raise ScenarioError(f"{where}: {AT_TIP_SETPOINT}: {exc}") from None
    return tuple(float(v) for v in q)


def sea_state_overrides(args) -> dict:
    """The ``--hs --tp --heading --seed`` values of a command line (:func:`add_sea_state_arguments`)
    that were given, by :data:`SEA_STATE_OVERRIDES` key."""
    return {k: getattr(args, k) for k in SEA_STATE_OVERRIDES if getattr(args, k, None) is not None}


def scenario_from_args(args) -> Scenario:
    """The scenario of a command line with ``--scenario``, ``--target``, ``--duration``,
    ``--no-sway-comp``, ``--no-heave-comp``, ``--heave-comp`` and ``--hs --tp --heading --seed``
    (``loading_run``, ``closed_loop``; :func:`add_switch_arguments`, :func:`add_sea_state_arguments`)."""
    heave = "none" if args.no_heave_comp else getattr(args, "heave_comp", None)
    return load_scenario(args.scenario, target=args.target, duration=args.duration,
                         sway_compensation=False if args.no_sway_comp else None, heave_compensation=heave,
                         sea_state=sea_state_overrides(args))


def command_line_document(name_or_path: str, args) -> tuple[Path, dict]:
    """The resolved mapping of a scenario (:func:`scenario_document`) with a command line's
    overrides written in as its keys (``--target``, ``--duration``, the switches, ``--hs --tp
    --heading --seed``, ``loading_run --controller``), validated: what ``loading_run
    --show-scenario`` prints."""
    path, d = scenario_document(name_or_path)
    d = copy.deepcopy(d)
    if getattr(args, "target", None) is not None:
        d["target"] = [float(x) for x in args.target]
    if getattr(args, "duration", None) is not None:
        d["duration"] = float(args.duration)
    if getattr(args, "no_sway_comp", False):
        d["sway_compensation"] = False
    heave = "none" if getattr(args, "no_heave_comp", False) else getattr(args, "heave_comp", None)
    if heave is not None:
        d["heave_compensation"] = {"all": True, "none": False}.get(heave, heave)
    given = sea_state_overrides(args)
    if given:
        sea_state_value(validated(d, path).sea_state, path, given)     # the run's errors for a bad override
        sea = d.get("sea_state") or {}
        if sea.get("spectrum", "none") == "none":
            sea = {"spectrum": "jonswap"}
        d["sea_state"] = dict(sea, **given)
    if getattr(args, "controller", None) is not None:
        d["controller"] = dict(d.get("controller") or {}, mode=args.controller)
    validated(d, path)
    return path, d


class _Dumper(yaml.SafeDumper):
    """Scenario YAML as a person writes it: numbers lists in one line, long texts folded."""


def _represent_list(dumper, data):
    flow = len(data) <= 8 and all(isinstance(v, (int, float)) or isinstance(v, str) and len(v) < 20 for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_str(dumper, data):
    style = ">" if len(data) > 80 else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", data, style=style)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(str, _represent_str)


def document_yaml(d: dict) -> str:
    """A scenario mapping as YAML text (keys in the file's order); :func:`_read` of it is ``d``."""
    return yaml.dump(d, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def describe_line(description: str, width: int = 96) -> str:
    """The first sentence of a scenario's ``description`` on one line (cut to ``width``)."""
    text = " ".join(str(description).split())
    cut = text.find(". ")
    text = text if cut < 0 else text[:cut + 1]
    return text if len(text) <= width else text[:width - 1].rstrip() + "…"


def scenario_listing() -> str:
    """``loading_run --list-scenarios``: every shipped scenario's name and a line of its description."""
    rows = []
    for name in scenario_names():
        try:
            _, d = scenario_document(name)
            line = describe_line(d.get("description", "")) or "(no description)"
        except ScenarioError as exc:
            line = f"(invalid: {exc})"
        rows.append((name, line))
    w = max(len(n) for n, _ in rows)
    return "\n".join(f"{n:<{w}}  {line}" for n, line in rows)


def add_sea_state_arguments(ap) -> None:
    """``--hs --tp --heading --seed`` of ``loading_run`` and ``closed_loop`` (one description):
    they override the scenario's ``sea_state`` (DESIGN §9)."""
    g = ap.add_argument_group("sea state (override the scenario's sea_state; a scenario without one gets a "
                              "JONSWAP sea, which needs --hs and --tp)")
    g.add_argument("--hs", type=float, default=None, metavar="M", help="significant wave height (m; regular: H = 2a)")
    g.add_argument("--tp", type=float, default=None, metavar="S", help="peak period (s; regular: the period)")
    g.add_argument("--heading", type=float, default=None, metavar="DEG",
                   help="direction the waves travel towards (deg, world, from +x counter-clockwise)")
    g.add_argument("--seed", type=int, default=None, metavar="N", help="seed of the realisation (int >= 0)")


def add_switch_arguments(ap) -> None:
    """The compensation switches of ``loading_run`` and ``closed_loop`` (one description)."""
    ap.add_argument("--no-sway-comp", action="store_true",
                    help="no sway damping in any state: the crane's sway term is zero during the transport, "
                         "sway compensation and the lowering (station keeping and the ship feed-forward stay)")
    heave = ap.add_mutually_exclusive_group()
    heave.add_argument("--no-heave-comp", action="store_true",
                       help="no heave compensation at all (= --heave-comp none): the winch ignores the tip's rise "
                            "and the crane does not cancel the ship's vertical motion at the tip")
    heave.add_argument("--heave-comp", choices=HEAVE_COMPENSATION, default=None,
                       help="which side compensates heave: all (default), crane (the crane's vertical ship "
                            "feed-forward only), winch (the winch's tip-rise reference and its rate feed-forward "
                            "only), none")
