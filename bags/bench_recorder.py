"""Benchmark: what recording costs a lockstep run (``python -m bags.bench_recorder``).

A stand-in for the simulator graph runs in lockstep (DESIGN §6) on one SingleThreadedExecutor:
a "sim" node publishes one tick of every project topic (:mod:`bags.synthetic`), a
"controller" node answers each ``/crane/joint_states`` with a ``/crane/joint_rate_cmd``, and
the sim starts the next tick only when that command has arrived.  The run is timed

* without a recorder,
* with :class:`~bags.recorder.Recorder` in the same process and executor (``--in-process``),
* with ``bag_record`` as a child process (the default of ``loading_run``), with the
  SingleThreadedExecutor and with ``--events-executor``,

and the overhead is reported relative to the run without recording.  The stand-in does no
physics, so the percentages are an upper bound for a real run (whose ticks cost more).
Not a test: numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

from bags.reader import BagReader
from bags.synthetic import synthetic_run
from msgs_py import ros_env
from msgs_py import topics as tp
from msgs_py.ros import message_class, messages, qos_profile


#: none: no recorder; in-process: Recorder on the run's executor; process: bag_record child
#: (SingleThreadedExecutor); process-events: bag_record --events-executor.
MODES = ("none", "in-process", "process", "process-events")


def _run(duration_s: float, mode: str, out: Path) -> tuple[float, int, int]:
    """One timed run; returns (wall seconds, messages published, messages in the bag)."""
    env = ros_env.isolated_ros_env()
    ros_env.apply_ros_env(env)
    import rclpy.context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from bags.fake_graph import SyntheticPublisher
    from bags.recorder import Recorder
    ctx = rclpy.context.Context()
    ctx.init(domain_id=int(env["ROS_DOMAIN_ID"]))
    child: Optional[subprocess.Popen] = None
    recorder = None
    try:
        ex = SingleThreadedExecutor(context=ctx)
        samples = [s for s in synthetic_run(duration_s) if s.spec is not tp.JOINT_RATE_CMD]
        sim = Node("sim", context=ctx, start_parameter_services=False)
        ctl = Node("controller", context=ctx, start_parameter_services=False)
        source = SyntheticPublisher(sim, samples)
        cmd_pub = ctl.create_publisher(message_class(tp.JOINT_RATE_CMD), tp.JOINT_RATE_CMD.name,
                                       qos_profile(tp.JOINT_RATE_CMD))
        got = []
        ctl.create_subscription(message_class(tp.CRANE_JOINT_STATES), tp.CRANE_JOINT_STATES.name,
                                lambda m: cmd_pub.publish(messages.joint_rate_cmd(
                                    messages.time_to_seconds(m.header.stamp), m.velocity)),
                                qos_profile(tp.CRANE_JOINT_STATES))
        sim.create_subscription(message_class(tp.JOINT_RATE_CMD), tp.JOINT_RATE_CMD.name,
                                lambda m: got.append(1), qos_profile(tp.JOINT_RATE_CMD))
        for n in (sim, ctl):
            ex.add_node(n)
        expected_subs = 1
        if mode == "in-process":
            recorder = Recorder(ctx, out)
            ex.add_node(recorder.node)
            expected_subs = 2
        elif mode.startswith("process"):
            extra = ["--events-executor"] if mode == "process-events" else []
            child = subprocess.Popen([sys.executable, "-m", "bags.recorder", "-o", str(out)]
                                     + extra, env=env, stdout=subprocess.PIPE, text=True)
            assert child.stdout is not None and child.stdout.readline().startswith("recording")
            expected_subs = 2
        deadline = time.monotonic() + 20
        while min(source.subscription_counts()[n] for n in (tp.CRANE_JOINT_STATES.name,)) \
                < expected_subs or (mode != "none" and min(
                    source.subscription_counts().values()) < 1):
            if time.monotonic() > deadline:
                raise RuntimeError("graph did not connect in 20 s")
            ex.spin_once(timeout_sec=0.05)
        t0 = time.perf_counter()
        for k in range(len(source.ticks)):
            source.publish_tick(k)
            while len(got) <= k:
                ex.spin_once(timeout_sec=1.0)
        wall = time.perf_counter() - t0
        published = len(source.published) + len(got)
        if recorder is not None:
            from bags.recorder import drain
            drain(ex, recorder)
            recorder.close()
        if child is not None:
            from rclpy.duration import Duration
            for p in list(source.pubs.values()) + [cmd_pub]:
                p.wait_for_all_acked(Duration(seconds=5))
            child.terminate()
            child.wait(timeout=30)
        recorded = BagReader(out).summary().message_count if mode != "none" else 0
        ex.shutdown()
        return wall, published, recorded
    finally:
        if child is not None and child.poll() is None:
            child.kill()
        ctx.try_shutdown()


def main(argv: Optional[list[str]] = None) -> int:
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(prog="python -m bags.bench_recorder")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        results: dict[str, list[float]] = {}
        counts: dict[str, tuple[int, int]] = {}
        for i in range(args.repeat):
            for mode in MODES:
                wall, pub, rec = _run(args.duration, mode, Path(tmp) / f"{mode}-{i}.mcap")
                results.setdefault(mode, []).append(wall)
                counts[mode] = (pub, rec)
    base = min(results["none"])
    ticks = int(round(args.duration / 0.02)) + 1
    print(f"lockstep stand-in, {ticks} ticks of 20 ms, {counts['none'][0]} messages, "
          f"best of {args.repeat}")
    for mode, walls in results.items():
        best = min(walls)
        pub, rec = counts[mode]
        extra = f", recorded {rec}/{pub} messages" if mode != "none" else ""
        print(f"  {mode:<11} wall {best:7.3f} s  ({1e3 * best / ticks:6.3f} ms/tick)  "
              f"overhead {100 * (best - base) / base:+6.1f} %{extra}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
