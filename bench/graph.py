"""Node-graph speed of the integrated scenario: real-time factor in-process and
multi-process, time and messages per tick, recording overhead, peak memory.

Runs ``loading_run`` as a user would (a subprocess per configuration), takes the graph's
own wall time (first tick to completion, printed by loading_run) and the bag's message
count, and reports medians over ``--repeats`` runs.
"""
from __future__ import annotations

import argparse
import re
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

WALL = re.compile(r"sim time ([\d.]+) s, wall time ([\d.]+) s")


def run(args: list[str], bag: Path | None) -> tuple[float, float, int, float]:
    """(sim s, wall s, messages in the bag, peak RSS MiB of the launcher and its children)."""
    cmd = [sys.executable, "-m", "revolt_sim_node.runs.launcher", "--quiet", *args]
    cmd += ["--bag", str(bag)] if bag is not None else ["--no-bag"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    rss = max(before, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) / 1024.0
    m = WALL.search(out.stdout)
    if out.returncode != 0 or m is None:
        raise RuntimeError(f"loading_run {' '.join(args)} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")
    messages = 0
    if bag is not None:
        from bags.reader import BagReader
        messages = sum(t.count for t in BagReader(bag).summary().topics)
    return float(m.group(1)), float(m.group(2)), messages, rss


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="bench_graph_"))
    rows = {}
    configs = [("in-process, recorded", ["--in-process"], True), ("in-process, not recorded", ["--in-process"], False),
               ("multi-process, recorded", [], True), ("multi-process, not recorded", [], False)]
    for name, extra, record in configs:
        walls, sims, msgs, rss = [], [], [], []
        for i in range(args.repeats):
            s, w, n, r = run(extra, tmp / f"{len(rows)}-{i}.mcap" if record else None)
            sims.append(s)
            walls.append(w)
            msgs.append(n)
            rss.append(r)
        sim, wall = statistics.median(sims), statistics.median(walls)
        ticks = round(sim / 0.02)
        rows[name] = {"rtf": sim / wall, "ms_per_tick": wall / ticks * 1e3,
                      "messages_per_tick": statistics.median(msgs) / ticks if record else float("nan"),
                      "peak_rss_mib": max(rss)}
        print(f"{name:<28} real-time factor {sim / wall:5.1f}x, {wall / ticks * 1e3:5.2f} ms per 20 ms tick"
              + (f", {rows[name]['messages_per_tick']:.1f} recorded messages per tick" if record else "")
              + f", peak RSS {max(rss):.0f} MiB  (median of {args.repeats})", flush=True)
    for mode in ("in-process", "multi-process"):
        rec, bare = rows[f"{mode}, recorded"], rows[f"{mode}, not recorded"]
        rows[f"{mode} recording overhead"] = rec["ms_per_tick"] / bare["ms_per_tick"] - 1.0
        print(f"recording overhead, {mode}: {rows[f'{mode} recording overhead'] * 100:+.0f} % of the run's wall time")
    return rows


if __name__ == "__main__":
    main()
