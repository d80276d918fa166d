"""CraneController: transport → feedback hand-over, heel-predicting IK, ship feed-forward."""
import math

import numpy as np
import pytest

from crane_control_node.config import DEFAULT_CRANE_CONTROL_FILE, load_crane_control_params
from crane_control_node.crane_controller import CraneController
from crane_control_node.inverse_kinematics import body_to_world
from crane_control_node.trajectory import load_point_to_point_tables
from revolt_sim_node.model import ShipCraneModel, load_params, static_equilibrium

PLANT = load_params()
MODEL = ShipCraneModel(PLANT)
THESIS = load_crane_control_params()
IMPROVED = load_crane_control_params(DEFAULT_CRANE_CONTROL_FILE.parent / "crane_control_improved.yaml")
TABLE8 = load_point_to_point_tables()["table8"]
DT = 0.02
ETA = np.array([0.0, 0.0, PLANT.ship.deck_height, 0.0, 0.0, 0.0])
Q0 = np.array([math.pi, 0.663, -0.995])


def _switch(params):
    """Transport for 12 s (slew still moving), then feedback; returns (weights, rates)."""
    c = CraneController(params, MODEL, DT, TABLE8)
    target = body_to_world(MODEL.crane_tip(TABLE8.q_f), ETA)
    c.start_transport(0.0, Q0, target, ETA, 5.0)
    tip = body_to_world(MODEL.crane_tip(Q0), ETA)
    kw = dict(q_c=Q0, R=np.eye(3), tip=tip, spreader=tip - [0, 0, 5.0], tip_setpoint=tip, ship_twist=np.zeros(6))
    out = [c.update(12.0 - DT, transport=True, sway=False, station_keeping=False, **kw)]
    out += [c.update(12.0 + k * DT, transport=False, sway=True, station_keeping=True, **kw) for k in range(200)]
    return np.array([o.handover_weight for o in out]), np.array([o.joint_rates for o in out]), out


def test_thesis_switches_abruptly():
    w, qd, out = _switch(THESIS)
    assert w[0] == 0.0 and np.all(w[1:] == 1.0)
    np.testing.assert_array_equal(out[1].transport_rates, 0.0)   # velocity profiles set to 0 (§8.5)
    assert abs(out[0].joint_rates[0]) > 0.05                      # slew was moving at 12 s


def test_improved_blends_over_the_handover_time():
    w, qd, out = _switch(IMPROVED)
    n = int(round(IMPROVED.sway_control.handover_time / DT))
    assert w[0] == 0.0 and w[1] == 0.0 and np.all(np.diff(w) >= 0) and w[n + 1] == 1.0
    # the slew rate does not jump: per sample it changes by at most the smoothstep's max
    # slope 1.875/T · dt = 1.25 % of the transport rate, plus 1 mrad/s for the feedback's own change
    assert np.abs(np.diff(qd[:, 0])).max() < 0.0125 * abs(qd[0, 0]) + 1e-3
    np.testing.assert_allclose(out[1].joint_rates, out[0].joint_rates, atol=2e-3)   # one period of transport


def test_predicted_ik_pose_puts_the_tip_on_target_at_the_static_heel():
    c = CraneController(IMPROVED, MODEL, DT, TABLE8)
    target = np.array([0.0, 20.0, 22.69])
    q_f = c.final_joints(Q0, target, ETA, 5.0)
    eq = static_equilibrium(PLANT, q_f, 5.0)
    eta_f = np.array([0.0, 0.0, eq.heave, eq.roll, eq.pitch, 0.0])
    # 10 fixed-point iterations contracting ~0.3x each: residual < 0.1 mm; 1 mm bound
    np.testing.assert_allclose(body_to_world(MODEL.crane_tip(q_f), eta_f), target, atol=1e-3)
    q_now = CraneController(THESIS, MODEL, DT, TABLE8).final_joints(Q0, target, ETA, 5.0)
    assert np.abs(q_f - q_now).max() > 1e-3        # the prediction really changes the answer


def test_feedforward_needs_the_ship_twist():
    c = CraneController(IMPROVED, MODEL, DT, TABLE8)
    tip = body_to_world(MODEL.crane_tip(Q0), ETA)
    with pytest.raises(ValueError, match="ship_twist"):
        c.update(0.0, q_c=Q0, R=np.eye(3), tip=tip, spreader=tip, tip_setpoint=tip, transport=False,
                 sway=True, station_keeping=True)


def test_everything_off_commands_zero():
    c = CraneController(THESIS, MODEL, DT, TABLE8)
    tip = body_to_world(MODEL.crane_tip(Q0), ETA)
    out = c.update(0.0, q_c=Q0, R=np.eye(3), tip=tip, spreader=tip, tip_setpoint=tip, transport=False,
                   sway=False, station_keeping=False)
    np.testing.assert_array_equal(out.joint_rates, 0.0)
    assert out.tip is None
