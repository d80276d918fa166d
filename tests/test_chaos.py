"""Seeded chaos trials of the node graph (loading_runs.chaos; the soak is ``python -m bench.chaos
--trials 200``): one process of a ``loading_run`` SIGKILLed at a seeded time, mode and sea, and
then no dropped load, no unreadable bag, no silent loss, and a respawned controller heard and
its operation completed.

A trial costs 16-90 s of wall time here (2-core box: start-up ~10 s; a job's kill in HOIST
comes ~40 s of sim time in; a respawn waits for the new node and the landing), ~30 s median, so
20 trials would take ~10 min of suite time: the suite runs the 8 trials of run seed
:data:`RUN_SEED`, chosen because they kill every kind of process — the simulator, fsm_node,
crane_control_node (respawned), winch_node, ballast_node and both recorders — in both modes and
both seas, one of them with container C1 locked and hanging in HOIST, in 4-5 min (250-300 s
measured, the machine shared)."""
from __future__ import annotations

import pytest

from loading_runs import chaos

pytestmark = [pytest.mark.slow, pytest.mark.graph]   # every trial drives loading_run as a multi-process graph

RUN_SEED = 1780
TRIALS = 8


def test_seeded_kills_drop_no_load_leave_no_unreadable_bag_and_no_silent_loss(tmp_path):
    plans = [chaos.plan_trial(s, i) for i, s in enumerate(chaos.trial_seeds(RUN_SEED, TRIALS))]
    # what the seed draws (so a change of the draw cannot quietly thin the suite's coverage)
    assert {t.node for t in plans} == set(chaos.TARGETS)
    assert {t.recorder for t in plans if t.node == "recorder"} == {"writer", "bag_record"}
    assert {t.mode for t in plans} == {"lockstep", "realtime"} and {t.sea for t in plans} == {"calm", "waves"}
    assert any(t.respawn for t in plans) and any(t.locked_load for t in plans)
    outcomes = []
    for t in plans:
        o = chaos.run_trial(t, tmp_path)
        print(chaos.row(o), *o.violations(), sep="\n      ")
        outcomes.append(o)
    print(chaos.totals_line(outcomes))
    s = chaos.totals(outcomes)
    assert s["errors"] == 0, [o.error for o in outcomes if o.error]
    assert s["dropped_loads"] == 0 and s["unreadable_bags"] == 0 and s["silent_losses"] == 0, \
        [(o.trial.describe(), o.violations()) for o in outcomes if o.violations()]
    assert s["respawns_failed"] == 0, [(o.trial.describe(), o.respawn) for o in outcomes if o.respawn not in ("ok", "n/a")]
    # the locked box was checked, not skipped: it was locked at the kill
    assert s["locked_at_kill"] >= 1


def test_a_node_that_cannot_reach_the_bag_writer_is_recorded_over_dds_not_a_stalled_start(tmp_path, monkeypatch, capfd):
    """A chaos soak's first trial on a loaded machine: the bag writer (niced) was not listening
    within the 10 s a node tries its socket, the node fell back to DDS, and the launcher waited
    for its stream until "no progress for 30 s ... (graph stalled)" at tick 0.  Now the gate
    opens 1.5 x start_timeout later without that stream, says so, and the bag still holds every
    tick (the node's topics recorded over DDS).  winch_node here gets a socket nobody listens on."""
    from loading_runs import launcher, monitor
    from msgs_py.stream import ENV

    spawn = monitor.Child.__init__

    def child(self, name, argv, run_dir, env):
        if name == "winch_node":
            env = dict(env, **{ENV: str(tmp_path / "nobody-listens.sock")})
        spawn(self, name, argv, run_dir, env)
    monkeypatch.setattr(monitor.Child, "__init__", child)
    code = launcher.main(["--scenario", "p2p", "--duration", "3", "--run-dir", str(tmp_path / "run"),
                          "--bag", str(tmp_path / "run.mcap")])
    out = capfd.readouterr()
    assert "no stream to the bag writer from winch_node" in out.err, out.err
    assert "cannot connect to the bag writer" in (tmp_path / "run" / "winch_node.log").read_text()
    assert code == 0, out.out + out.err
    assert "bag complete: 151 ticks on" in out.out          # every tick, the winch's topics too
