"""The berth's limits (revolt_model/berth.py): a line above its MBL, a fender beyond its working
range (over-compressed, or the hull off it by more than the tolerance) and the ship's motions
beyond PIANC's criteria, each judged on constructed poses of the thesis ship at the quay; the
scenario key ``berth_limits``; and a short moored run whose berth fails: the simulator's WARN
in the run's messages, the summary's line, and the sweep's outcome ``berth``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from revolt_model import Simulation
from revolt_model.berth import BerthLimits, BerthLimitsError, BerthMonitor
from revolt_model.mooring import mooring_state
from loading_runs.scenario import ScenarioError, load_scenario

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def moored(params):
    return Simulation(params, mooring="quay")


def _monitor(moored, limits=BerthLimits(), window_start=0.0):
    return BerthMonitor(limits, moored.mooring, moored.params.ship.cog_body, window_start)


def _loads(eta, m):
    s = mooring_state(eta, np.zeros(6), m)
    return s.tensions, s.fender_compression


def _away(moored, dy):
    """The berthed pose moved ``dy`` along world y (negative: off the quay)."""
    eta = moored.mooring.pose.copy()
    eta[1] += dy
    return eta


def test_a_line_above_its_mbl_is_reported_and_one_below_it_is_not(moored):
    """The ship pulled off the quay step by step (the lines stretch): at each pose the monitor
    reports exactly the lines whose tension (mooring_state, the kernel's rule) is above the MBL,
    each once, naming the line; there are poses on both sides of the MBL."""
    m = moored.mooring
    below = above = 0
    for dy in np.linspace(-0.05, -3.0, 60):
        eta = _away(moored, dy)
        s = mooring_state(eta, np.zeros(6), m)
        mon = _monitor(moored, BerthLimits(fender_gap=math.inf, sway=math.inf))
        got = {e.key for e in mon.update(1.0, eta, s.tensions, s.fender_compression)}
        want = {f"line:{n}" for n, t in zip(m.line_names, s.tensions) if t > m.line_mbl}
        assert got == want, (dy, s.tensions, got)
        below += not want
        above += bool(want)
        if want:
            e = mon.exceeded[0]
            assert e.value > e.limit == pytest.approx(m.line_mbl, rel=1e-12) and "MBL" in e.text
            assert mon.update(1.02, eta, s.tensions, s.fender_compression) == []            # once per line
    assert below and above, (below, above)
    # a stricter limit (OCIMF MEG4's working load limit, 0.5 MBL) reports earlier
    eta = _away(moored, -1.0)
    s = mooring_state(eta, np.zeros(6), m)
    strict = _monitor(moored, BerthLimits(line_utilisation=0.5, fender_gap=math.inf, sway=math.inf))
    half = {e.key for e in strict.update(1.0, eta, s.tensions, s.fender_compression)}
    assert half == {f"line:{n}" for n, t in zip(m.line_names, s.tensions) if t > 0.5 * m.line_mbl}


def test_the_compiled_loads_are_the_telemetrys_tensions_and_compressions(moored):
    """``QuayMooring.loads`` (compiled, checked every tick) and ``mooring_state`` (telemetry) are
    the same rules: equal to 1e-9 relative (N) and 1e-12 m in 200 random moving states."""
    m = moored.mooring
    rng = np.random.default_rng(11)
    for _ in range(200):
        eta = m.pose + rng.normal(0, [0.3, 0.3, 0.1, 0.02, 0.005, 0.01])
        nu = rng.normal(0, [0.1, 0.1, 0.1, 0.01, 0.01, 0.01])
        T, d = m.loads(eta, nu)
        s = mooring_state(eta, nu, m)
        assert np.allclose(T, s.tensions, rtol=1e-9, atol=1e-6) and np.allclose(d, s.fender_compression, rtol=0,
                                                                                  atol=1e-12)


def test_a_fender_beyond_its_rated_deflection_or_left_by_more_than_the_tolerance_is_reported(moored):
    """Pushed towards the quay the fenders compress by the push (plus their ~mm pre-compression):
    beyond the rated deflection (0.40 m) it is reported, within it not; pulled off the quay the
    hull leaves them: a gap above the tolerance (0.30 m) is reported, below it not."""
    m = moored.mooring
    rated = m.fender_rated_deflection
    quiet = BerthLimits(sway=math.inf)
    for dy, key in ((0.9 * rated, None), (1.05 * rated, "fender_compression"), (-0.25, None), (-0.35, "fender_gap")):
        eta = _away(moored, dy)
        s = mooring_state(eta, np.zeros(6), m)
        mon = _monitor(moored, BerthLimits(line_utilisation=math.inf, sway=math.inf))
        got = [e.key for e in mon.update(2.0, eta, s.tensions, s.fender_compression)]
        assert got == ([key] if key else []), (dy, s.fender_compression, got)
    eta = _away(moored, -0.35)
    mon = _monitor(moored, quiet)
    mon.update(2.0, eta, *_loads(eta, m))
    assert mon.peak_gap == pytest.approx(0.35 - m.fender_precompression.max(), abs=0.01)


def _roll_series(moored, amplitude_deg, window_start=0.0, t0=0.0):
    """A monitor fed one roll period (10 s, 20 ms ticks) of φ = φ0 + A sin(ω t) about the berth."""
    mon = _monitor(moored, BerthLimits(line_utilisation=math.inf, fender_gap=math.inf), window_start)
    eta0 = moored.mooring.pose
    for t in np.arange(0.0, 10.0, 0.02):
        eta = eta0.copy()
        eta[3] += math.radians(amplitude_deg) * math.sin(2 * math.pi * t / 10.0)
        mon.update(t0 + t, eta, *_loads(eta, moored.mooring))
    return mon


def test_a_motion_beyond_pianc_is_reported_and_one_within_it_is_not(moored):
    """Roll ±1.4° (2.8° peak-to-peak) is within PIANC's 3° for container ships; ±1.6° (3.2°) is
    not, and the reported value is the peak-to-peak over the window (to 1e-6 deg: the sampled
    sine's peaks at the ticks are exact); motions before the window start do not count; sway is
    zero-to-peak from the berthed CoG (a 0.7 m offset off the quay exceeds PIANC's 0.6 m)."""
    assert [e.key for e in _roll_series(moored, 1.4).exceeded if e.key == "roll"] == []
    mon = _roll_series(moored, 1.6)
    roll = [e for e in mon.exceeded if e.key == "roll"]
    assert len(roll) == 1 and roll[0].limit == 3.0
    value = dict((n, v) for n, v, _ in mon.motions())["roll"]
    assert value == pytest.approx(3.2, abs=1e-6)
    assert not [e for e in _roll_series(moored, 1.6, window_start=100.0).exceeded if e.key == "roll"]
    # sway: zero-to-peak from the berthed position
    mon = _monitor(moored, BerthLimits(line_utilisation=math.inf, fender_gap=math.inf))
    for dy in (-0.5, -0.7):
        eta = _away(moored, dy)
        out = mon.update(5.0, eta, *_loads(eta, moored.mooring))
        assert [e.key for e in out] == ([] if dy == -0.5 else ["sway"])
    assert dict((n, v) for n, v, _ in mon.motions())["sway"] == pytest.approx(0.7, abs=1e-9)


def test_the_limits_default_to_piancs_container_figures_and_a_scenario_may_replace_them(tmp_path):
    lim = BerthLimits()
    assert (lim.surge, lim.sway, lim.heave, lim.roll, lim.pitch, lim.yaw) == (1.0, 0.6, 0.8, 3.0, 1.0, 1.0)
    assert load_scenario("integrated_waves").berth_limits == lim
    sc = load_scenario("integrated_waves", overrides={"berth_limits.roll": 6.0, "berth_limits.line_utilisation": 0.5})
    assert sc.berth_limits.roll == 6.0 and sc.berth_limits.line_utilisation == 0.5 and sc.berth_limits.heave == 0.8
    with pytest.raises(ScenarioError, match="berth_limits.roll: must be > 0 deg"):
        load_scenario("integrated_waves", overrides={"berth_limits.roll": -1})
    with pytest.raises(ScenarioError, match="unknown key"):
        load_scenario("integrated_waves", overrides={"berth_limits.swell": 1})
    with pytest.raises(ScenarioError, match="needs the ship moored"):
        load_scenario("integrated", overrides={"berth_limits.roll": 6.0})
    with pytest.raises(BerthLimitsError, match="must be a mapping"):
        BerthLimits.from_mapping([1, 2])


@pytest.fixture(scope="module")
def short_run():
    """The short moored landing of tests/data at Hs 1 m, Tp 5 s (heave limit 0.05 m: the one limit
    this sea crosses): its diagnostics and summary."""
    from loading_runs.closed_loop import ClosedLoop
    from msgs_py import topics as T
    from msgs_py.codecs import decode_diagnostic_array

    diags = []

    def record(spec, data):
        if spec is T.DIAGNOSTICS:
            diags.extend(decode_diagnostic_array(data)[1])

    sc = load_scenario(str(DATA / "short_landing_waves.yaml"), overrides={"sea_state.hs": 1.0, "sea_state.tp": 5.0})
    loop = ClosedLoop(sc, record=record)
    return loop.run(), diags


def test_a_run_beyond_a_berth_limit_warns_once_on_diagnostics_and_says_so_in_its_summary(short_run):
    summary, diags = short_run
    warns = [d for d in diags if d[2].startswith("berth limit exceeded")]
    assert len(warns) == 1 and warns[0][0] == 1 and "heave" in warns[0][2]       # level 1: WARN
    finished = dict(next(d for d in diags if d[2] == "finished")[4])
    assert finished["berth_ok"] == "false" and finished["berth_exceeded"] == "heave"
    assert float(finished["berth_heave"]) > 0.05
    assert not summary.berth.ok and summary.berth.reason == warns[0][2]
    line = next(x for x in summary.lines() if x.startswith("berth"))
    assert line.startswith("berth OUT of its limits (1): heave") and "heave p-p" in line


@pytest.mark.slow      # a sweep case in waves: ~2.4 s of CPU, among make test-fast's slowest
def test_a_run_beyond_a_berth_limit_is_a_berth_failure_in_the_sweep(tmp_path):
    """The same run as a sweep case: its outcome is ``berth`` (the berth, not the crane, failed,
    whatever the landing did: here the swinging spreader ends on the flippers' tips, beyond
    their capture), not a success; its berth figures and summary file are in the row."""
    from loading_runs.sweep import CaseTask, make_cases, run_case, SweepSpec
    spec = SweepSpec(str(DATA / "short_landing_waves.yaml"), (("sea_state.hs", (1.0,)), ("sea_state.tp", (5.0,))), 1, 0)
    case = make_cases(spec, {"sea_state": {}})[0]
    sc = load_scenario(spec.scenario, overrides=case.overrides)
    row = run_case(CaseTask(case, sc, kinds={"sea_state.hs": "number", "sea_state.tp": "number"}, out=str(tmp_path)))
    assert row["outcome"] == "berth" and not row["success"], row
    assert row["reason"].startswith("berth limit exceeded") and row["berth_exceeded"] == "heave"
    assert row["berth_heave"] > 0.05
    text = (tmp_path / row["summary"]).read_text()
    assert "berth OUT of its limits" in text and row["bag"] == ""


@pytest.mark.slow
def test_integrated_waves_as_shipped_is_beyond_its_berths_limits_and_says_so():
    """The moored integrated job in its sea (Hs 1 m, Tp 7 s, wind and current onto the quay),
    run to its completion: the berth check reports a line above its MBL and the hull off its
    fenders by more than the tolerance (what tests/test_mooring.py measures: the fenders
    rectifying the first-order sway, the crane's heel), and the PIANC roll criterion (the
    crane's load heels the ship ~13 deg); the summary says so; the job itself lands."""
    from loading_runs.closed_loop import ClosedLoop

    loop = ClosedLoop(load_scenario("integrated_waves"), trace=False)
    s = loop.run()
    b = s.berth
    keys = b.figures["berth_exceeded"].split(",")
    print(f"\nberth: exceeded {keys}; " + ", ".join(f"{k} {v}" for k, v in b.figures.items() if k != "berth_exceeded"))
    assert s.landed and not b.ok
    assert any(k.startswith("line:") for k in keys) and "fender_gap" in keys and "roll" in keys
    assert float(b.figures["berth_peak_line_utilisation"]) > 1.0
    assert float(b.figures["berth_peak_fender_gap"]) > 0.30 and float(b.figures["berth_roll"]) > 3.0
    assert any(x.startswith("berth OUT of its limits") for x in s.lines())
