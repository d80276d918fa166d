"""The berth monitor's per-tick bookkeeping (revolt_model/berth.py, compiled, no allocation): over
a moving moored run its peaks and motion ranges are exactly numpy's reductions of what it was
fed, and its motions are the CoG's position and the Euler angles of each pose."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt_model import Simulation
from revolt_model.berth import BerthLimits, BerthMonitor
from revolt_model.rotations import rot_zyx


@pytest.fixture(scope="module")
def moored(params):
    return Simulation(params, mooring="quay")


def _series(m, n=400, seed=3):
    rng = np.random.default_rng(seed)
    etas = [m.pose + rng.normal(0, [0.3, 0.3, 0.1, 0.02, 0.005, 0.01]) * min(1.0, k / 200) for k in range(n)]
    nus = [rng.normal(0, [0.1, 0.1, 0.1, 0.01, 0.01, 0.01]) for _ in range(n)]
    return etas, [m.loads(e, v) for e, v in zip(etas, nus)]


def test_peaks_and_motion_ranges_are_numpys_reductions_of_the_ticks(moored, params):
    """Every limit strict enough to be exceeded: the peaks (tension per line, compression,
    gap) and the motions' min/max over the window equal np.max / np.min of the fed values
    and of ``motion()`` at the window's poses (exactly: the same numbers, compared), and each
    exceedance is reported once, at the first tick its value passes the limit."""
    m = moored.mooring
    etas, loads = _series(m)
    strict = BerthLimits(line_utilisation=0.15, fender_gap=0.05, surge=0.3, sway=0.2, heave=0.1, roll=0.5,
                         pitch=0.2, yaw=0.3)
    start = 2.0                                          # s: the ticks before it do not count for the motions
    mon = BerthMonitor(strict, m, params.ship.cog_body, start)
    times = 0.02 * np.arange(len(etas))
    reported = {}
    for t, eta, (T, d) in zip(times, etas, loads):
        for e in mon.update(float(t), eta, T, d):
            assert e.key not in reported, e.key
            reported[e.key] = e
    tensions = np.array([T for T, _ in loads])
    delta = np.array([d for _, d in loads])
    assert np.array_equal(mon.peak_tension, tensions.max(axis=0))
    assert mon.peak_compression == max(0.0, delta.max()) and mon.peak_gap == max(0.0, -delta.min())
    x = np.array([mon.motion(e) for t, e in zip(times, etas) if t + 1e-9 >= start])
    assert np.array_equal(mon._lo, x.min(axis=0)) and np.array_equal(mon._hi, x.max(axis=0))
    cap = strict.line_utilisation * m.line_mbl
    for k, name in enumerate(m.line_names):
        over = np.nonzero(tensions[:, k] > cap)[0]
        if over.size:
            assert reported[f"line:{name}"].t == pytest.approx(times[over[0]], abs=1e-12)
    assert {"fender_gap", "surge", "sway", "heave", "roll", "pitch", "yaw"} <= set(reported), sorted(reported)


def test_the_motion_is_the_cogs_position_and_the_euler_angles_in_degrees(moored, params):
    """motion(η) = (p + R(Θ) r_cog, φ, θ, ψ in degrees), to 1e-12 m (a 3-term product of a
    rotation and a CoG a few metres from the origin: rounding only) and exactly for the angles."""
    m = moored.mooring
    mon = BerthMonitor(BerthLimits(), m, params.ship.cog_body)
    for eta in _series(m, n=50)[0]:
        x = mon.motion(eta)
        np.testing.assert_allclose(x[:3], eta[:3] + rot_zyx(*eta[3:6]) @ params.ship.cog_body, rtol=0, atol=1e-12)
        assert [math.degrees(a) for a in eta[3:6]] == x[3:].tolist()
