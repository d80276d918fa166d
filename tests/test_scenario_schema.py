"""The scenario schema: the generated JSON Schema and reference page are up to date, every
shipped scenario validates against the JSON Schema, and the schema refuses what the loader
refuses (an unknown key, a bad value, a missing required block)."""
from __future__ import annotations

import copy

import jsonschema
import pytest
import yaml

from loading_runs import scenario_schema as schema
from loading_runs.scenario import SCENARIO_DIR, ScenarioError, _Loader, load_scenario, scenario_document, scenario_names

VALIDATOR = jsonschema.Draft202012Validator(schema.json_schema())


@pytest.mark.parametrize("path", sorted(schema.outputs()), ids=lambda p: p.name)
def test_the_generated_file_is_up_to_date(path):
    assert path.exists() and path.read_text() == schema.outputs()[path], \
        f"{path.name} is out of date: python -m loading_runs.scenario_schema --write"
    assert schema.main(["--check"]) == 0


def test_the_json_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(schema.json_schema())


@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_scenario_validates_against_the_json_schema(name):
    _, resolved = scenario_document(name)
    VALIDATOR.validate(resolved)
    raw = yaml.load((SCENARIO_DIR / f"{name}.yaml").read_text(), Loader=_Loader)
    VALIDATOR.validate(raw)                            # a file with base: needs only its own blocks


_, GOOD = scenario_document("job_unload_3_waves")


def _bad(path: str, value):
    """GOOD with the dotted ``path`` set to ``value`` (``...`` deletes it)."""
    d = copy.deepcopy(GOOD)
    *head, last = path.split(".")
    node = d
    for part in head:
        node = node[int(part)] if part.isdigit() else node[part]
    if value is ...:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return d


@pytest.mark.parametrize("path, value, message", [
    ("wobble", 1, "wobble: unknown key"),
    ("duration", ..., "duration: is missing"),
    ("duration", 0.0, "duration: must be > 0 s, got 0.0"),
    ("sea_state.hs", -1.0, "sea_state.hs: must be >= 0 m, got -1.0"),
    ("sea_state.spectrum", "swell", "sea_state.spectrum: must be one of jonswap, pm, regular, none, got 'swell'"),
    ("sea_state.seed", 1.5, "sea_state.seed: must be an integer, got 1.5"),
    ("wind.gusts", "davenport", "wind.gusts: must be one of none, norsok, got 'davenport'"),
    ("job.1.to", [1.0, 2.0, 3.0], "job[1].to: expected 4 numbers, got 3"),
    ("containers.0.frame", "deck", "containers[0].frame: must be one of ship, world, got 'deck'"),
    ("containers.2.mass", "heavy", "containers[2].mass: must be a number, got 'heavy'"),
    ("initial.joints", [1.0, "up", 0.0], "initial.joints[1]: must be a number, got 'up'"),
    ("ballast.list_limit", 50.0, "ballast.list_limit: must be < 45 deg, got 50.0"),
    ("heave_compensation", "both", "heave_compensation: must be true, false or one of all, crane, winch, none"),
    ("fsm_start", "FLY", "fsm_start: must be one of STANDBY, CRANE_TRANSPORT, SWAY_COMPENSATION, WIRE_CONTROL"),
    ("station_keeping", "yes", "station_keeping: must be true or false, got 'yes'"),
    ("excitation", [{"kind": "pulse", "body": "ship", "force": [1.0, 0.0, 0.0], "duration": 1.0, "axis": "z"}],
     "excitation[0].axis: unknown key (known: kind, body, force, start, duration)"),
    ("excitation", [{"kind": "wobble"}], "excitation[0].kind: must be one of sinusoid, pulse, got 'wobble'"),
])
def test_the_schema_and_the_loader_refuse_the_same_values_naming_the_field(tmp_path, path, value, message):
    _refused_by_both(tmp_path, path, value, message)


def _refused_by_both(tmp_path, path, value, message) -> str:
    """The scenario with ``path`` set to ``value`` fails the JSON Schema and the loader, whose
    error starts with the file and ``message``; returns that error."""
    d = _bad(path, value)
    assert not VALIDATOR.is_valid(d), path
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(f))
    assert str(err.value).startswith(f"{f}: {message}"), str(err.value)
    return str(err.value)


@pytest.mark.parametrize("path, value, message", [
    ("job.0.container", "C9", "job[0].container: 'C9' is not in containers (known: C1, C2, C3)"),
    ("containers.1.id", "C1", "containers[1].id: 'C1' is used twice (also containers[0])"),
    ("hydrodynamics", "thesis", "hydrodynamics: thesis with a sea_state"),
    ("sea_state.tp", ..., "sea_state.tp: is missing (a jonswap sea needs hs and tp)"),
])
def test_cross_field_checks_name_the_field(tmp_path, path, value, message):
    """What one key's type cannot say (a move naming an unknown container, an id used twice, a
    sea with Table 4's constants): the models' validators, naming the field's path."""
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_bad(path, value), sort_keys=False))
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(f))
    assert str(err.value).startswith(f"{f}: {message}"), str(err.value)


_PULSE = {"kind": "pulse", "body": "ship", "force": [1.0, 0.0, 0.0], "duration": 1.0}


@pytest.mark.parametrize("path, value, message", [
    ("sea_state.components", 10 ** 12, "sea_state.components: must be <= 20000, got 1000000000000"),
    ("sea_state.tp", 1e308, "sea_state.tp: must be <= 60 s, got 1e+308"),
    ("sea_state.seed", 2 ** 64, "sea_state.seed: must be <= 9223372036854775807, got 18446744073709551616"),
    ("wind.seed", 2 ** 63, "wind.seed: must be <= 9223372036854775807, got 9223372036854775808"),
    ("duration", 1e12, "duration: must be <= 86400 s, got 1000000000000.0"),
    ("start_time", 1e308, "start_time: must be <= 86400 s, got 1e+308"),
    ("containers", [dict(GOOD["containers"][0], id=f"Q{i}") for i in range(501)],
     "containers: at most 500 entries, got 501"),
    ("job", [GOOD["job"][0]] * 501, "job: at most 500 entries, got 501"),
    ("excitation", [_PULSE] * 101, "excitation: at most 100 entries, got 101"),
])
def test_absurd_sizes_are_refused_naming_the_field(tmp_path, path, value, message):
    """Counts and times that would allocate without end or never finish (10^12 wave components,
    a seed no ROS 2 integer parameter holds, a run of 10^12 s, a yard of thousands of boxes
    whose pairwise checks take hours): refused by the schema and the loader, before anything is
    built, naming the field and its bound."""
    error = _refused_by_both(tmp_path, path, value, message)
    assert len(error) < 400, "the error quotes the bound, not the whole list"


def test_every_bad_field_is_reported_at_once(tmp_path):
    d = _bad("duration", -1.0)
    d["sea_state"]["hs"] = -2.0
    d["job"][2]["frame"] = "deck"
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(f))
    assert str(err.value).splitlines() == [f"{f}: duration: must be > 0 s, got -1.0",
                                           f"{f}: sea_state.hs: must be >= 0 m, got -2.0",
                                           f"{f}: job[2].frame: must be one of ship, world, got 'deck'"]


def test_a_number_in_e_notation_is_a_number(tmp_path):
    """YAML 1.1 reads 3.15e8 without a sign in the exponent as text; the scenario loader, as
    YAML 1.2 and JSON, reads a number (wire_lowering's excitation amplitude is written so)."""
    f = tmp_path / "e.yaml"
    f.write_text((SCENARIO_DIR / "integrated.yaml").read_text() + "wire_target_length: 1e1\n")
    assert load_scenario(str(f)).wire_target_length == 10.0
    assert load_scenario("wire_lowering").excitation[0].amplitude == 3.15e8


def test_the_reference_page_lists_every_key():
    page = schema.reference_page()
    rows = [line.split("|")[1].strip().strip("`") for line in page.splitlines() if line.startswith("| `")]
    for key in schema.ScenarioFile.model_fields:
        assert key in rows, key
    for key in ("sea_state.hs", "job[].to", "containers[].pose", "excitation[kind=pulse].force", "ballast.pacing"):
        assert key in rows, key
    hs = next(line for line in page.splitlines() if line.startswith("| `sea_state.hs`"))
    assert "| m |" in hs and ">= 0" in hs


def test_every_limit_is_a_json_schema_keyword():
    """A limit pydantic cannot translate lands in the schema as its own name ("gt": 0), which
    JSON Schema validators ignore: the schema would accept what the loader refuses."""
    def keys(node):
        if isinstance(node, dict):
            for k, v in node.items():
                yield k
                yield from keys(v)
        elif isinstance(node, list):
            for v in node:
                yield from keys(v)
    found = set(keys(schema.json_schema())) & {"gt", "ge", "lt", "le", "strict", "allow_inf_nan"}
    assert not found, found


def test_numpy_numbers_set_in_code_are_numbers():
    """A sweep axis or an override computed with numpy (np.int64 seeds, np.float64 heights)."""
    import numpy as np
    s = load_scenario("integrated_waves", overrides={"sea_state.seed": np.int64(4), "sea_state.hs": np.float32(1.5),
                                                     "station_keeping": np.bool_(False)})
    assert (s.sea_state.seed, s.sea_state.hs, s.station_keeping) == (4, 1.5, False)
    assert type(s.sea_state.seed) is int
