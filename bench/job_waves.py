"""A job in waves, headless: the whole process's wall and CPU time for one run of the
``ClosedLoop`` (the four nodes' tick code, no ROS) and its real-time factor.

Each run is a fresh Python process (imports, model build, numba cache load, the run to its
end), timed from its start to its exit: wall, process CPU (user + system, from ``wait4``),
CPU per tick of the stepping alone, and × real time (simulated time / wall; and / CPU, the
steadier figure on a machine shared with other jobs).  Default: ``job_unload_3_waves``
(seed 1: three moves over a moving deck, moored, in waves and wind; 938 s simulated; the
target for sweeping sea states is >= 30x real time).

``--compare DIR`` runs another checkout of the project (a ``git worktree`` or a ``git
archive`` export of the code before a change) the same way, through ``PYTHONPATH=DIR``,
interleaved with this one (this, DIR, this, DIR, ...), and prints both medians side by side:
the child script uses only ``ClosedLoop``'s public API, so any version that has it runs.

    python -m bench.job_waves [--scenario job_unload_3_waves] [--repeats 3] [--ticks N]
        [--compare /path/to/other/checkout]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from .graph import load_average

#: Target for sweeping sea states: the whole process at >= 30x real time.
TARGET_FACTOR = 30.0

#: The child: one run, stepped to its end (or ``ticks``); prints one JSON line.
CHILD = r"""
import json, sys, time
from loading_runs.scenario import load_scenario
from loading_runs.closed_loop import ClosedLoop
name, ticks = sys.argv[1], int(sys.argv[2])
loop = ClosedLoop(load_scenario(name))      # as a sweep runs it: summary and trace kept
w0, c0 = time.perf_counter(), time.process_time()
k = 0
while (ticks <= 0 or k < ticks) and loop.step():
    k += 1
w, c = time.perf_counter() - w0, time.process_time() - c0
d = loop.last_decision
print(json.dumps({"ticks": k, "sim_time": loop.sim.time, "step_wall": w, "step_cpu": c, "state": d.state}))
"""


def run_once(root: Path, scenario: str, ticks: int) -> dict:
    """One child process running ``root``'s code: its JSON line plus wall and CPU of the whole process."""
    env = dict(os.environ, PYTHONPATH=str(root))
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", CHILD, scenario, str(ticks)], cwd=root, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate()
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"bench.job_waves: the run of {root} failed (exit {proc.returncode}):\n{err[-2000:]}")
    return json.loads(out.strip().splitlines()[-1]) | {"wall": wall}


def _children_cpu() -> float:
    import resource
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def measure(root: Path, scenario: str, ticks: int) -> dict:
    """:func:`run_once` with the child's CPU (the growth of this process's children's rusage)."""
    c0 = _children_cpu()
    r = run_once(root, scenario, ticks)
    r["cpu"] = _children_cpu() - c0
    r["factor_wall"] = r["sim_time"] / r["wall"]
    r["factor_cpu"] = r["sim_time"] / r["cpu"]
    r["cpu_per_tick"] = r["step_cpu"] / max(r["ticks"], 1)
    return r


def summarise(label: str, runs: list[dict]) -> dict:
    med = {k: statistics.median(r[k] for r in runs)
           for k in ("wall", "cpu", "cpu_per_tick", "factor_wall", "factor_cpu")}
    sim = runs[0]["sim_time"]
    print(f"{label}: {len(runs)} run(s), {runs[0]['ticks']} ticks ({sim:.1f} s simulated, ends {runs[0]['state']}); "
          f"median wall {med['wall']:.1f} s, CPU {med['cpu']:.1f} s, stepping CPU per tick "
          f"{1e3 * med['cpu_per_tick']:.2f} ms; {med['factor_wall']:.1f}x real time (wall), "
          f"{med['factor_cpu']:.1f}x (CPU)")
    return med


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="job_unload_3_waves")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each version (interleaved with --compare)")
    ap.add_argument("--ticks", type=int, default=0, help="stop after this many ticks (0: the run's end)")
    ap.add_argument("--compare", type=Path, default=None,
                    help="another checkout of the project to run the same way, interleaved")
    args = ap.parse_args(argv)
    here = Path(__file__).resolve().parent.parent
    roots = [("this checkout", here)]
    if args.compare is not None:
        if not (args.compare / "loading_runs" / "closed_loop.py").is_file():
            print(f"bench.job_waves: --compare {args.compare} is not a checkout of the project "
                  "(no loading_runs/closed_loop.py)", file=sys.stderr)
            raise SystemExit(2)
        roots.append((f"--compare {args.compare}", args.compare.resolve()))
    load0 = load_average()
    runs: dict[str, list] = {label: [] for label, _ in roots}
    for _ in range(args.repeats):
        for label, root in roots:
            runs[label].append(measure(root, args.scenario, args.ticks))
    print(f"{args.scenario}, whole process per run; load {load0} -> {load_average()}")
    meds = {label: summarise(label, runs[label]) for label, _ in roots}
    mine = meds["this checkout"]
    if len(roots) > 1:
        other = meds[roots[1][0]]
        print(f"this / other: {other['cpu'] / mine['cpu']:.2f}x less CPU, "
              f"{other['wall'] / mine['wall']:.2f}x less wall")
    met = mine["factor_wall"] >= TARGET_FACTOR
    print(f"target >= {TARGET_FACTOR:g}x real time (wall): {'met' if met else 'NOT met'}")
    return {"runs": runs, "medians": meds}


if __name__ == "__main__":
    main()
