"""Loading-job scenarios for tests."""
from __future__ import annotations

import functools
from pathlib import Path

from loading_runs.scenario import SCENARIO_DIR

#: The job's bounds per container and per job: m off the target, deg of yaw, m/s of impact,
#: peak tension / static hook load, deg of list.
LANDING_MAX, YAW_MAX, IMPACT_MAX, TENSION_FACTOR_MAX, LIST_MAX = 0.03, 1.0, 0.2, 1.5, 5.0
#: The job's pace where the pumps set it: the mean cycle within 20 % of the shortest they allow.
CYCLE_OVER_PUMP_MAX = 0.20


def one_move(tmp_path: Path) -> Path:
    """``job_unload_3`` reduced to its first move (container C1 from the deck to the quay), as a
    scenario file in ``tmp_path``; the three containers stay in the world."""
    text = (SCENARIO_DIR / "job_unload_3.yaml").read_text()
    head, job = text.split("\njob:\n")
    first = [line for line in job.splitlines() if "container: C1" in line]
    path = tmp_path / "one.yaml"
    path.write_text(head + "\njob:\n" + first[0] + "\n")
    return path


def run_rows(scenario, hook=None):
    """Step a headless loop of ``scenario`` to its end; per tick (t, state, list deg, tension N,
    hook mass kg, spreader vz m/s, twistlocks); ``hook(loop)`` may act between ticks."""
    import math

    from loading_runs.closed_loop import ClosedLoop

    loop = ClosedLoop(scenario)
    rows = []
    while loop.step():
        s = loop.sim
        rows.append((s.time, loop.last_decision.state, math.degrees(s.ship_pose[3]), s.wire_tension, s.hook_mass,
                     float(s.spreader_velocity[2]), loop.sim_tick.handling.state.phase))
        if hook is not None:
            hook(loop)
    return loop, rows


def lock_offsets(store):
    """A :func:`run_rows` hook: the yaw (deg) each box was locked at relative to the spreader
    (modulo a half turn: the twistlocks' ±1° rule on the spreader's actual yaw), by container."""
    import math

    def hook(loop):
        h = loop.sim_tick.handling
        cid = h.hooked
        if cid is not None and cid not in store:
            store[cid] = math.degrees(math.remainder(h.yard.get(cid).support.pose[3], math.pi))
    return hook


@functools.lru_cache(maxsize=3)
def headless_job(name):
    """One headless run of a whole job (~40-80 s), shared by the tests of one process: the loop,
    its rows (:func:`run_rows`), its summary and the yaw each box was locked at
    (:func:`lock_offsets`).  tests/test_job.py checks the job's bounds on it and
    tests/test_job_graph.py compares the graph's run of the same job with it (both files' tests
    of ``job_unload_3`` are in one ``xdist_group``: one worker, one run)."""
    from loading_runs.scenario import load_scenario

    offsets = {}
    loop, rows = run_rows(load_scenario(name), lock_offsets(offsets))
    return loop, rows, loop.summary(), offsets


def run_graph_job(folder: Path, name: str) -> tuple[str, Path]:
    """Run the job ``name`` through ``loading_run --in-process`` into a bag in ``folder``; the
    launcher's standard output and the bag."""
    import subprocess
    import sys

    bag = folder / f"{name}.mcap"
    out = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(folder), "--in-process", "--quiet",
                          "--scenario", name, "--bag", str(bag)], capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout, bag


def the_graph_job_meets_the_jobs_bounds(bag: Path, name: str) -> None:
    """Assert the job's bounds on the summary of ``bag``, the graph's run of the job ``name``
    (:func:`run_graph_job`; tests/test_job_graph.py, tests/test_job_graph_load.py: one job a
    file, so that ``make test``'s two workers can run the two jobs side by side)."""
    import math

    from loading_runs.closed_loop import scenario_model_params
    from loading_runs.scenario import load_scenario
    from loading_runs.summary import summary_from_bag

    scenario = load_scenario(name)
    s = summary_from_bag(bag, scenario, scenario_model_params(scenario))
    print("\n" + "\n".join(s.lines()))
    assert s.final_state == "STANDBY" and s.job_done
    assert len(s.job_results) == len(scenario.job) == len(s.job_moves)
    for cid, ex, ey, _, eyaw in s.job_results:
        assert math.hypot(ex, ey) <= LANDING_MAX and abs(eyaw) <= YAW_MAX, cid
    for m in s.job_moves:
        assert m.pick_impact <= IMPACT_MAX and m.set_down_impact <= IMPACT_MAX, m
        assert m.peak_load_factor <= TENSION_FACTOR_MAX, m
    assert abs(s.peak_roll_deg) <= LIST_MAX
    c = s.clearance
    assert c.samples > 0 and c.transport is not None and c.landing is not None   # measured, not vacuous
    assert c.transport_ok and c.no_contact
    assert c.self_pair.distance - c.step > c.self_required, c.self_pair
    cycles = [m.cycle_time for m in s.job_moves]
    mean = sum(cycles) / len(cycles)
    assert math.isfinite(s.pump_cycle), "a job with ballast is paced to its pump: the shortest cycle is printed"
    print(f"{name} through the graph: mean cycle {mean:.1f} s, the shortest the pump allows {s.pump_cycle:.1f} s "
          f"({100 * (mean / s.pump_cycle - 1):+.1f} %)")
    assert mean <= (1.0 + CYCLE_OVER_PUMP_MAX) * s.pump_cycle
