"""The scenario file's schema: typed models of every block of ``loading_runs/scenarios/*.yaml``.

One description of the keys (DESIGN §9, §10): their types, units, defaults and limits.  The
loader (:mod:`loading_runs.scenario`) validates a file with :class:`ScenarioFile`, the JSON
Schema (``docs/scenario.schema.json``) and the reference page (``docs/scenarios.md``) are
generated from it::

    python -m loading_runs.scenario_schema --write     # rewrite both files
    python -m loading_runs.scenario_schema --check     # exit 1 if either is out of date

An editor with the YAML language server (VS Code's YAML extension, neovim's yamlls) completes
and checks a scenario against the schema when the file's first line is::

    # yaml-language-server: $schema=../../docs/scenario.schema.json

Units are those of the file (degrees where it says deg; the loader turns them into radians).
Checks that need the plant's parameters (a container on a support, within the crane's reach,
under its safe working load) are :func:`loading_runs.scenario.containers_and_job`'s.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import types
import typing
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, model_validator
from pydantic.fields import FieldInfo

from revolt_model.berth import BerthLimits
from revolt_model.simulation import HYDRODYNAMICS, MOORING
from revolt_model.waves import COMPONENTS_MAX, GRAVITY, SEED_MAX, SPECTRA, TP_MAX, TP_MIN, SeaState
from revolt_model.wind import GUSTS, CurrentSpec, WindSpec

# the enumerations, kept where code without pydantic reads them too
from .scenario_names import (AT_TIP_SETPOINT, AXES, BALLAST_PACING, CONTAINER_SIZES, CONTROLLER_KEYS,  # noqa: F401
                             FRAMES, FSM_END_STATES, FSM_START_STATES, HEAVE_COMPENSATION)

REPO = Path(__file__).resolve().parent.parent
SCHEMA_FILE = REPO / "docs" / "scenario.schema.json"
REFERENCE_FILE = REPO / "docs" / "scenarios.md"


class FieldError(ValueError):
    """A cross-field check's failure, at ``loc`` (a path from the file's top, e.g.
    ``("job", 1, "container")``); :func:`error_lines` reports it there."""

    def __init__(self, loc: tuple, message: str):
        super().__init__(message)
        self.loc, self.message = tuple(loc), message


# --- field types --------------------------------------------------------------------------

#: A finite number (an int is fine; a bool or a text is not).
Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Int = Annotated[int, Field(strict=True)]
Bool = Annotated[bool, Field(strict=True)]
#: A positive limit; ``.inf`` for none.
PosOrInf = Annotated[float, Field(strict=True, allow_inf_nan=True, gt=0)]
Vec3 = Annotated[list[Num], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[Num], Field(min_length=4, max_length=4)]

# --- upper bounds: what a run can build and finish -------------------------------------------

#: s, the longest run (``duration``, ``start_time``): a bag grows ~45 KiB a simulated second
#: (integrated: 1.8 MiB for 41.5 s) and the summary keeps every tick's series, so a day is
#: ~3.8 GiB of bag and 4.3 million ticks; the 3-hour short-term sea state of offshore practice
#: fits eight times, a loading job takes minutes.
DURATION_MAX = 86_400.0
#: The most containers: the load-time checks are pairwise (each box against every other, on
#: its support and for overlaps), 1000 boxes took 6.6 s to load on this 2-core machine and the
#: time grows as the square (10^4: ~11 min); ReVolt's deck (56.8 × 14.5 m) holds ~55 20 ft
#: footprints a tier, so 500 is a deck and a quay stacked several high.
CONTAINERS_MAX = 500
#: The most moves in a job: a move of job_unload_3 takes ~190 s of sim time (its three ~560 s,
#: docs/job.md), so ~450 fill :data:`DURATION_MAX`; more could never run.
MOVES_MAX = 500
#: The most excitation entries: every tick sums them in Python (~1 µs each), so 100 cost
#: ~0.1 ms a tick, about the plant's own tick.
EXCITATIONS_MAX = 100
#: The bound of each list field, for its error (``containers: at most 500 entries``).
LIST_MAX = {"containers": CONTAINERS_MAX, "job": MOVES_MAX, "excitation": EXCITATIONS_MAX}


def F(default: Any = ..., description: str = "", unit: str | None = None, **kw) -> Any:
    """A field with its one-line ``description`` and its ``unit`` (``x-unit`` in the JSON Schema)."""
    extra = {"x-unit": unit} if unit else None
    return Field(default, description=description, json_schema_extra=extra, **kw)


def _defaults(cls) -> dict:
    """The defaults of a plant dataclass (:class:`SeaState`, :class:`WindSpec`): one source."""
    return {f.name: f.default for f in dataclasses.fields(cls)}


_SEA, _WIND, _CURRENT = _defaults(SeaState), _defaults(WindSpec), _defaults(CurrentSpec)


_BERTH = {f.name: f.default for f in dataclasses.fields(BerthLimits)}


class Block(BaseModel):
    """A mapping of the scenario file: an unknown key is an error."""
    model_config = ConfigDict(extra="forbid", frozen=True)


def _by_type(tags: dict):
    """A union's discriminator by the Python type of the input (``{type: tag}``, checked in
    order), so an error names the branch the value is meant for, not every branch."""
    def pick(v):
        for typ, tag in tags.items():
            if isinstance(v, typ):
                return tag
        return next(reversed(tags.values()))
    return Discriminator(pick)


# --- blocks ---------------------------------------------------------------------------------

class Initial(Block):
    """The run's initial crane pose and wire."""
    joints: Annotated[Union[Annotated[Literal["at_tip_setpoint"], Tag("<name>")], Annotated[Vec3, Tag("<numbers>")]],
                      _by_type({str: "<name>", object: "<numbers>"})] = F(
        description="[slew, luff, knuckle] joint angles, or at_tip_setpoint: the IK of the tip setpoint above "
                    "the target at the ship's static heel for that pose", unit="rad")
    wire_length: Num = F(description="unstretched hoist wire out at the start", unit="m", gt=0)


class Controller(Block):
    """Choices of the controller nodes."""
    mode: Literal[CONTROLLER_KEYS["mode"]] | None = F(None, "controller mode (default improved)")
    p2p_table: Literal[CONTROLLER_KEYS["p2p_table"]] | None = F(None, "the thesis' point-to-point gain table (default table8)")
    transport_path: Literal[CONTROLLER_KEYS["transport_path"]] | None = F(
        None, "transport path: joint-space or a straight world line (default: the mode's transport.path)")


class Sinusoid(Block):
    """A sinusoidal wrench on the ship: amplitude sin(2π (t − start)/period + phase) while active."""
    kind: Literal["sinusoid"] = F(description="excitation kind")
    body: Literal["ship"] = F(description="the body it acts on (a sinusoid acts on the ship)")
    axis: Literal[AXES] = F(description="world axis of the force (x, y, z) or moment (roll, pitch, yaw)")
    amplitude: Num = F(description="force (x, y, z) or moment (roll, pitch, yaw) amplitude", unit="N or N m")
    period: Num = F(description="period", unit="s", gt=0)
    start: Num = F(0.0, "time it switches on", unit="s")
    duration: Num | None = F(None, "time it stays on (absent: for ever)", unit="s", gt=0)
    phase: Num = F(0.0, "phase at start", unit="rad")


class Pulse(Block):
    """A constant world force on the ship or the spreader over [start, start + duration)."""
    kind: Literal["pulse"] = F(description="excitation kind")
    body: Literal["ship", "spreader"] = F(description="the body it acts on")
    force: Vec3 = F(description="force, world frame", unit="N")
    start: Num = F(0.0, "time it switches on", unit="s")
    duration: Num = F(description="time it stays on", unit="s", gt=0)


Excitation = Annotated[Union[Sinusoid, Pulse], Field(discriminator="kind")]


#: The steepest wave there is, H/λ (Michell 1893, the Stokes limit 0.142)
BREAKING_STEEPNESS = 1.0 / 7.0


class SeaStateBlock(Block):
    """DESIGN §9's sea state (:class:`revolt_model.waves.SeaState`); spectrum none = calm water."""
    spectrum: Literal[SPECTRA] = F(description="wave spectrum (regular: one regular wave)")
    hs: Num | None = F(None, "significant wave height 4√m0 (regular: the wave height H = 2a); needed unless "
                       "spectrum is none", unit="m", ge=0)
    tp: Num | None = F(None, "peak period (regular: the period); needed unless spectrum is none; at most the "
                       "hull's BEM data's longest period", unit="s", ge=TP_MIN, le=TP_MAX)
    gamma: Num = F(_SEA["gamma"], "JONSWAP peak enhancement γ (ignored by the others)", ge=1)
    heading: Num = F(_SEA["heading"], "direction the waves travel towards, world, from +x counter-clockwise",
                     unit="deg")
    spreading: Num = F(_SEA["spreading"], "cos-2s spreading exponent s; 0 = long-crested (regular: must be 0)", ge=0)
    components: Int = F(_SEA["components"], "number of wave components (each costs ~50 ns of every plant tick)", ge=1,
                        le=COMPONENTS_MAX)
    seed: Int = F(_SEA["seed"], "seed of every random draw of the realisation (a ROS 2 int64 parameter)", ge=0,
                  le=SEED_MAX)
    depth: Num | None = F(None, "water depth (absent: deep water)", unit="m", gt=0)

    @model_validator(mode="after")
    def _needs(self):
        if self.spectrum != "none":
            for key in ("hs", "tp"):
                if getattr(self, key) is None:
                    raise FieldError((key,), f"is missing (a {self.spectrum} sea needs hs and tp)")
        if self.spectrum == "regular" and self.spreading != 0.0:
            raise FieldError(("spreading",), f"must be 0 for a regular wave, got {self.spreading!r}")
        if self.spectrum != "none":
            # no wave is steeper than the breaking limit H/λ = 1/7 (Michell 1893): hs over the
            # deep-water wavelength of tp, λ = g tp² / 2π, beyond it is no sea (Hs 30 m at Tp 7 s: 0.39)
            wavelength = GRAVITY * self.tp * self.tp / (2.0 * math.pi)     # inf for a huge tp, no overflow
            if self.hs / wavelength > BREAKING_STEEPNESS:
                raise FieldError(("hs",), f"{self.hs!r} m at tp {self.tp!r} s is steeper than breaking waves "
                                          f"(hs/λ = {self.hs / wavelength:.3f} > 1/7, λ = {wavelength:.1f} m the "
                                          f"deep-water wavelength of tp); no sea has it")
        return self


class Wind(Block):
    """DESIGN §9's wind (:class:`revolt_model.wind.WindSpec`); speed 0 = still air."""
    speed: Num = F(_WIND["speed"], "U0, the 1-hour mean wind speed at 10 m", unit="m/s", ge=0)
    direction: Num = F(_WIND["direction"], "direction the wind blows towards, world, from +x counter-clockwise",
                       unit="deg")
    gusts: Literal[GUSTS] = F(_WIND["gusts"], "gust model: none (steady) or norsok (Frøya spectrum, NORSOK N-003)")
    seed: Int = F(_WIND["seed"], "seed of the gust realisation", ge=0, le=SEED_MAX)   # as the sea's


class Current(Block):
    """DESIGN §9's uniform current (:class:`revolt_model.wind.CurrentSpec`); speed 0 = none."""
    speed: Num = F(_CURRENT["speed"], "current speed", unit="m/s", ge=0)
    direction: Num = F(_CURRENT["direction"], "direction the current flows towards, world, from +x "
                       "counter-clockwise", unit="deg")


class BerthLimitsBlock(Block):
    """What the berth allows a moored run (:class:`revolt_model.berth.BerthLimits`, whose defaults
    and sources apply to a key left out); a run beyond them fails at the berth, not the crane."""
    line_utilisation: PosOrInf = F(_BERTH["line_utilisation"], "a mooring line's tension over its MBL at most "
                                   "(0.5: OCIMF's working load limit)", unit="-")
    fender_gap: PosOrInf = F(_BERTH["fender_gap"], "the hull off a fender at most", unit="m")
    surge: PosOrInf = F(_BERTH["surge"], "surge, peak-to-peak (PIANC 1995, container ships)", unit="m")
    sway: PosOrInf = F(_BERTH["sway"], "sway, zero-to-peak (PIANC 1995)", unit="m")
    heave: PosOrInf = F(_BERTH["heave"], "heave, peak-to-peak (PIANC 1995)", unit="m")
    roll: PosOrInf = F(_BERTH["roll"], "roll, peak-to-peak (PIANC 1995)", unit="deg")
    pitch: PosOrInf = F(_BERTH["pitch"], "pitch, peak-to-peak (PIANC 1995)", unit="deg")
    yaw: PosOrInf = F(_BERTH["yaw"], "yaw, peak-to-peak (PIANC 1995)", unit="deg")


class Ballast(Block):
    """The anti-heeling tanks (model.yaml ``ballast``, ballast_node) keep the list within a limit."""
    list_limit: Num = F(5.0, "list the job must stay within (Sellars et al. 1997: crane operations stop beyond 5 deg)",
                        unit="deg", gt=0, lt=45)
    pacing: Literal[BALLAST_PACING] = F(
        "auto", "auto: the crane's transport is slowed to what the pump can follow; none: the thesis' pace")


class Rotator(Block):
    """The slot yaw the spreader rotator turns the load onto (outside a job)."""
    slot_yaw: Num = F(0.0, "the slot's yaw", unit="deg")
    frame: Literal[FRAMES] = F("world", "frame of the slot yaw (a ship slot turns with the ship)")


class Container(Block):
    """A container in the world at the start (DESIGN §10)."""
    id: str = F(description="its name, unique in the scenario", min_length=1)
    size: Literal[CONTAINER_SIZES] = F("20ft", "ISO size (20ft: 6.058 × 2.438 × 2.591 m)")
    mass: Num | None = F(None, "gross mass (absent: model.yaml containers.default_mass)", unit="kg", gt=0)
    pose: Vec4 = F(description="bottom-face centre x, y, z (m) and yaw (deg) in frame", unit="m, m, m, deg")
    frame: Literal[FRAMES] = F(description="ship: a point of the ship's body (moves with it); world: fixed")


class Move(Block):
    """A move of the loading job: pick up a container, set it down at a pose (DESIGN §10)."""
    container: str = F(description="id of the container to move (one of containers)")
    to: Vec4 = F(description="destination bottom-face centre x, y, z (m) and yaw (deg) in frame", unit="m, m, m, deg")
    frame: Literal[FRAMES] = F(description="ship: a deck slot (moves with the ship); world: fixed")




def _switch_or(block):
    """``true``, ``false``, ``none`` or a ``block`` mapping."""
    return Annotated[Union[Annotated[Bool, Tag("<switch>")], Annotated[Literal["none"], Tag("<none>")],
                           Annotated[block, Tag("<block>")]],
                     _by_type({bool: "<switch>", str: "<none>", object: "<block>"})]


HeaveSwitch = Annotated[Union[Annotated[Bool, Tag("<switch>")], Annotated[Literal[HEAVE_COMPENSATION], Tag("<name>")]],
                        _by_type({bool: "<switch>", object: "<name>"})]


class ScenarioFile(Block):
    """A scenario: initial conditions, target, excitation, environment, cargo and switches of one run."""
    base: str | None = F(None, "a scenario (name or path relative to this file) whose blocks this file overrides "
                               "(mappings merge key by key, lists and values replace)")
    name: str | None = F(None, "the scenario's name (default: the file's stem)")
    description: str = F("", "what the run sets up (loading_run --list-scenarios prints its first line)")
    thesis: str = F("", "the thesis section or figure the run reproduces")
    duration: Num = F(description="simulated time limit", unit="s", gt=0, le=DURATION_MAX)
    initial: Initial = F(description="the crane's initial pose and wire")
    target: Vec3 = F(description="container top centre, world frame", unit="m")
    fsm_start: Literal[FSM_START_STATES] = F("CRANE_TRANSPORT", "the FSM state the run starts in (after start_time)")
    fsm_end: Literal[FSM_END_STATES] = F("WIRE_CONTROL", "the last phase: leaving it the FSM goes to STANDBY")
    start_time: Num = F(0.0, "the FSM stays in STANDBY (crane and winch still) until this sim time", unit="s", ge=0,
                        le=DURATION_MAX)
    sway_time_max: Annotated[float, Field(strict=True)] | None = F(
        None, "time in SWAY_COMPENSATION before wire control; .inf: for the whole run (absent: fsm.yaml's t_max)",
        unit="s", gt=0)
    wire_target_length: Num | None = F(None, "wire control lowers to this unstretched length instead of landing",
                                       unit="m", gt=0)
    sway_compensation: Bool = F(True, "false: no sway damping in any state (--no-sway-comp)")
    heave_compensation: HeaveSwitch = F(True, "which side cancels the ship's heave at the tip: true (= all), crane, "
                                              "winch, false (= none)")
    station_keeping: Bool = F(True, "false: crane-tip station keeping off in every state (joints still)")
    excitation: list[Excitation] | None = F(None, "external wrenches: sinusoids on the ship, pulses on the ship or "
                                                  "the spreader", max_length=EXCITATIONS_MAX)
    params: str | None = F(None, "model-parameter override file, relative to the scenario file")
    choices: list[str] | None = F(None, "choices the thesis leaves open and why (printed in the report)")
    controller: Controller | None = F(None, "controller node choices")
    sea_state: SeaStateBlock | None = F(None, "DESIGN §9 sea state (absent: calm water)")
    wind: Wind | None = F(None, "DESIGN §9 wind (absent: still air)")
    current: Current | None = F(None, "DESIGN §9 current (absent: none)")
    hydrodynamics: Literal[HYDRODYNAMICS] = F(
        None, "thesis: Table 4's constant added mass and damping; cummins: A(∞) and fluid memory "
              "(default: cummins with a sea state, else thesis)")
    mooring: Literal[MOORING] = F(None, "quay: lines and fenders at the quay; none (default: quay with a sea state, "
                                        "else none)")
    berth_limits: BerthLimitsBlock | None = F(None, "a moored run's berth limits (needs mooring: quay; absent: "
                                               "revolt_model.berth's defaults)")
    ballast: _switch_or(Ballast) | None = F(None, "anti-heeling ballast: true, false/none or {list_limit, pacing}")
    rotator: _switch_or(Rotator) | None = F(
        None, "the spreader's yaw and its rotator: true (the first move's yaw), false/none or {slot_yaw, frame}")
    containers: list[Container] | None = F(None, "DESIGN §10: every container in the world at the start, in order",
                                           max_length=CONTAINERS_MAX)
    job: list[Move] | None = F(None, "DESIGN §10: the moves, in order", max_length=MOVES_MAX)

    @model_validator(mode="after")
    def _cross_field(self):
        start = FSM_END_STATES.index(self.fsm_start) if self.fsm_start in FSM_END_STATES else 0
        if FSM_END_STATES.index(self.fsm_end) < start:
            raise FieldError(("fsm_end",), f"{self.fsm_end} comes before fsm_start {self.fsm_start}")
        if self.sway_time_max is not None and math.isnan(self.sway_time_max):
            raise FieldError(("sway_time_max",), "must be a number > 0 or .inf, got nan")
        sea = self.sea_state is not None and self.sea_state.spectrum != "none"
        if sea and self.hydrodynamics == "thesis":
            raise FieldError(("hydrodynamics",), "thesis with a sea_state: Table 4's zero-frequency constants "
                                                 "cannot give a ship's response to waves (use cummins, DESIGN §9)")
        ids = [c.id for c in self.containers or ()]
        for i, cid in enumerate(ids):
            if cid in ids[:i]:
                raise FieldError(("containers", i, "id"), f"{cid!r} is used twice (also containers[{ids.index(cid)}])")
        for i, m in enumerate(self.job or ()):
            if m.container not in ids:
                raise FieldError(("job", i, "container"), f"{m.container!r} is not in containers "
                                                          f"(known: {', '.join(ids) or 'none'})")
        return self


# --- errors with the field's path -------------------------------------------------------------

def _is_tag(part) -> bool:
    return isinstance(part, str) and (part.startswith("<") or part in ("sinusoid", "pulse"))


def field_path(loc) -> str:
    """``('job', 1, 'to')`` -> ``job[1].to``; union branch tags dropped."""
    out = ""
    for part in loc:
        if _is_tag(part):
            continue
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _model_at(loc):
    """The model class whose key the last element of ``loc`` is (for an unknown key's list)."""
    cls, candidates = ScenarioFile, [ScenarioFile]
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        if _is_tag(part):           # a discriminated union's branch: the model whose kind it is
            cls = next((c for c in candidates if "kind" in c.model_fields
                        and typing.get_args(c.model_fields["kind"].annotation) == (part,)), cls)
            continue
        ann = cls.model_fields[part].annotation if part in cls.model_fields else None
        candidates = [c for c in _classes(ann) if isinstance(c, type) and issubclass(c, BaseModel)]
        if not candidates:
            return None
        cls = candidates[0]
    return cls


def _unit_at(loc) -> str:
    """The unit of the field at ``loc`` (a plain one: "s", "m"), or ""."""
    names = [p for p in loc if isinstance(p, str) and not _is_tag(p)]
    cls = _model_at(tuple(p for p in loc if not isinstance(p, int) and not _is_tag(p)))
    info = cls.model_fields.get(names[-1]) if cls is not None and names else None
    extra = info.json_schema_extra if info is not None and isinstance(info.json_schema_extra, dict) else {}
    unit = extra.get("x-unit", "")
    return unit if unit and "," not in unit and " or " not in unit else ""


def _classes(ann):
    """Every class inside a type annotation."""
    if isinstance(ann, type):
        yield ann
    for a in getattr(ann, "__args__", ()) or ():
        yield from _classes(a)
    origin = getattr(ann, "__origin__", None)
    if origin is not None and not isinstance(ann, type):
        yield from _classes(origin)
    for m in getattr(ann, "__metadata__", ()) or ():
        yield from _classes(m) if not isinstance(m, type) else ()


#: What a union field takes, for a text that is none of its names.
_UNION_TEXT = {"heave_compensation": f"true, false or one of {', '.join(HEAVE_COMPENSATION)}",
               "joints": f"3 numbers or {AT_TIP_SETPOINT}"}


def _message(e: dict) -> tuple[str, str]:
    """(path, message) of one pydantic error."""
    t, loc, ctx, got = e["type"], tuple(e["loc"]), e.get("ctx") or {}, e.get("input")
    if t == "value_error" and isinstance(ctx.get("error"), FieldError):
        err = ctx["error"]
        return field_path(loc + err.loc), err.message
    path = field_path(loc)
    if t == "extra_forbidden":
        cls = _model_at(loc)
        known = f" (known: {', '.join(cls.model_fields)})" if cls is not None else ""
        return path, f"unknown key{known}"
    if t == "missing":
        return path, "is missing"
    if t in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op, bound = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"), "less_than": ("<", "lt"),
                     "less_than_equal": ("<=", "le")}[t]
        unit, limit = _unit_at(loc), ctx[bound]
        limit = f"{limit:g}" if isinstance(limit, float) else str(limit)      # a seed's 2^63 - 1 to the digit
        return path, f"must be {op} {limit}{' ' + unit if unit else ''}, got {got!r}"
    if t == "too_long" and loc and loc[-1] in LIST_MAX:
        return path, f"at most {ctx.get('max_length')} entries, got {ctx.get('actual_length')}"
    if t in ("too_short", "too_long"):
        n = ctx.get("min_length") if t == "too_short" else ctx.get("max_length")
        return path, f"expected {n} numbers, got {ctx.get('actual_length')}"
    if t in ("literal_error", "enum") and field_path(loc).split(".")[-1] in _UNION_TEXT:
        return path, f"must be {_UNION_TEXT[field_path(loc).split('.')[-1]]}, got {got!r}"
    if t in ("literal_error", "enum"):
        return path, f"must be one of {ctx.get('expected', '').replace(chr(39), '').replace(' or ', ', ')}, got {got!r}"
    if t == "union_tag_invalid":
        key = ctx.get("discriminator", "").strip("'")
        return field_path(loc + (key,)), f"must be one of {ctx.get('expected_tags', '').replace(chr(39), '')}, got {ctx.get('tag')!r}"
    if t == "union_tag_not_found":
        return field_path(loc + (ctx.get("discriminator", "").strip("'"),)), "is missing"
    if t == "finite_number":
        return path, f"must be finite, got {got!r}"
    if t in ("float_type", "float_parsing", "int_from_float", "int_type", "int_parsing"):
        what = "a number" if t.startswith("float") else "an integer"
        hint = ""
        if isinstance(got, str):
            try:
                float(got)
                hint = " (YAML 1.1 reads 1e6 as text: write 1.0e6)"
            except ValueError:
                pass
        return path, f"must be {what}, got {got!r}{hint}"
    if t in ("bool_type", "bool_parsing"):
        return path, f"must be true or false, got {got!r}"
    if t in ("string_type",):
        return path, f"must be a text, got {got!r}"
    if t == "string_too_short":
        return path, f"must be a non-empty text, got {got!r}"
    if t in ("list_type", "tuple_type"):
        return path, f"must be a list, got {got!r}"
    if t in ("model_type", "model_attributes_type", "dict_type") and loc and loc[-1] == "<block>":
        return path, f"must be true, false, none or a mapping, got {got!r}"
    if t in ("model_type", "model_attributes_type", "dict_type"):
        return path, f"must be a mapping, got {got!r}"
    return path, e["msg"] + (f", got {got!r}" if "input" in e else "")


def error_lines(exc: ValidationError) -> list[str]:
    """``path: message`` of every error of a validation, in the file's order, once each."""
    out = []
    for e in exc.errors(include_url=False):
        path, msg = _message(e)
        line = f"{path}: {msg}" if path else msg
        if line not in out:
            out.append(line)
    return out


# --- the JSON Schema and the reference page --------------------------------------------------

#: The top-level keys a file without ``base:`` must have.
REQUIRED = [k for k, f in ScenarioFile.model_fields.items() if f.is_required()]


def json_schema() -> dict:
    """The scenario file's JSON Schema (draft 2020-12).  A file with ``base:`` may leave out
    what its base gives, so the top level's required keys apply only without one."""
    s = ScenarioFile.model_json_schema()
    s.pop("required", None)
    out = {"$schema": "https://json-schema.org/draft/2020-12/schema",
           "title": "ReVolt loading scenario",
           "description": "A scenario file of loading_runs/scenarios (generated by python -m "
                          "loading_runs.scenario_schema --write; do not edit)."}
    out.update({k: v for k, v in s.items() if k not in ("title", "description")})
    out["if"] = {"not": {"required": ["base"]}}
    out["then"] = {"required": REQUIRED}
    return out


def _type_text(ann) -> str:
    """A short type of an annotation for the reference page."""
    origin, args = typing.get_origin(ann), typing.get_args(ann)
    if origin is Annotated:
        inner = _type_text(args[0])
        meta = [x for m in args[1:] for x in (m.metadata if isinstance(m, FieldInfo) else [m])]
        n = {getattr(m, "min_length", None) for m in meta} & {getattr(m, "max_length", None) for m in meta}
        n.discard(None)
        return f"{n.pop()} numbers" if n and inner == "list of numbers" else inner
    if origin is Literal:
        return " \\| ".join(str(a) for a in args)
    if origin is Union or origin is types.UnionType:
        return " \\| ".join(_type_text(a) for a in args if a is not type(None))
    if origin is list:
        return f"list of {'numbers' if _type_text(args[0]) == 'number' else _type_text(args[0])}"
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return "mapping"
    return {float: "number", int: "integer", bool: "true \\| false", str: "text"}.get(ann, str(ann))


def _rows(cls, prefix: str):
    """(path, type, unit, default, description) of every key of ``cls``, nested blocks after their key."""
    for key, info in cls.model_fields.items():
        path = f"{prefix}{key}"
        ann = info.annotation
        typ = _type_text(Annotated[(ann, *info.metadata)] if info.metadata else ann)
        if typ.startswith("list of ") and any(isinstance(c, type) and issubclass(c, BaseModel) for c in _classes(ann)):
            typ = "list of mappings"
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        limits = [f"{op} {getattr(m, attr):g}" for m in info.metadata
                  for attr, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))
                  if getattr(m, attr, None) is not None]
        if info.is_required():
            default = "required"
        else:
            default = "—" if info.default is None else _yaml_text(info.default)
        desc = (info.description or "") + (f" ({', '.join(limits)})" if limits else "")
        yield path, typ, extra.get("x-unit", ""), default, desc
        models = list(dict.fromkeys(c for c in _classes(ann) if isinstance(c, type) and issubclass(c, BaseModel)))
        item = "[]" if "list" in typ else ""
        for sub in models:
            kind = sub.model_fields.get("kind")
            if len(models) > 1 and kind is not None:         # a discriminated union: one group per kind
                (tag,) = typing.get_args(kind.annotation)
                yield from _rows(sub, f"{path}[kind={tag}].")
            else:
                yield from _rows(sub, f"{path}{item}.")


def _yaml_text(v) -> str:
    if isinstance(v, bool):
        return "`true`" if v else "`false`"
    return '""' if v == "" else f"`{v}`"


INTRO = """\
# Scenario files

<!-- generated by `python -m loading_runs.scenario_schema --write` from loading_runs/scenario_schema.py; do not edit -->

A scenario says what one run sets up: the crane's initial pose, the target, the FSM's first and
last phase, excitation, the environment (DESIGN §9), the containers and the loading job
(DESIGN §10) and the compensation switches; the plant's parameters stay in
`revolt_model/params/model.yaml`.  The shipped scenarios live in `loading_runs/scenarios/NAME.yaml`
(`loading_run --list-scenarios` lists them, `loading_run --scenario NAME|PATH` runs one).

**Composition.**  `base: OTHER` (a scenario name, or a path relative to the file) starts from
OTHER's resolved content: a mapping block (`initial`, `sea_state`, `wind`, `current`,
`controller`, `ballast`, ...) merges key by key, deeper mappings likewise; a list (`containers`,
`job`, `excitation`, `choices`) or a plain value replaces the base's; `null` removes the base's
key.  `name` is not inherited (it defaults to the file's stem).  A missing base or a cycle is an
error naming the chain; `loading_run --show-scenario NAME` prints the resolved file.

**Frames** (DESIGN §2): `world` is z up with the origin on the calm-water surface; `ship` is the
ship's body frame (a `frame: ship` pose moves with heave, roll and pitch).  A container's pose is
its bottom-face centre and yaw.  Directions (waves, wind, current) are where they go *towards*,
from world +x counter-clockwise.

An editor with the YAML language server checks a scenario against
[`scenario.schema.json`](scenario.schema.json) given a first line
`# yaml-language-server: $schema=../../docs/scenario.schema.json`.  An unknown key is an error.

| key | type | unit | default | description |
|---|---|---|---|---|
"""


def reference_page() -> str:
    """``docs/scenarios.md``: every key with its type, unit, default and description."""
    rows = [f"| `{p}` | {t} | {u} | {d} | {desc} |" for p, t, u, d, desc in _rows(ScenarioFile, "")]
    return INTRO + "\n".join(rows) + "\n"


def outputs() -> dict[Path, str]:
    """The generated files and their content."""
    return {SCHEMA_FILE: json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n",
            REFERENCE_FILE: reference_page()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m loading_runs.scenario_schema",
                                 description="Write or check docs/scenario.schema.json and docs/scenarios.md.")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true", help="rewrite the generated files")
    g.add_argument("--check", action="store_true", help="exit 1 if a generated file is out of date")
    args = ap.parse_args(argv)
    stale = [p for p, text in outputs().items() if not p.exists() or p.read_text() != text]
    if args.write:
        for p, text in outputs().items():
            p.write_text(text)
            print(f"wrote {p.relative_to(REPO)}")
        return 0
    if args.check:
        for p in stale:
            print(f"{p.relative_to(REPO)} is out of date: python -m loading_runs.scenario_schema --write",
                  file=sys.stderr)
        return 1 if stale else 0
    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
