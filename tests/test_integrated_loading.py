"""The integrated case (§8.5, ideal conditions, Table 8) closed on the plant without ROS:
the same tick code the node graph runs (loading_runs.closed_loop), thesis and improved."""
import numpy as np
import pytest

from loading_runs.closed_loop import run
from loading_runs.scenario import load_scenario

ORDER = ["CRANE_TRANSPORT", "SWAY_COMPENSATION", "WIRE_CONTROL", "STANDBY"]


@pytest.fixture(scope="module")
def results():
    sc = load_scenario("integrated")
    return {mode: run(sc, mode=mode) for mode in ("thesis", "improved")}


@pytest.mark.parametrize("mode", ["thesis", "improved"])
@pytest.mark.slow      # the module's two whole integrated runs, thesis and improved (~5-13 s)
def test_visits_the_four_states_in_order_with_the_sway_timer(results, mode):
    summary, trace, sim = results[mode]
    assert trace.fsm_states == ORDER
    assert summary.landed and np.all(np.isfinite(sim.state))
    # sway timer t_max = 15 s, to one control period
    start = summary.phase_start
    np.testing.assert_allclose(start["WIRE_CONTROL"] - start["SWAY_COMPENSATION"], 15.0, atol=0.021)


@pytest.mark.slow      # the module's two integrated runs (~5-13 s)
def test_improved_mode_meets_the_quality_targets(results):
    """Quality targets: touchdown within 2 cm of the container top, overshoot <= 2 cm, residual
    sway at touchdown <= 5 cm, touchdown before 45 s (the thesis: ~45 s, ~10 cm, swinging)."""
    s, _, _ = results["improved"]
    print("\n" + "\n".join(s.lines()))
    assert s.landing_error < 0.02
    assert s.overshoot <= 0.02
    assert s.residual_sway <= 0.05
    assert s.touchdown_time < 45.0


@pytest.mark.slow      # the module's two integrated runs (~5-13 s)
def test_thesis_mode_lands_off_centre_and_swinging(results):
    """The thesis' law (competing sway and station-keeping integrators, abrupt switch) lands,
    but off-centre and still swinging (§8.5.3 'still oscillates in x and y').  The bounds
    document that behaviour and fail if thesis mode silently changes."""
    s, _, _ = results["thesis"]
    print("\n" + "\n".join(s.lines()))
    assert 0.05 < s.landing_error_xy < 0.5
    assert 0.05 < s.residual_sway < 0.5


@pytest.mark.slow      # a third integrated run, 30 s longer: the slowest of make test-fast's in-process tests
def test_spreader_stays_down_after_touchdown():
    """Once the container carries the spreader the ship rights itself (~3.5 deg here) and the
    tip rises ~1 m; the winch keeps the wire slack so the spreader is not lifted off again."""
    sc = load_scenario("integrated")
    s, tr, _ = run(sc, mode="improved", settle=30.0)
    t = np.array(tr.t)
    bottom = np.array(tr.spreader)[:, 2] - 0.5 * 0.3048
    after = t > s.touchdown_time + 1.0
    assert t[-1] > s.touchdown_time + 29.0
    # resting: the contact is compressed (bottom below the top); 1 mm would already be a lift-off
    assert np.max(bottom[after] - sc.target[2]) < 0.001
    assert np.degrees(np.ptp(np.array(tr.roll)[after])) > 2.0   # the ship really did right itself
