"""A run cannot go on without its simulator (the plant's state) or its fsm_node (the operation's
progress, on whose status the controllers tick): either one SIGKILLed ends the run at once,
``--keep-going`` or not, naming the death, exiting non-zero, the bag complete up to the kill.
(A dead controller under ``--keep-going`` is held and restarted: tests/test_faults_graph.py.)"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from rclpy.node import Node

from bags.reader import BagReader
from loading_runs.chaos import Trial, check_bag_to_kill
from loading_runs.monitor import GraphRun
from msgs_py import topics as T
from msgs_py.ros import message_class, messages, qos_profile
from msgs_py.ros.runtime import make_executor

from helpers.ros import spin_until

pytestmark = [pytest.mark.slow, pytest.mark.graph]   # loading_run as a multi-process graph

#: s of sim time of the kill: mid-transport in integrated (CRANE_TRANSPORT lasts 0-8.4 s)
KILL_AT = 3.0
#: wall s from the kill to the launcher's exit at most: the stop (SIGINT to every node, the bag
#: drained and finalised, the summary read from it) took 1-2 s here; the bound leaves a loaded
#: 2-core machine room and stays well under the launcher's stall limit (GraphRun.STALL_LIMIT,
#: 30 s), so a run that ended only because nothing progressed fails it
ENDS_WITHIN = 12.0
assert ENDS_WITHIN < GraphRun.STALL_LIMIT


@pytest.mark.parametrize("node", ["fsm_node", "revolt_sim_node"])
def test_a_dead_essential_node_ends_a_keep_going_run_at_once_naming_it(tmp_path, ros_context, domain_id, node):
    bag, run_dir = tmp_path / "run.mcap", tmp_path / "run"
    argv = [sys.executable, "-m", "loading_runs.launcher", "--scenario", "integrated", "--bag", str(bag),
            "--run-dir", str(run_dir), "--domain-id", str(domain_id), "--duration", "600", "--keep-going"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    listener = Node("dead_node_test", context=ros_context)
    ex = make_executor("single", context=ros_context)
    ex.add_node(listener)
    clock = {"t": -1.0}
    sub = listener.create_subscription(message_class(T.CLOCK_TOPIC), T.CLOCK_TOPIC.name,  # noqa: F841
                                       lambda m: clock.__setitem__("t", messages.clock_to_seconds(m)),
                                       qos_profile(T.CLOCK_TOPIC))
    try:
        assert spin_until(ex, lambda: clock["t"] >= KILL_AT or proc.poll() is not None, 180), "no t = 3 s"
        assert proc.poll() is None, proc.communicate()
        os.kill(int((run_dir / f"{node}.pid").read_text()), signal.SIGKILL)
        t_kill, killed = clock["t"], time.monotonic()
        try:
            out, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        ended = time.monotonic() - killed
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        listener.destroy_node()
    print(out, err)
    print(f"the launcher ended {ended:.2f} s (wall) after the kill at sim time {t_kill:.2f} s")
    assert proc.returncode == 1
    assert f"FAILED: node '{node}' exited with code -9" in err, err
    assert "stalled" not in err, err
    assert ended < ENDS_WITHIN, f"the run ended {ended:.1f} s after {node} died"
    assert BagReader(bag).summary().complete
    verdict, _ = check_bag_to_kill(Trial(0, 0, node, "lockstep", "calm", "integrated", KILL_AT), bag,
                                   tmp_path / "recovered.mcap", t_kill)
    assert verdict == "ok", verdict
