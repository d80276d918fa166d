"""A scenario's sea state (DESIGN §9): the ``sea_state:`` and ``hydrodynamics:`` keys,
the ``--hs --tp --heading --seed`` overrides on both command lines and through the node
graph's parameters, ``/environment/wave_elevation`` and the sea surface in the markers."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bags.compare import compare_bags, topic_messages
from msgs_py import topics as T
from msgs_py.codecs import decode_point_stamped, encode_marker_array
from revolt_model import Simulation, load_params
from revolt_model.waves import SeaState, WaveField
from loading_runs import closed_loop
from loading_runs.graph import node_parameters
from loading_runs.launcher import build_parser
from loading_runs.scenario import ScenarioError, load_scenario, scenario_from_args
from revolt_sim_node.sim_tick import SimTick
from revolt_sim_node.visualization import SEA_GRID, Triangles, scene

WAVES = SeaState(spectrum="jonswap", hs=1.0, tp=7.0, gamma=3.3, heading=90.0, spreading=0.0, components=200, seed=1)


def _scenario_file(tmp_path: Path, extra: str) -> str:
    text = Path(load_scenario("integrated").source).read_text() + extra
    f = tmp_path / "sea.yaml"
    f.write_text(text)
    return str(f)


# --- the scenario keys --------------------------------------------------------------------

def test_integrated_waves_is_integrated_in_a_jonswap_sea():
    w, c = load_scenario("integrated_waves"), load_scenario("integrated")
    assert w.sea_state == WAVES and w.hydrodynamics == "cummins"
    assert c.sea_state is None and c.hydrodynamics == "thesis" and c.wave_field(9.81) is None
    for key in ("joints", "wire_length", "target", "fsm_start", "fsm_end", "sway_compensation",
                "heave_compensation", "station_keeping", "excitation", "params_file"):
        assert getattr(w, key) == getattr(c, key), key
    # the job starts once the sea is up, with the same time for it as in calm water
    assert c.start_time == 0.0 and w.start_time == 60.0 and w.duration == 60.0 + c.duration
    f = w.wave_field(9.81)
    assert isinstance(f, WaveField) and f.n == 200


@pytest.mark.parametrize("extra, sea, hydro", [
    ("sea_state: {spectrum: none}\n", None, "thesis"),
    ("sea_state: {spectrum: none, hs: 2.0}\nhydrodynamics: cummins\n", None, "cummins"),
    ("sea_state: {spectrum: regular, hs: 2.0, tp: 9.0}\n",
     SeaState(spectrum="regular", hs=2.0, tp=9.0), "cummins"),
    ("sea_state: {spectrum: pm, hs: 1.5, tp: 8.0, heading: 45, seed: 7}\nhydrodynamics: cummins\n",
     SeaState(spectrum="pm", hs=1.5, tp=8.0, heading=45.0, seed=7), "cummins"),
])
def test_sea_state_and_hydrodynamics_keys(tmp_path, extra, sea, hydro):
    s = load_scenario(_scenario_file(tmp_path, extra))
    assert s.sea_state == sea and s.hydrodynamics == hydro


@pytest.mark.parametrize("extra, fragment", [
    ("sea_state: {spectrum: jonswap, hs: -1.0, tp: 7.0}\n", "sea_state.hs: must be >= 0 m"),
    ("sea_state: {spectrum: jonswap, hs: 1.0, tp: 0.5}\n", "sea_state.tp: must be >= 1 s"),
    ("sea_state: {spectrum: jonswap, hs: 1.0, tp: 7.0, heading: north}\n", "sea_state.heading: must be a number"),
    ("sea_state: {spectrum: swell, hs: 1.0, tp: 7.0}\n", "sea_state.spectrum: must be one of"),
    ("sea_state: {spectrum: jonswap, hs: 1.0, tp: 7.0, colour: blue}\n", "sea_state.colour: unknown key"),
    ("sea_state: [jonswap]\n", "sea_state: must be a mapping"),
    ("hydrodynamics: panel\n", "hydrodynamics: must be one of thesis, cummins"),
    ("sea_state: {spectrum: pm, hs: 1.5, tp: 8.0}\nhydrodynamics: thesis\n", "hydrodynamics: thesis with a sea_state"),
])
def test_a_bad_sea_state_is_one_error_naming_the_key_and_the_file(tmp_path, extra, fragment):
    path = _scenario_file(tmp_path, extra)
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert path in str(err.value) and fragment in str(err.value), str(err.value)


def test_a_bad_sea_state_stops_closed_loop_before_anything_runs(tmp_path, capsys):
    path = _scenario_file(tmp_path, "sea_state: {spectrum: jonswap, hs: -2, tp: 7}\n")
    assert closed_loop.main(["--scenario", path, "--duration", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("closed_loop: ") and path in err and "sea_state.hs:" in err
    assert closed_loop.main(["--scenario", "integrated", "--tp", "7"]) == 2
    assert "needs --hs" in capsys.readouterr().err
    from loading_runs import launcher
    assert launcher.main(["--scenario", path, "--quiet"]) == 2            # before any node starts
    err = capsys.readouterr().err
    assert err.startswith("loading_run: ") and path in err and "sea_state.hs:" in err
    assert launcher.main(["--scenario", "integrated_waves", "--heading", "nan", "--quiet"]) == 2
    assert "'heading' must be finite" in capsys.readouterr().err


# --- the command-line overrides -------------------------------------------------------------

@pytest.mark.parametrize("argv, want", [
    ([], None),
    (["--hs", "2", "--tp", "9"], SeaState(spectrum="jonswap", hs=2.0, tp=9.0)),
    (["--hs", "2", "--tp", "9", "--heading", "30", "--seed", "5"],
     SeaState(spectrum="jonswap", hs=2.0, tp=9.0, heading=30.0, seed=5)),
])
def test_overrides_create_a_jonswap_sea_on_a_calm_scenario(argv, want):
    args = build_parser().parse_args(["--scenario", "integrated", *argv])
    s = scenario_from_args(args)
    assert s.sea_state == want and s.hydrodynamics == ("thesis" if want is None else "cummins")


def test_overrides_replace_only_their_keys_of_the_scenarios_block():
    args = build_parser().parse_args(["--scenario", "integrated_waves", "--seed", "3", "--heading", "-45"])
    assert scenario_from_args(args).sea_state == SeaState(spectrum="jonswap", hs=1.0, tp=7.0, heading=-45.0, seed=3)
    for argv, fragment in ((["--seed", "-1"], "'seed' must be >= 0"), (["--tp", "0.2"], "'tp' must be >= 1 s"),
                           (["--hs", "-0.5"], "'hs' must be >= 0")):
        with pytest.raises(ScenarioError, match=fragment) as err:
            scenario_from_args(build_parser().parse_args(["--scenario", "integrated_waves", *argv]))
        assert "command line " + argv[0] in str(err.value)
    with pytest.raises(ScenarioError, match="no sea_state, so the override creates a JONSWAP sea and needs --tp"):
        scenario_from_args(build_parser().parse_args(["--scenario", "integrated", "--hs", "1"]))


def test_overrides_travel_to_the_simulator_node_as_parameters():
    args = build_parser().parse_args(["--scenario", "integrated", "--hs", "1.5", "--tp", "8", "--heading", "30",
                                      "--seed", "7"])
    params = node_parameters(args, scenario_from_args(args))
    sim = params["revolt_sim_node"]["ros__parameters"]
    assert (sim["wave_hs"], sim["wave_tp"], sim["wave_heading"], sim["wave_seed"]) == (1.5, 8.0, 30.0, 7)
    assert isinstance(sim["wave_seed"], int)
    for node in ("crane_control_node", "winch_node", "fsm_node"):       # nothing reads the sea but the plant
        assert not any(k.startswith("wave_") for k in params[node]["ros__parameters"])
    calm = node_parameters(build_parser().parse_args([]), load_scenario("integrated"))
    assert not any(k.startswith("wave_") for k in calm["revolt_sim_node"]["ros__parameters"])


# --- what the simulator publishes -------------------------------------------------------------

def test_a_calm_tick_publishes_what_it_did():
    sc = load_scenario("integrated")
    sim = Simulation(load_params(), joints=sc.joints, wire_length=sc.wire_length)
    tick = SimTick(sim, sc)
    assert tick.publishes == SimTick.PUBLISHES and tick.wave_probe is None
    assert T.WAVE_ELEVATION not in {s for s, _ in tick.state_messages()}
    assert {p.ns for p in scene(sim)} == {"hull", "crane", "wire", "spreader", "container"}


def test_the_sea_surface_marker_is_the_elevation_around_the_ship():
    sc = load_scenario("integrated_waves")
    p = load_params()
    sim = Simulation(p, joints=sc.joints, wire_length=sc.wire_length, waves=sc.wave_field(p.environment.gravity),
                     hydrodynamics=sc.hydrodynamics)
    sim.step()
    sea = [prim for prim in scene(sim) if prim.ns == "sea"]
    assert len(sea) == 1 and isinstance(sea[0], Triangles)
    pts = sea[0].points
    assert pts.shape == (6 * (SEA_GRID - 1) ** 2, 3)                       # 384 points, 81 distinct vertices
    assert len({tuple(v) for v in pts.tolist()}) == SEA_GRID ** 2
    np.testing.assert_allclose(pts[:, 2], sim.waves.elevation(pts[:, 0], pts[:, 1], sim.time), atol=1e-12)
    centre = sim.ship_pose[0:2]
    np.testing.assert_allclose(pts[:, :2].mean(axis=0), centre, atol=1e-9)
    # every triangle counter-clockwise seen from above (normals up)
    tri = pts.reshape(-1, 3, 3)
    u, v = tri[:, 1, :2] - tri[:, 0, :2], tri[:, 2, :2] - tri[:, 0, :2]
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    assert np.all(cross > 0)


def test_triangle_list_marker_bytes_are_the_canonical_message():
    """The codec's TRIANGLE_LIST marker is what the rclpy message builder serialises."""
    from msgs_py.ros import messages
    sc = load_scenario("integrated_waves")
    sim = Simulation(load_params(), joints=sc.joints, wire_length=sc.wire_length, waves=sc.wave_field(9.81),
                     hydrodynamics=sc.hydrodynamics)
    prims = scene(sim)
    assert encode_marker_array(1.25, prims) == messages.serialize(messages.marker_array(1.25, prims))


def _headless(tmp_path: Path, name: str, *argv: str) -> Path:
    d = tmp_path / name
    d.mkdir()
    bag = d / "run.mcap"                # the same file name: the bag's metadata names the file
    closed_loop.main(["--scenario", "integrated_waves", "--duration", "2", "--bag", str(bag), *argv])
    return bag


@pytest.mark.slow      # three headless runs in waves (~2-5 s)
def test_headless_wave_elevation_is_the_model_at_the_probe_and_reproducible(tmp_path):
    a, b, other = _headless(tmp_path, "a"), _headless(tmp_path, "b"), _headless(tmp_path, "c", "--seed", "2")
    msgs = topic_messages(a)
    elev = [decode_point_stamped(d) for _, d in msgs[T.WAVE_ELEVATION.name]]
    assert len(elev) == len(msgs[T.CRANE_TIP.name]) == 101                   # every tick, 0 to 2 s
    sc = load_scenario("integrated_waves")
    p = load_params()
    probe = Simulation(p, joints=sc.joints, wire_length=sc.wire_length).ship_pose[0:2]
    field = WaveField.realise(WAVES, g=p.environment.gravity)
    for i, m in enumerate(elev):
        assert m.frame_id == T.WORLD_FRAME and m.t == pytest.approx(0.02 * i, abs=1e-12)
        assert m.xyz[0] == probe[0] and m.xyz[1] == probe[1]                 # fixed: the initial midship
        # exactly the model's ζ at the tick's time (tick x control period, as the simulator keeps it;
        # the stamp is that rounded to whole ns)
        assert m.xyz[2] == field.elevation(m.xyz[0], m.xyz[1], i * 0.02)
    assert max(abs(m.xyz[2]) for m in elev) > 0.05                           # a sea, not a flat line
    assert a.read_bytes() == b.read_bytes()                                  # same seed: byte-identical bag
    diffs = {d.topic: d for d in compare_bags(a, other)}
    assert not diffs[T.WAVE_ELEVATION.name].same_data and not diffs[T.MARKERS.name].same_data
    # the ship feels its sea (hydrodynamics: cummins): another sea moves it otherwise
    assert not diffs[T.SHIP_ODOM.name].same_data and not diffs[T.CRANE_TIP.name].same_data


@pytest.mark.slow
@pytest.mark.graph
def test_the_graph_gets_the_overrides_and_records_what_the_headless_loop_does(tmp_path):
    """``loading_run --in-process`` with ``--hs --tp --heading --seed`` on a calm scenario: the
    simulator node gets them as parameters; its bag has the headless bag's messages."""
    over = ["--hs", "1.5", "--tp", "8", "--heading", "30", "--seed", "7"]
    graph = tmp_path / "graph.mcap"
    r = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(tmp_path), "--scenario", "integrated",
                        "--in-process", "--quiet", "--duration", "2", "--bag", str(graph), *over],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 1), r.stdout + r.stderr            # 1: no touchdown in 2 s
    headless = tmp_path / "headless.mcap"
    closed_loop.main(["--scenario", "integrated", "--duration", "2", "--bag", str(headless), *over])
    diffs = compare_bags(graph, headless)
    assert T.WAVE_ELEVATION.name in {d.topic for d in diffs}
    different = [d.line() for d in diffs if not d.same_data]
    assert not different, "\n".join(different)
    first = decode_point_stamped(topic_messages(graph)[T.WAVE_ELEVATION.name][0][1])
    f = WaveField.realise(SeaState(spectrum="jonswap", hs=1.5, tp=8.0, heading=30.0, seed=7))
    assert first.xyz[2] == f.elevation(first.xyz[0], first.xyz[1], 0.0) and first.xyz[2] != 0.0
