"""The thesis' case-study scenarios (§8.2–8.5, DESIGN §7) and the scenario keys they need."""
import dataclasses
import math

import numpy as np
import pytest

from crane_control_node.config import load_crane_control_params
from crane_control_node.tick import CraneTick
from fsm_node.config import load_fsm_params
from fsm_node.fsm import FsmInputs, LoadingFSM, State
from loading_runs.closed_loop import run, scenario_model_params
from control_common.trajectory import load_point_to_point_tables
from control_common.transport import TransportPlanner
from revolt_model import ShipCraneModel, Simulation, load_params
from loading_runs.scenario import ScenarioError, load_scenario, scenario_names
from winch_node.tick import WinchTick
from winch_node.winch_controller import load_winch_params

DESIGN_NAMES = ("p2p", "sway_x", "sway_y", "wire_lowering", "integrated")


@pytest.mark.parametrize("name", DESIGN_NAMES)
def test_shipped_scenarios_document_their_thesis_section(name):
    assert name in scenario_names()
    s = load_scenario(name)
    assert s.name == name and s.thesis.startswith("§8.")
    assert s.description
    if name != "integrated":     # the integrated run leaves nothing open beyond fsm.yaml
        assert s.choices, f"{name}: no documented choices"


@pytest.mark.parametrize("name", ("sway_x", "sway_y"))
def test_sway_runs_start_at_rest_on_the_tip_setpoint(name):
    s = load_scenario(name)
    sim = Simulation(scenario_model_params(s), joints=s.joints, wire_length=s.wire_length)
    setpoint = np.asarray(s.target) + [0.0, 0.0, load_crane_control_params().setpoint.tip_clearance]
    # IK <-> static equilibrium iterated to a fixed point: < 1 mm (the iteration leaves < 0.1 mm)
    np.testing.assert_allclose(sim.crane_tip, setpoint, atol=1e-3)
    assert s.fsm_start == "SWAY_COMPENSATION" and s.sway_time_max == math.inf


def test_sway_impulse_and_heave_force_are_the_documented_sizes():
    sx, sy, w = load_scenario("sway_x"), load_scenario("sway_y"), load_scenario("wire_lowering")
    np.testing.assert_allclose(sx.spreader_force(1.1), [5000.0, 0.0, 0.0])
    np.testing.assert_allclose(sy.spreader_force(1.1), [0.0, 5000.0, 0.0])
    assert not np.any(sx.spreader_force(1.2))                         # 0.2 s long
    # a cosine: full amplitude at t = 0, zero a quarter period later (phase pi/2)
    assert w.ship_wrench(0.0)[2] == pytest.approx(3.15e8)
    assert w.ship_wrench(2.5)[2] == pytest.approx(0.0, abs=1e-3)
    assert w.wire_target_length == 10.0 and w.wire_length == 2.5 and not w.station_keeping


@pytest.mark.slow      # a 14 s p2p run to its hold (~2-5 s)
def test_p2p_stops_after_the_transport_and_holds_the_joints():
    summary, tr, sim = run(load_scenario("p2p", duration=14.0), mode="thesis")
    assert tr.fsm_states == ["CRANE_TRANSPORT", "STANDBY"]
    assert tr.fsm_times[1] == pytest.approx(10.0)                       # Table 7 t_f
    assert not summary.landed
    np.testing.assert_allclose(sim.joint_rates, 0.0, atol=1e-12)


def test_fsm_end_after_goes_to_standby_with_the_reason():
    fsm = LoadingFSM(load_fsm_params(), end_after=State.CRANE_TRANSPORT)
    fsm.update(0.0, FsmInputs(start=True))
    assert fsm.update(10.0, FsmInputs(transport_done=True)) is State.STANDBY
    assert fsm.reason.endswith("scenario ends after CRANE_TRANSPORT")
    with pytest.raises(ValueError, match="end_after must be"):
        LoadingFSM(load_fsm_params(), end_after=State.HOLD)


def test_infinite_sway_timer_keeps_sway_compensation():
    p = dataclasses.replace(load_fsm_params(), sway_time_max=math.inf)
    fsm = LoadingFSM(p)
    fsm.start_in(0.0, State.SWAY_COMPENSATION, "test")
    assert fsm.update(1e6, FsmInputs()) is State.SWAY_COMPENSATION
    with pytest.raises(ValueError, match="sway_time_max must be > 0"):
        dataclasses.replace(p, sway_time_max=0.0)


def test_winch_lowers_to_the_commanded_length():
    p = load_params()
    w = WinchTick(p, 0.02, load_winch_params(), target_length=10.0)
    w.tick(0.0, wire_control=True, wire_length=2.5, tip_z=20.0, target=(0.0, 20.0, 7.69))
    assert w.controller.target_length == 10.0
    with pytest.raises(ValueError, match="target wire length must be a positive"):
        WinchTick(p, 0.02, load_winch_params(), target_length=-1.0)


def test_crane_without_station_keeping_stands_still():
    p = load_params()
    cp = load_crane_control_params()
    c = CraneTick(p, 0.02, cp, TransportPlanner(ShipCraneModel(p), cp.transport, load_point_to_point_tables()["table8"]),
                  station_keeping=False)
    out = c.tick(0.0, state="WIRE_CONTROL", since=0.0,
                 enabled={"transport": False, "sway": False, "station_keeping": True, "wire_control": True},
                 eta=[0, 0, 7.36, 0, 0, 0], nu=np.zeros(6), q=[math.pi, 0.663, -0.995],
                 spreader=[-21.0, 0.0, 15.0], target=(0.0, 20.0, 7.69))
    np.testing.assert_array_equal(out.joint_rates, 0.0)


BASE = "duration: 10\ninitial: {joints: [1, 0.6, -1], wire_length: 5}\ntarget: [0, 20, 7.69]\n"


@pytest.mark.parametrize("extra, fragment", [
    ("fsm_end: LANDED\n", "fsm_end: must be one of"),
    ("fsm_start: WIRE_CONTROL\nfsm_end: CRANE_TRANSPORT\n", "fsm_end: CRANE_TRANSPORT comes before fsm_start WIRE_CONTROL"),
    ("sway_time_max: -3\n", "sway_time_max: must be > 0 s"),
    ("wire_target_length: ten\n", "wire_target_length: must be a number"),
    ("station_keeping: 'yes'\n", "station_keeping: must be true or false"),
    ("controller: {mode: fast}\n", "controller.mode: must be one of thesis, improved"),
    ("controller: {table: table7}\n", "controller.table: unknown key"),
    ("choices: just one string\n", "choices: must be a list"),
    ("params: missing.yaml\n", "params: file not found"),
    ("wobble: 1\n", "wobble: unknown key"),
    ("excitation:\n  - {kind: sinusoid, body: ship, axis: z, amplitude: 1, period: 5, phase: up}\n",
     r"excitation\[0\].phase: must be a number"),
])
def test_bad_new_scenario_keys(tmp_path, extra, fragment):
    f = tmp_path / "bad.yaml"
    f.write_text(BASE + extra)
    with pytest.raises(ScenarioError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        load_scenario(str(f))


def test_bad_initial_joints_word_and_unreachable_setpoint(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(BASE.replace("[1, 0.6, -1]", "somewhere"))
    with pytest.raises(ScenarioError, match="initial.joints: must be 3 numbers or at_tip_setpoint, got 'somewhere'"):
        load_scenario(str(f))
    f.write_text(BASE.replace("[1, 0.6, -1]", "at_tip_setpoint").replace("[0, 20, 7.69]", "[0, 60, 7.69]"))
    with pytest.raises(ScenarioError, match="at_tip_setpoint: .*beyond the crane's reach"):
        load_scenario(str(f))
