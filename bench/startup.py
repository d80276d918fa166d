"""Where a recorded ``loading_run``'s wall time goes: start-up, stepping and the end of the run.

Runs ``loading_run`` as a user would (a subprocess per run, in-process and multi-process
interleaved, each recording its bag), times the process from exec to exit, and splits that
wall time into phases with the run's own ``--timing-json`` marks and, in a multi-process run,
each node process's marks (``msgs_py.ros.runtime.node_main``).  Prints the median of every
phase over ``--runs`` whole-process runs per mode, then the biggest imports of the two entry
paths (``python -X importtime``: the launcher, and the simulator's node process).

    python -m bench.startup [--runs 5] [--scenario integrated] [--in-process | --multi-process]
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent

#: The phases (rows) of the table, as (name, what it holds).  A phase a mode does not have
#: (node processes in-process) is shown as "-".
PHASES = (
    ("interpreter + launcher imports", "exec to the launcher's main()"),
    ("scenario + parameters", "the scenario validated, the node parameters written"),
    ("node code imports", "in-process: the nodes' modules; multi-process: the slowest node process's "
                          "interpreter and imports, from its spawn"),
    ("node construction", "parameters, plant, hydrodynamic database, tick logic (the slowest node)"),
    ("DDS discovery", "every gate topic's publisher matched by the launcher, the bag writer ready"),
    ("start gate settle", "the launcher's settle before it opens the gate"),
    ("gate to first tick", "the simulator's own settle and tick 0 answered by the FSM"),
    ("stepping", "first tick to the last"),
    ("stop nodes", "the last tick to every node process exited (multi-process)"),
    ("bag finalise", "the bag writer drained and closed, the ROS context shut down"),
    ("summary", "the summary's figures from the recorded series"),
    ("completeness check", "the bag's every-tick-once check"),
    ("print + exit", "the summary printed, the interpreter's exit"),
)


def phases(marks: dict, node_marks: dict, exec_t: float, exit_t: float, in_process: bool) -> dict:
    """The wall seconds of each of :data:`PHASES` from one run's marks."""
    m = dict(marks, exec=exec_t, exit=exit_t)
    out = {"interpreter + launcher imports": m["main"] - m["exec"],
           "scenario + parameters": m["configured"] - m["main"]}
    if in_process or not node_marks:
        out["node code imports"] = m["imported"] - m["start"]
        out["node construction"] = m["nodes"] - m["imported"]
        ready = m["nodes"]
    else:
        slowest = max(node_marks.values(), key=lambda n: n["built"])
        out["node code imports"] = slowest["main"] - m["nodes"]
        out["node construction"] = slowest["built"] - slowest["main"]
        ready = slowest["built"]
    out["DDS discovery"] = m["matched"] - ready
    out["start gate settle"] = m["gate"] - m["matched"]
    out["gate to first tick"] = m["first_tick"] - m["gate"]
    out["stepping"] = m["end"] - m["first_tick"]
    out["stop nodes"] = m["children_stopped"] - m["end"]
    out["bag finalise"] = m["stopped"] - m["children_stopped"]
    out["summary"] = m["summarised"] - m["stopped"]
    out["completeness check"] = m["checked"] - m["summarised"]
    out["print + exit"] = m["exit"] - m["checked"]
    out["whole process"] = m["exit"] - m["exec"]
    out["start-up"] = sum(out[p] for p in START)           # exec to the first tick
    out["end of run"] = sum(out[p] for p in END)           # the last tick to exit
    return out


def run(scenario: str, in_process: bool, folder: Path) -> dict:
    """One recorded ``loading_run`` of ``scenario``: its phases (s)."""
    timing = folder / "timing.json"
    cmd = [sys.executable, "-m", "loading_runs.launcher", "--quiet", "--scenario", scenario,
           "--timing-json", str(timing), "--run-dir", str(folder)] + (["--in-process"] if in_process else [])
    t_exec = time.monotonic()
    # from the repository's root: ``python -m`` puts the working directory first on sys.path, so
    # this is the tree measured
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    t_exit = time.monotonic()
    if out.returncode != 0:
        raise RuntimeError(f"loading_run {' '.join(cmd[3:])} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")
    if "no gap" not in out.stdout:
        raise RuntimeError(f"loading_run {' '.join(cmd[3:])}: the bag is not complete:\n{out.stdout}")
    report = json.loads(timing.read_text())
    return phases(report["marks"], report.get("node_marks", {}), t_exec, t_exit, in_process)


def biggest_imports(statement: str, n: int = 10) -> list[tuple[str, float, float]]:
    """The ``n`` top-level packages that cost ``statement`` the most to import, as (package,
    cumulative s including what it imports, own s), from ``python -X importtime``."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-c", statement], capture_output=True, text=True,
                         check=True).stderr
    tops: dict[str, tuple[float, float]] = {}
    for line in err.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        own, cumulative, name = line[len("import time:"):].split("|")
        if not own.strip().isdigit():
            continue                     # the header line
        module = name.strip()
        top = module.split(".")[0]
        # a package's own line holds its cumulative time; the first import of it is the one paid
        if module == top and top not in tops:
            tops[top] = (int(cumulative) * 1e-6, int(own) * 1e-6)
    return sorted(((k, c, o) for k, (c, o) in tops.items()), key=lambda r: -r[1])[:n]


#: The phases before the first tick and after the last one (start-up, the end of the run).
START = tuple(p for p, _ in PHASES[:PHASES.index(("stepping", "first tick to the last"))])
END = tuple(p for p, _ in PHASES[PHASES.index(("stepping", "first tick to the last")) + 1:])


def medians(runs: list[dict]) -> dict:
    """The median of each phase over ``runs`` (and of each run's start-up and end)."""
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def table(results: dict, runs: int) -> str:
    modes = list(results)
    width = max(len(p) for p, _ in PHASES + (("*end of run (last tick to exit)*", ""),))
    lines = [f"| {'phase (median of ' + str(runs) + ' runs, s)':<{width}} | " + " | ".join(f"{m:>13}" for m in modes) + " |",
             f"|{'-' * (width + 2)}|" + "|".join("-" * 14 + ":" for _ in modes) + "|"]
    for name in [p for p, _ in PHASES] + ["start-up", "end of run", "whole process"]:
        cells = []
        for m in modes:
            vals = [r[name] for r in results[m] if name in r]
            cells.append(f"{statistics.median(vals):13.2f}" if len(vals) == len(results[m]) else f"{'-':>13}")
        label = {"whole process": "**whole process**", "start-up": "*start-up (exec to first tick)*",
                 "end of run": "*end of run (last tick to exit)*"}.get(name, name)
        lines.append(f"| {label:<{width}} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="whole-process runs per mode (default 5; the median is shown)")
    ap.add_argument("--scenario", default="integrated", help="scenario name or YAML path (default integrated)")
    only = ap.add_mutually_exclusive_group()
    only.add_argument("--in-process", action="store_true", help="only the in-process runs")
    only.add_argument("--multi-process", action="store_true", help="only the multi-process runs (the default mode)")
    ap.add_argument("--no-imports", action="store_true", help="skip the -X importtime listing")
    args = ap.parse_args(argv)
    if args.runs < 1:
        ap.error(f"--runs must be >= 1, got {args.runs}")
    modes = [m for m in ("in-process", "multi-process")
             if not (args.in_process and m != "in-process") and not (args.multi_process and m != "multi-process")]
    tmp = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    results: dict[str, list[dict]] = {m: [] for m in modes}
    with tqdm(total=args.runs * len(modes), desc="loading_run", unit="run") as bar:
        for i in range(args.runs):          # interleaved: a drifting machine hits both modes alike
            for m in modes:
                results[m].append(run(args.scenario, m == "in-process", tmp / f"{m}-{i}"))
                bar.update()
    print(f"\nscenario {args.scenario}, recorded; wall seconds, median of {args.runs} whole-process runs per mode\n")
    print(table(results, args.runs))
    out = {"phases": results, "medians": {m: medians(rs) for m, rs in results.items()}}
    if not args.no_imports:
        for label, statement in (("launcher (loading_run)", "import loading_runs.launcher"),
                                 ("simulator node process", "import revolt_sim_node.node")):
            rows = biggest_imports(statement)
            out[label] = rows
            print(f"\nbiggest imports of the {label} (python -X importtime -c '{statement}'; cumulative / own s):")
            for name, cumulative, own in rows:
                print(f"  {name:<24} {cumulative:6.3f}  {own:6.3f}")
    return out


if __name__ == "__main__":
    main()
