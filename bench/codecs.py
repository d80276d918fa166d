"""Per-tick raw codecs (:mod:`msgs_py.codecs`): µs per encode/decode call.

``python -m bench.codecs [--rounds N]``: for each codec, the median over N rounds of the
mean of 2000 calls (process CPU time, so other load on the machine counts less), with the
arguments the nodes pass (numpy arrays for vectors).  msgs_py/README.md has these figures
next to the hand-written codecs they replaced.
"""
from __future__ import annotations

import argparse
import statistics
import time
import timeit

import numpy as np


def cases() -> list[tuple[str, object]]:
    import msgs_py.codecs as C
    from msgs_py import topics as T
    from revolt_model import Simulation, load_params
    from loading_runs.scenario import load_scenario
    from revolt_sim_node.visualization import scene, sea_surface

    eta = np.array([1.0, 2.0, 0.1, 0.01, -0.02, 1.5])
    nu = np.array([0.5, 0.01, 0.0, 0.001, 0.002, 0.01])
    q, qd = np.array([3.1, 0.66, -0.99]), np.array([0.01, 0.02, 0.03])
    enabled = {"transport": True}
    prims = scene(Simulation(load_params()))
    waves = load_scenario("integrated_waves").wave_field(9.81)       # 200 components
    sea_prims = prims + [sea_surface(waves, 0.0, 0.0, 1.02)]
    odom = C.encode_odometry(1.02, eta[0:3], eta[3:6], nu[0:3], nu[3:6])
    joints = C.encode_crane_joint_state(1.02, q, qd)
    point = C.encode_point_stamped(1.02, q)
    fsm = C.encode_fsm_status(1.02, "CRANE_TRANSPORT", "target received", 0.04, enabled)
    from msgs_py.records import JOB_VALUES
    job, ticks = dict.fromkeys(JOB_VALUES, "1.25"), iter(range(10**9))

    def moving_job_status():
        """A job's status over a moving deck: the target and the reason's numbers new every tick."""
        k = next(ticks)
        job["target_z"] = repr(1.5 + 1e-4 * k)
        return C.encode_fsm_status(1.02, "LANDING", f"deck {1e-4 * k:.4f} m above the landing height", 0.04,
                                   enabled, job)
    return [
        ("encode odometry", lambda: C.encode_odometry(1.02, eta[0:3], eta[3:6], nu[0:3], nu[3:6])),
        ("decode odometry", lambda: C.decode_odometry(odom)),
        ("encode joint_state (crane q, qd)", lambda: C.encode_crane_joint_state(1.02, q, qd)),
        ("decode joint_state (crane joints)", lambda: C.decode_joint_state(joints, T.CRANE_JOINTS)),
        ("encode joint_rate_cmd", lambda: C.encode_joint_rate_cmd(1.02, qd)),
        ("encode winch_state", lambda: C.encode_winch_state(1.02, 2.5, 0.0, 14715.0)),
        ("encode point_stamped", lambda: C.encode_point_stamped(1.02, q)),
        ("decode point_stamped", lambda: C.decode_point_stamped(point)),
        ("encode clock", lambda: C.encode_clock(1.02)),
        ("encode joint_reference", lambda: C.encode_joint_reference(1.02, q, qd, qd)),
        ("encode fsm_status", lambda: C.encode_fsm_status(1.02, "CRANE_TRANSPORT", "target received", 0.04,
                                                          enabled)),
        ("encode fsm_status (job, moving deck)", moving_job_status),
        ("decode fsm_status", lambda: C.decode_fsm_status(fsm)),
        ("encode marker_array (5 primitives)", lambda: C.encode_marker_array(1.02, prims)),
        ("encode marker_array (+ sea, 384 points)", lambda: C.encode_marker_array(1.02, sea_prims)),
        ("sea surface (9 x 9 elevations)", lambda: sea_surface(waves, 0.0, 0.0, 1.02)),
        ("wave elevation at the probe", lambda: waves.elevation(0.0, 0.0, 1.02)),
        ("decode stamp_ns", lambda: C.decode_stamp_ns(odom)),
    ]


def main(argv=None) -> dict[str, float]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=41)
    args = ap.parse_args(argv)
    out = {}
    for name, fn in cases():
        fn()
        timer = timeit.Timer(fn, timer=time.process_time)
        out[name] = statistics.median(timer.timeit(2000) / 2000 * 1e6 for _ in range(args.rounds))
        print(f"{name:38s} {out[name]:7.2f} µs")
    return out


if __name__ == "__main__":
    main()
