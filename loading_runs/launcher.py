"""``loading_run``: start the whole node graph for a scenario, watch it, print a summary.

Like a ROS 2 launch file, but self-contained (there is no ``ros2 launch`` on PyPI):

* one process per node by default (``revolt_sim_node``, ``crane_control_node``,
  ``winch_node``, ``fsm_node``), started with ``--ros-args --params-file RUN_DIR/params.yaml``
  and logging to ``RUN_DIR/<node>.log``; ``--in-process`` puts every node on one executor;
* a run's files land in one folder, ``runs/<scenario>-<time>/`` under the working directory
  (``--output-root`` for another root, ``--run-dir`` for the folder itself): its bag
  ``<scenario>.mcap``, ``summary.txt``, the node logs, ``params.yaml`` and the scenario the nodes
  read (``scenario.json``, ``scenario-revolt_sim_node.json``: validated here once, so that no node
  process imports the schema); a folder that cannot be written is refused before anything starts;
* the run is isolated: localhost-only discovery and a fresh random ROS domain id
  (``--domain-id`` to choose), so it neither hears nor disturbs other graphs;
* a monitor node collects what the summary needs and ends the run when the FSM is back in
  STANDBY after wire control (plus ``--settle`` s), or at ``--duration``;
* a child that dies is reported by name and the run exits non-zero, with the bag finalised
  and summarised; ``--keep-going`` lets the rest of the graph run on (the simulator holds a
  dead controller's actuators, the FSM goes to HOLD) so the node can be restarted by hand
  (``python -m <module> --ros-args --params-file RUN_DIR/params.yaml`` with the run's
  ``ROS_DOMAIN_ID``; every child's pid is in ``RUN_DIR/<node>.pid``) and the operation
  resumed with ``/fsm/resume``;
* ``--respawn NODE`` (repeatable; crane_control_node, winch_node) restarts NODE
  ``--respawn-delay`` s after it dies, as ROS 2 launch's ``respawn`` does: the same command line
  and environment, so the new process streams to the bag like the first (with the default
  recorder and no ``--foxglove``; a node restarted by hand publishes over DDS, and the recorder
  hears it only once discovery has matched it: seconds of its messages can be missing from the
  bag); the FSM stays in HOLD until ``/fsm/resume``; the death is reported and the run exits
  non-zero as without it;
* ``--recorder process`` records in a ``bag_record`` child: if it dies the simulation goes
  on and the bag's completed chunks are recovered at the end (``<bag>-recovered.mcap``);
* ``--without NODE`` (repeatable) does not start NODE: the run waits up to
  ``--start-timeout`` s for an external node publishing its topics (docs/interfaces.md),
  then starts; an external controller that never answers is held by the simulator's
  watchdog and the FSM goes to HOLD, naming its topic;
* ``--realtime``: tick 0 is answered by every node first, then the simulation runs at wall
  speed; the summary reports the pace, the ticks' lateness and the late commands.
* ``--foxglove [PORT]`` serves the run live to Foxglove (:class:`bags.live.LiveServer`: a
  WebSocket server of the Foxglove SDK on ``127.0.0.1:8765`` unless ``--foxglove-host`` /
  PORT say otherwise; PORT 0 picks a free one): every topic with the bag's ``ros2msg`` schema
  and ``cdr`` bytes, taken from the recorder (or, with ``--no-bag`` / ``--recorder process``,
  from subscriptions of its own; no bag is written for it).

Every recorded run ends with the bag's completeness check (:mod:`bags.completeness`: each
per-tick topic has every tick of the run once, the file was closed cleanly): one line
``bag complete: N ticks on M tick topics, no gap``, or each problem with its topic and stamps.

Exit codes: 0 done (landed, for a scenario that lands; ran to its end otherwise), 1 no
touchdown / run failed / a child died / a lockstep run's bag incomplete (a gap, a duplicated
tick, not closed cleanly), 2 bad arguments or scenario.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import yaml

from bags.outputs import DEFAULT_ROOT as DEFAULT_OUTPUT_ROOT, OutputError, ensure_writable, run_folder
from bags.live import DEFAULT_HOST as DEFAULT_FOXGLOVE_HOST, DEFAULT_PORT as DEFAULT_FOXGLOVE_PORT
from msgs_py import ros_env
from revolt_sim_node.lockstep import START_TIMEOUT
from .graph import ALL_NODES, RESPAWNABLE, hand_over_scenarios, node_parameters
from msgs_py.version import add_version_argument
from .scenario import (ScenarioError, add_sea_state_arguments, add_switch_arguments, command_line_document,
                       document_yaml, scenario_from_args, scenario_listing)

def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="loading_run", description="Run a loading scenario through the ROS 2 node graph.",
        epilog="Exit codes: 0 the run did what the scenario asks and, in a lockstep run, its bag holds every "
               "tick once (the summary's 'bag complete' line; bag_info --check BAG checks a bag again); 1 a "
               "node died, the operation failed, or a lockstep run's bag has a gap or a duplicated tick or was "
               "not closed cleanly (each problem printed with its topic and stamps); 2 bad arguments or scenario.")
    ap.add_argument("--scenario", default="integrated",
                    help="scenario name (p2p, sway_x, sway_y, wire_lowering, integrated, ...: --list-scenarios) or YAML path")
    ap.add_argument("--list-scenarios", action="store_true", help="print every shipped scenario's name and a line "
                    "of its description, and exit")
    ap.add_argument("--show-scenario", default=None, metavar="NAME|PATH",
                    help="print the scenario's resolved YAML (its base: chain merged, the command line's --target, "
                         "--duration, switches and sea-state flags written in), and exit")
    add_version_argument(ap)
    ap.add_argument("--bag", default=None,
                    help="MCAP file to record every topic to (default <run folder>/<scenario>.mcap)")
    ap.add_argument("--no-bag", action="store_true", help="do not record (benchmarks: the summary then has timing only)")
    ap.add_argument("--in-process", action="store_true", help="run all nodes on one executor in this process")
    ap.add_argument("--realtime", action="store_true", help="pace the simulation to the wall clock")
    ap.add_argument("--target", nargs=3, type=float, metavar=("X", "Y", "Z"), help="container top centre (world, m)")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    add_switch_arguments(ap)
    add_sea_state_arguments(ap)
    ap.add_argument("--controller", choices=("thesis", "improved"), default=None,
                    help="controller mode (default: the scenario's controller.mode, else improved)")
    ap.add_argument("--settle", type=float, default=2.0, help="seconds to keep running after the operation completes")
    ap.add_argument("--domain-id", type=int, default=None,
                    help="ROS domain id (default: a random one reserved against other runs on this machine)")
    ap.add_argument("--keep-going", action="store_true",
                    help="a dead controller is reported but the run goes on (restart it and call /fsm/resume); "
                         "a dead revolt_sim_node or fsm_node still ends the run")
    ap.add_argument("--respawn", action="append", default=[], choices=RESPAWNABLE, metavar="NODE",
                    help="restart NODE when it dies (repeatable; one of " + ", ".join(RESPAWNABLE) +
                         "), then call /fsm/resume; the run still exits non-zero")
    ap.add_argument("--respawn-delay", type=float, default=1.0, metavar="S",
                    help="wall seconds between a node's death and its restart (--respawn; default 1)")
    ap.add_argument("--recorder", choices=("in-process", "process"), default="in-process",
                    help="record on the launcher's monitor node (default) or in a bag_record child process")
    ap.add_argument("--command-timeout", type=float, default=None,
                    help="simulator: wall seconds a lockstep tick waits for a command before it counts as missed")
    ap.add_argument("--watchdog-ticks", type=int, default=None,
                    help="simulator: missed ticks after which it holds a controller's actuators itself")
    ap.add_argument("--start-timeout", type=float, default=None,
                    help=f"wall seconds to wait for a node's first answer (tick 0) and for an external node's "
                         f"topics (default {START_TIMEOUT:g})")
    ap.add_argument("--without", action="append", default=[], choices=ALL_NODES, metavar="NODE",
                    help="do not start NODE (repeatable): an external node answers on its topics instead "
                         "(docs/interfaces.md); one of " + ", ".join(ALL_NODES))
    ap.add_argument("--clock-every", type=int, default=None,
                    help="simulator: ticks between /clock messages (default 1; lockstep uses message stamps)")
    ap.add_argument("--fsm-params", default=None, help="override file of fsm_node/params/fsm.yaml (limits, timer)")
    ap.add_argument("--foxglove", nargs="?", type=int, const=DEFAULT_FOXGLOVE_PORT, default=None, metavar="PORT",
                    help=f"serve the run live to Foxglove (WebSocket, default port {DEFAULT_FOXGLOVE_PORT}; 0: any free "
                         f"port); layout docs/foxglove-layout.json")
    ap.add_argument("--foxglove-host", default=None,
                    help="address the --foxglove server listens on (default 127.0.0.1: this machine only)")
    ap.add_argument("--output-root", default=None, metavar="DIR",
                    help=f"where each run gets its folder <scenario>-<time>/ with its bag, summary, node logs and "
                         f"parameters (default {DEFAULT_OUTPUT_ROOT}/ under the working directory)")
    ap.add_argument("--run-dir", default=None,
                    help="this run's folder itself, instead of a new one under --output-root")
    ap.add_argument("--quiet", action="store_true", help="print only the summary")
    ap.add_argument("--timing-json", default=None, metavar="FILE",
                    help="write the run's phase times to FILE (JSON; time.monotonic() marks, see GraphRun.timing)")
    return ap


def warn_shared_run_dir(run_dir: Path) -> bool:
    """Say on stderr if others may write ``run_dir`` (group or other write permission): the
    nodes read their parameters from it and the launcher the summary's series, so someone else
    could change a run's parameters or its summary (never run code: both files are plain
    data, YAML and ``.npz``, docs/safety.md "Security").  True if it warned."""
    mode = run_dir.stat().st_mode
    if mode & 0o022:
        print(f"loading_run: warning: run directory {run_dir} is writable by others (mode {mode & 0o7777:04o}): "
              f"they could change this run's parameters or summary; use a directory of your own", file=sys.stderr)
        return True
    return False


def main(argv=None) -> int:
    """``loading_run``: the exit code.  From the command line (``argv`` None) the process ends
    here, the bag closed and the summary printed, without the interpreter's teardown
    (:func:`msgs_py.ros.runtime.exit_now`: ~1 s of freeing modules at the end of every run)."""
    code = _main(argv, time.monotonic())
    if argv is None:
        from msgs_py.ros.runtime import exit_now
        exit_now(code)
    return code


def _main(argv, entered: float) -> int:
    args = build_parser().parse_args(argv)
    if args.list_scenarios:
        print(scenario_listing())
        return 0
    if args.show_scenario is not None:
        try:
            path, document = command_line_document(args.show_scenario, args)
        except ScenarioError as exc:
            print(f"loading_run: {exc}", file=sys.stderr)
            return 2
        print(f"# {path}, resolved (loading_run --show-scenario)")
        print(document_yaml(document), end="")
        return 0
    try:
        scenario = scenario_from_args(args)
    except ScenarioError as exc:
        print(f"loading_run: {exc}", file=sys.stderr)
        return 2
    if args.start_timeout is not None and not (args.start_timeout > 0.0 and args.start_timeout < float("inf")):
        print(f"loading_run: --start-timeout must be a positive number of seconds, got {args.start_timeout}",
              file=sys.stderr)
        return 2
    if args.clock_every is not None and args.clock_every < 1:
        print(f"loading_run: --clock-every must be >= 1 tick, got {args.clock_every}", file=sys.stderr)
        return 2
    if args.respawn and args.in_process:
        print("loading_run: --respawn restarts node processes; --in-process has none", file=sys.stderr)
        return 2
    if set(args.respawn) & set(args.without):
        print(f"loading_run: --respawn of a node the run does not start (--without): "
              f"{', '.join(sorted(set(args.respawn) & set(args.without)))}", file=sys.stderr)
        return 2
    if not (args.respawn_delay >= 0.0 and args.respawn_delay < float("inf")):
        print(f"loading_run: --respawn-delay must be a non-negative number of seconds, got {args.respawn_delay}",
              file=sys.stderr)
        return 2
    if args.bag is not None and Path(args.bag).suffix != ".mcap":
        print(f"loading_run: --bag must name an .mcap file, got {args.bag}", file=sys.stderr)
        return 2
    if args.foxglove_host is not None and args.foxglove is None:
        print("loading_run: --foxglove-host needs --foxglove", file=sys.stderr)
        return 2
    try:                             # refused before anything starts: a run that cannot record is not begun
        run_dir = ensure_writable(args.run_dir) if args.run_dir else run_folder(scenario.name, args.output_root)
        if args.run_dir:
            warn_shared_run_dir(run_dir)
        bag = Path(args.bag) if args.bag else run_dir / f"{scenario.name}.mcap"
        if not args.no_bag:
            ensure_writable(bag.parent)
    except OutputError as exc:
        print(f"loading_run: {exc}", file=sys.stderr)
        return 2
    lock = None
    if args.domain_id is None:       # reserved for this process's life (see ros_env.reserve_domain_id)
        args.domain_id, lock = ros_env.reserve_domain_id()
    env = ros_env.isolated_ros_env(args.domain_id)
    if args.timing_json:     # the node processes' own marks, beside the run's other files
        env[ros_env.TIMING_DIR_ENV] = str(run_dir)
    ros_env.apply_ros_env(env)
    try:
        params = hand_over_scenarios(node_parameters(args, scenario), run_dir)
    except ScenarioError as exc:
        print(f"loading_run: {exc}", file=sys.stderr)
        return 2
    params_file = run_dir / "params.yaml"
    params_file.write_text(yaml.safe_dump(params, sort_keys=False))
    configured = time.monotonic()
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    say(f"loading_run: scenario '{scenario.name}' ({scenario.thesis}), target {list(scenario.target)}, "
        f"domain {env['ROS_DOMAIN_ID']}, {'in-process' if args.in_process else 'one process per node'}, "
        f"{'real-time' if args.realtime else 'lockstep'}, "
        + (f"external: {', '.join(dict.fromkeys(args.without))}, " if args.without else "") + f"output in {run_dir}")

    from .monitor import GraphRun
    live = run = None
    try:
        if args.foxglove is not None:
            from bags.live import LiveServer, LiveServerError
            try:
                live = LiveServer(host=args.foxglove_host or DEFAULT_FOXGLOVE_HOST, port=args.foxglove)
            except (LiveServerError, OverflowError, ValueError) as exc:
                print(f"loading_run: --foxglove: {exc}", file=sys.stderr)
                return 2
            say(f"foxglove: live at {live.url} (Foxglove: Open connection > Foxglove WebSocket; "
                f"layout docs/foxglove-layout.json; web app {live.app_url()})")
        run = GraphRun(scenario=scenario, params=params, params_file=params_file, run_dir=run_dir, env=env,
                       in_process=args.in_process, bag=None if args.no_bag else bag, settle=args.settle, say=say,
                       keep_going=args.keep_going, recorder_process=args.recorder == "process",
                       external=tuple(dict.fromkeys(args.without)),
                       start_timeout=START_TIMEOUT if args.start_timeout is None else args.start_timeout,
                       live=live, respawn=tuple(dict.fromkeys(args.respawn)), respawn_delay=args.respawn_delay)
        run.timing["main"] = entered
        run.timing["configured"] = configured
        return run.run()
    finally:
        if live is not None:
            live.close()
        if lock is not None:
            lock.close()
        if args.timing_json and run is not None:
            Path(args.timing_json).write_text(json.dumps(run.timing_report(), indent=1) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
