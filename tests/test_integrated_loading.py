"""The pure controllers and the FSM closing the loop on the plant: the thesis' integrated case
(§8.5, ideal conditions, Table 8) in thesis mode and in the improved mode."""

import numpy as np
import pytest

from crane_control_node.config import DEFAULT_CRANE_CONTROL_FILE, load_crane_control_params
from crane_control_node.crane_controller import CraneController
from crane_control_node.inverse_kinematics import tip_setpoint_above
from crane_control_node.trajectory import load_point_to_point_tables
from fsm_node.fsm import DEFAULT_FSM_FILE, FsmInputs, LoadingFSM, State, load_fsm_params
from revolt_sim_node.model import Simulation, load_params
from winch_node.winch_controller import WinchController, load_winch_params, wire_length_for_landing

PLANT = load_params()
IMPROVED_CRANE = DEFAULT_CRANE_CONTROL_FILE.parent / "crane_control_improved.yaml"
IMPROVED_FSM = DEFAULT_FSM_FILE.parent / "fsm_improved.yaml"


def _run(improved: bool, T=80.0):
    C = load_crane_control_params(IMPROVED_CRANE if improved else None)
    F = load_fsm_params(IMPROVED_FSM if improved else None)
    sim = Simulation(PLANT)                                # thesis start over the stern, 5 m wire
    sp, g = PLANT.spreader, PLANT.environment.gravity
    crane = CraneController(C, sim.model, sim.control_period, load_point_to_point_tables()["table8"])
    winch = WinchController(load_winch_params(), sim.control_period, static_stretch=sp.mass * g / PLANT.wire.EA)
    fsm = LoadingFSM(F)
    top = np.array(PLANT.container.top_centre)
    p_d = tip_setpoint_above(top, C.setpoint.tip_clearance)
    state = State.STANDBY
    sway = []
    for k in range(int(round(T / sim.control_period))):
        t, tip, rs = sim.time, sim.crane_tip, sim.spreader_position
        inputs = FsmInputs(tip_error=tuple(p_d - tip), spreader_clearance=rs[2] - 0.5 * sp.height - top[2],
                           wire_tension=sim.wire_tension, spreader_weight=sp.mass * g, start=(k == 0),
                           transport_done=crane.trajectory is not None and t - crane.t_transport >= crane.trajectory.duration)
        new = fsm.update(t, inputs)
        if new is State.CRANE_TRANSPORT and state is not State.CRANE_TRANSPORT:
            crane.start_transport(t, sim.joint_angles, p_d, sim.ship_pose, sim.wire_length)
        if new is State.STANDBY and k > 0:
            return fsm, rs, np.array(sway)
        state = new
        en = fsm.enabled
        cmd = crane.update(t, q_c=sim.joint_angles, R=sim.ship_rotation, tip=tip, spreader=rs, tip_setpoint=p_d,
                           transport=en.transport, sway=en.sway, station_keeping=en.station_keeping,
                           ship_twist=sim.ship_twist)
        payout = 0.0
        if en.wire_control:
            if not winch.started:
                winch.start(sim.wire_length, tip[2],
                            wire_length_for_landing(tip[2], top[2], sp.height, sp.mass, PLANT.wire.EA, g))
            payout = winch.update(sim.wire_length, tip[2]).payout_rate
        sway.append(np.r_[t, rs[:2] - tip[:2]])
        sim.step(cmd.joint_rates, payout)
    pytest.fail(f"no touchdown within {T} s; FSM in {fsm.state} since {fsm.state_since:.1f} s ({fsm.reason})")


@pytest.mark.parametrize("improved", [False, True])
def test_integrated_run_lands_the_spreader(improved):
    fsm, spreader, sway = _run(improved)
    assert [tr.target for tr in fsm.transitions] == [State.CRANE_TRANSPORT, State.SWAY_COMPENSATION,
                                                     State.WIRE_CONTROL, State.STANDBY]
    assert fsm.reason.startswith("touchdown")
    # sway timer: exactly t_max (to one control period of float round-off) after the switch
    t_sway, t_wire = fsm.transitions[1].t, fsm.transitions[2].t
    np.testing.assert_allclose(t_wire - t_sway, 15.0, atol=0.021)
    top = np.array(PLANT.container.top_centre)
    offset = np.hypot(*(spreader[:2] - top[:2]))
    last = sway[sway[:, 0] > sway[-1, 0] - 5.0]
    swing = np.abs(last[:, 1:3]).max()
    if improved:
        # the project's targets: land within 3 cm of the container centre, swinging < 1 cm
        assert offset < 0.03 and swing < 0.01
    else:
        # the thesis law lands, but off-centre and still swinging (§8.5.3 "still oscillates
        # in x and y"); these bounds document it and fail if thesis mode changes behaviour
        assert 0.05 < offset < 0.5 and 0.05 < swing < 0.5
