"""Seeded chaos trials of the node graph: ``python -m bench.chaos --trials N --seed S``.

Each trial SIGKILLs one process of a ``loading_run`` (the simulator, a controller or the
recorder) at a seeded time, mode and sea, and checks the bag, the locked load, a respawned
controller and that the death was reported (:mod:`loading_runs.chaos`).  Prints a row per trial,
the totals and the counts per node, mode and sea; exits 1 on any violation.  ``--jsonl FILE``
appends one JSON line per trial as it ends (a long soak keeps what it has done).
"""
from __future__ import annotations

import argparse
import json
import shutil
import signal
import sys
import time
from collections import Counter
from dataclasses import asdict
from pathlib import Path

from loading_runs import chaos


def counts_lines(outcomes) -> list[str]:
    """The trials per node, mode, sea and scenario, and the violations per node."""
    lines = []
    for key in ("node", "mode", "sea", "scenario"):
        c = Counter(getattr(o.trial, key) for o in outcomes)
        lines.append(f"per {key}: " + ", ".join(f"{k} {n}" for k, n in sorted(c.items())))
    c = Counter(o.trial.node for o in outcomes if o.trial.respawn)
    lines.append("respawned: " + (", ".join(f"{k} {n}" for k, n in sorted(c.items())) or "none"))
    bad = Counter(o.trial.node for o in outcomes if o.violations())
    lines.append("violations per node: " + (", ".join(f"{k} {n}" for k, n in sorted(bad.items())) or "none"))
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.chaos", description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20, help="number of trials (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="the run's seed: every trial's seed is drawn from it")
    ap.add_argument("--root", default=None, help="folder of the trials' run folders (default: a new temp folder)")
    ap.add_argument("--keep", action="store_true", help="keep every trial's folder (default: only failed ones)")
    ap.add_argument("--jsonl", default=None, help="append one JSON line per trial to this file")
    args = ap.parse_args(argv)
    if args.trials < 1:
        ap.error("--trials must be >= 1")
    root = Path(args.root) if args.root else chaos.default_root()
    root.mkdir(parents=True, exist_ok=True)
    from msgs_py import ros_env
    ros_env.apply_ros_env(ros_env.isolated_ros_env())   # localhost discovery for the listener

    def on_sigterm(signum, frame):     # the running trial's launcher is killed on the way out (run_trial)
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, on_sigterm)
    # started in the background (`nohup ... &`), this process inherits SIGINT ignored, and so would
    # every launcher it starts: the SIGINT that ends a trial's run would be lost (the launcher
    # runs on until it is killed, its bag unfinished).  SIGINT handled, as a terminal would
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    print(f"chaos: {args.trials} trials, seed {args.seed}, run folders under {root}", flush=True)
    print(chaos.HEADER, flush=True)
    outcomes = []
    t0 = time.monotonic()
    for i, seed in enumerate(chaos.trial_seeds(args.seed, args.trials)):
        o = chaos.run_trial(chaos.plan_trial(seed, i), root)
        outcomes.append(o)
        print(chaos.row(o), flush=True)
        for v in o.violations():
            print(f"      {v} (folder {o.run_dir})", flush=True)
        if args.jsonl:
            rec = dict(asdict(o.trial), respawned=o.trial.respawn, t_kill=o.t_kill, bag=o.bag, load=o.load, respawn=o.respawn,
                       reported=o.reported, stop=o.stop, error=o.error, wall=round(o.wall, 2), exit_code=o.exit_code,
                       notes=o.notes, run_seed=args.seed)
            with open(args.jsonl, "a") as fh:
                fh.write(json.dumps(rec) + "\n")
        if not o.violations() and not args.keep:
            shutil.rmtree(o.run_dir, ignore_errors=True)
    print(chaos.totals_line(outcomes))
    for line in counts_lines(outcomes):
        print(line)
    print(f"wall {time.monotonic() - t0:.0f} s for {len(outcomes)} trials")
    return 1 if any(o.violations() for o in outcomes) else 0


if __name__ == "__main__":
    sys.exit(main())
