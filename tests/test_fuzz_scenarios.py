"""Fuzzing scenario files, job lists and sweep axes: any damage to a shipped scenario — a value of
the wrong type, NaN or inf, a negative or absurd number, a key removed or an unknown one added, a
job list of anything — loads or is refused with one :class:`~loading_runs.scenario.ScenarioError`
naming the field (its block path and key), never another exception; a sweep's axes likewise end
in a :class:`~loading_runs.sweep.SweepError` naming the flag.

tests/test_scenario_containers.py, test_scenario_sea_state.py and test_scenario_schema.py list
fixed bad values; this draws them.  The budget is fixed (``max_examples``, ``deadline``) and the
examples hypothesis found are kept in ``tests/data/hypothesis`` (tests/helpers/fuzz.py)."""
from __future__ import annotations

import copy
import math

import pytest
import yaml
from hypothesis import example, given, settings
from hypothesis import strategies as st

from loading_runs.scenario import ScenarioError, load_scenario, scenario_document
from loading_runs.sweep import SweepError, SweepSpec, validate

from helpers.fuzz import FUZZ_DATABASE, fuzz_seed

#: ~25 ms a refused file, ~50 ms one that loads (a fresh file each): the file in ~10 s of CPU on
#: this 2-core box; 5 s an example covers a loaded machine (the first load's caches are warmed below)
FUZZ = settings(max_examples=60, deadline=5000, database=FUZZ_DATABASE)

#: the richest shipped scenario: containers, a job, ballast, the rotator, sea, wind, current, mooring
_, BASE = scenario_document("job_unload_3_waves")
load_scenario("job_unload_3_waves")      # the plant parameters and hydrodynamics checked once: an example costs what it does

#: values of every wrong kind and every absurd size
BAD = st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, -1e9, 1e12, 1e308, True, None,
                                 "text", "", [], {}, [1.0, 2.0], {"x": 1}]),
                st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5), st.integers(-10**12, 10**12))


def _paths(d, prefix=()):
    """Every (path, value) of the document: mapping keys, list items, the numbers of a vector."""
    out = []
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
    for k, v in items:
        p = prefix + (k,)
        out.append(p)
        out += _paths(v, p)
    return out


PATHS = [p for p in _paths(BASE) if p[0] not in ("name", "description", "thesis", "choices")]


def _dotted(path) -> str:
    """``("job", 0, "to")`` -> ``job[0].to`` (how the scenario's errors name a field)."""
    out = ""
    for k in path:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def _load(tmp_path, document) -> None:
    path = tmp_path / "fuzzed.yaml"
    path.write_text(yaml.safe_dump(document, allow_unicode=True))
    load_scenario(str(path))


def _names_the_field(message: str, path) -> bool:
    """The error names the block the damage is in and its key: ``job[0].to``, or a cross-field
    check's ``job[0] (C1): 'to' ...``, ``containers[1]: 'mass' ...``; damage to an item of a
    list of blocks (a whole move, an excitation) names the list's item."""
    last = max(i for i, k in enumerate(path) if isinstance(k, str))
    block, leaf = _dotted(path[:last]), path[last]      # the block the last key is in, and the key
    # the field itself, or the vector a number of which was damaged (job[0].to[2] -> job[0].to)
    if _dotted(path) in message or _dotted(path[:last + 1]) in message:
        return True
    return (not block or block in message) and leaf in message


def _names_a_move_of_the_container(message: str, path, value) -> bool:
    """A container's id or pose, or a move's slot, changed can leave another move wrong: one that
    names the container no more (``job[2].container: 'C3' is not in containers (known: C1, C2,
    0)``), or whose slot is now floating or occupied (``job[1] (C2): 'to' ... is occupied by
    container(s) C1``): the error names that move and the container."""
    if path[0] not in ("containers", "job") or len(path) < 3:
        return False
    cid = BASE["containers"][path[1]]["id"] if path[0] == "containers" else BASE["job"][path[1]]["container"]
    return "job[" in message and (cid in message or str(value) in message)


def _get(d, path):
    for k in path:
        d = d[k]
    return d


def _set(document, path, value):
    node = document
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value


@pytest.mark.slow       # ~6 s: 120 files written and loaded
@fuzz_seed
@settings(FUZZ, max_examples=120)
@given(path=st.sampled_from(PATHS), value=BAD)
@example(path=("sea_state", "hs"), value=30.0)                  # Hs 30 m at Tp 7 s: beyond breaking waves
@example(path=("containers", 0, "mass"), value=-5000.0)
@example(path=("containers", 0, "mass"), value=1e12)            # beyond ISO 668's 30 480 kg
@example(path=("job", 0, "to"), value=[-10.0, 0.0, 1.0, 0.0])   # the slot inside C1's own box
@example(path=("sea_state", "tp"), value=math.nan)
@example(path=("wind", "speed"), value=math.inf)
@example(path=("sea_state", "components"), value=10 ** 12)     # 8 TB an array, were it built
@example(path=("sea_state", "tp"), value=1e308)
def test_a_damaged_value_loads_or_is_one_error_naming_its_field(tmp_path_factory, path, value):
    d = copy.deepcopy(BASE)
    _set(d, path, value)
    try:
        _load(tmp_path_factory.mktemp("fuzz"), d)
    except ScenarioError as exc:
        assert _names_the_field(str(exc), path) or _names_a_move_of_the_container(str(exc), path, value), \
            f"{_dotted(path)} = {value!r}: {exc}"
    else:
        # what loads is valid: no NaN or inf reached the scenario
        assert not (isinstance(value, float) and not math.isfinite(value) and path[-1] not in ("base",)), \
            f"{_dotted(path)} = {value!r} loaded"


@pytest.mark.parametrize("path, value, words", [
    (("sea_state", "hs"), 30.0, "steeper than breaking waves"),
    (("containers", 0, "mass"), -5000.0, "must be > 0 kg"),
    (("containers", 0, "mass"), 1e12, "above the 20ft container's maximum gross mass"),
    # C1's slot 1 m up inside C2's box (C2 stands at ship x = -17 m on the deck)
    (("job", 0, "to"), [-17.0, 0.0, 1.0, 0.0], "occupied by container(s) C2"),
    (("sea_state", "components"), 10 ** 12, "must be <= 20000"),
    (("sea_state", "tp"), 1e308, "must be <= 60 s"),
    (("duration", ), 1e12, "must be <= 86400 s"),
])
def test_the_absurd_values_are_refused(tmp_path, path, value, words):
    """Hs 30 m at Tp 7 s, a negative or an impossible mass, a slot inside another container's
    box, 10^12 wave components, a peak period of 1e308 s, a run of 10^12 s: each refused,
    naming the field and why."""
    d = copy.deepcopy(BASE)
    d["job"][0]["frame"] = "ship"
    _set(d, path, value)
    with pytest.raises(ScenarioError) as exc:
        _load(tmp_path, d)
    assert _names_the_field(str(exc.value), path) and words in str(exc.value), str(exc.value)


@fuzz_seed
@settings(FUZZ, max_examples=40)
@given(path=st.sampled_from([p for p in PATHS if isinstance(p[-1], str)]))
def test_a_removed_key_loads_with_its_default_or_is_an_error_naming_it(tmp_path_factory, path):
    d = copy.deepcopy(BASE)
    node = d
    for k in path[:-1]:
        node = node[k]
    del node[path[-1]]
    try:
        _load(tmp_path_factory.mktemp("fuzz"), d)
    except ScenarioError as exc:
        assert _names_the_field(str(exc), path) or ("is missing" in str(exc) and path[-1] in str(exc)), str(exc)


@fuzz_seed
@FUZZ
@given(block=st.sampled_from([()] + [p for p in PATHS if isinstance(_get(BASE, p), dict)]),
       key=st.text(st.characters(codec="ascii", categories=("Ll",)), min_size=1, max_size=8))
def test_an_unknown_key_is_an_error_naming_it(tmp_path_factory, block, key):
    d = copy.deepcopy(BASE)
    node = _get(d, block)
    if key in node:
        return
    node[key] = 1.0
    with pytest.raises(ScenarioError) as exc:
        _load(tmp_path_factory.mktemp("fuzz"), d)
    assert f"{_dotted(block + (key,))}: unknown key" in str(exc.value), str(exc.value)


_move = st.fixed_dictionaries({"container": st.sampled_from(["C1", "C2", "C3", "C9", ""]),
                               "to": st.one_of(st.lists(st.one_of(st.floats(-30, 30), BAD), min_size=0, max_size=5),
                                               BAD),
                               "frame": st.sampled_from(["world", "ship", "quay", 3])},
                              optional={"yaw": BAD})


@fuzz_seed
@FUZZ
@given(job=st.one_of(st.lists(_move, max_size=4), BAD))
def test_any_job_list_loads_or_is_one_error_naming_the_move(tmp_path_factory, job):
    d = copy.deepcopy(BASE)
    d["job"] = job
    try:
        _load(tmp_path_factory.mktemp("fuzz"), d)
    except ScenarioError as exc:
        assert "job" in str(exc), str(exc)
        if isinstance(job, list) and job:
            assert "job[" in str(exc) or "job:" in str(exc), str(exc)


# -- sweeps ---------------------------------------------------------------------------------------

_axis_value = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                        st.sampled_from([None, "thesis", "improved", "abc", [], [1, 2], {"a": 1}, True]))
_axis_key = st.sampled_from(["sea_state.hs", "sea_state.tp", "sea_state.heading", "duration", "controller.mode",
                             "target.1", "wind.speed", "current.direction", "no_such_key", "sea_state.colour",
                             "initial.wire_length"])


@fuzz_seed
@settings(FUZZ, max_examples=30)
@given(axes=st.lists(st.tuples(_axis_key, st.lists(_axis_value, min_size=1, max_size=2, unique_by=repr)),
                     min_size=1, max_size=2, unique_by=lambda a: a[0]),
       seeds=st.integers(-2, 3))
def test_a_sweeps_axes_validate_or_are_one_error_naming_the_axis(axes, seeds):
    """``loading_sweep run``'s grid over integrated_waves, validated before anything runs
    (:func:`loading_runs.sweep.validate`): a bad value is one SweepError naming its ``--set``
    (or ``--seeds``), never another exception."""
    spec = SweepSpec("integrated_waves", tuple((k, tuple(v)) for k, v in axes), seeds=seeds)
    try:
        validate(spec)
    except SweepError as exc:
        text = str(exc)
        assert "--seeds" in text or any(f"--set {k}" in text or k in text for k, _ in axes), text
