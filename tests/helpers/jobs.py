"""Loading-job scenarios for tests."""
from __future__ import annotations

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


def the_graph_job_meets_the_jobs_bounds(tmp_path: Path, name: str) -> None:
    """Run the job ``name`` through ``loading_run --in-process`` into a bag and assert the job's
    bounds on the bag's summary (tests/test_job_graph.py, tests/test_job_graph_load.py: one job
    a file, so that ``make test``'s two workers can run the two jobs side by side)."""
    import math
    import subprocess
    import sys

    from loading_runs.closed_loop import scenario_model_params
    from loading_runs.scenario import load_scenario
    from loading_runs.summary import summary_from_bag

    bag = tmp_path / f"{name}.mcap"
    out = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--output-root", str(tmp_path), "--in-process", "--quiet",
                          "--scenario", name, "--bag", str(bag)], capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout + out.stderr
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
