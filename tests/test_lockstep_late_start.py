"""A late start (scenario ``start_time`` > 0) gets the tick-0 allowance: the tick the FSM leaves
STANDBY at waits ``start_timeout`` for the controllers, as tick 0 does, since their first active
tick plans (and compiles) what a start at t = 0 does in tick 0."""
from __future__ import annotations

import pytest

from msgs_py.timing import seconds_to_ns
from revolt_sim_node.lockstep import Lockstep, Pacer, standby_end_tick

PERIOD = seconds_to_ns(0.02)          # ns, the control period
COMMAND, START = 2.0, 10.0            # s, revolt_sim_node's command_timeout and start_timeout


def _answer_and_advance(ls: Lockstep) -> None:
    for name in ls.inputs:
        ls.receive(name, ls.stamp_ns, 0.0)
    ls.advance()


@pytest.mark.parametrize("start_time, tick", [(0.0, 0), (0.02, 1), (2.0, 100), (2.005, 101), (60.0, 3000)])
def test_the_standby_end_tick_is_the_first_tick_the_fsm_takes_the_target_at(start_time, tick):
    """fsm_node.tick.FsmTick takes the target from t >= start_time - 1e-9 s on, t = k·0.02 s."""
    assert standby_end_tick(start_time, PERIOD) == tick
    assert tick * 0.02 >= start_time - 1e-9 and (tick == 0 or (tick - 1) * 0.02 < start_time - 1e-9)


def test_the_tick_a_late_start_leaves_standby_at_waits_as_long_as_tick_0():
    ls = Lockstep(PERIOD, ("crane", "winch"), start_tick=standby_end_tick(2.0, PERIOD))
    assert ls.wait_allowance(COMMAND, START) == START          # tick 0: nobody has answered yet
    _answer_and_advance(ls)
    allowances = {}
    while ls.tick <= 101:
        allowances[ls.tick] = ls.wait_allowance(COMMAND, START)
        _answer_and_advance(ls)
    assert allowances.pop(100) == START                         # the FSM's CRANE_TRANSPORT starts at 2.0 s
    assert set(allowances.values()) == {COMMAND}                # STANDBY's ticks and the ones after


def test_a_start_at_0_has_only_the_tick_0_allowance():
    ls = Lockstep(PERIOD, ("crane", "winch"))
    assert ls.wait_allowance(COMMAND, START) == START
    seen = []
    for _ in range(3):
        _answer_and_advance(ls)
        seen.append(ls.wait_allowance(COMMAND, START))
    assert seen == [COMMAND] * 3


def test_a_silent_input_keeps_the_start_allowance_until_it_answers():
    ls = Lockstep(PERIOD, ("crane", "winch"))
    ls.receive("winch", 0, 0.0)
    assert ls.silent() == ["crane"] and ls.wait_allowance(COMMAND, START) == START
    assert ls.silent(absent={"crane"}) == [] and ls.wait_allowance(COMMAND, START, absent={"crane"}) == COMMAND


def test_a_paused_real_time_schedule_counts_the_step_not_the_wait():
    """Real time: the late start's tick is waited for with the clock held; the pace and the
    lateness are those of the ticks stepped on the schedule."""
    p = Pacer(0.02)
    p.start(0.0)
    assert p.due(0.02) and p.due(0.04)
    p.pause(0.04)
    p.resume(1.54)                       # 1.5 s waited for the start tick's answers
    assert not p.due(1.55) and p.due(1.56) and p.due(1.58)
    st = p.stats()
    assert st["steps"] == 6 and st["slipped"] == 0 and st["lateness_max"] == pytest.approx(0.0, abs=1e-12)
    assert st["pace"] == pytest.approx(1.0, rel=1e-9)    # 5 periods in 0.1 s of scheduled wall time
    with pytest.raises(RuntimeError):
        Pacer(0.02).resume(1.0)


#: s, the lockstep command timeout of the graph run below: the crane controller's first
#: CRANE_TRANSPORT tick took 0.6-1.0 s here (warm caches; > 2 s on a loaded machine, beyond the
#: default 2 s), its other ticks ~1 ms, so only that first tick can miss 0.5 s
SHORT_COMMAND_TIMEOUT = 0.5


@pytest.mark.slow
@pytest.mark.graph
@pytest.mark.serial     # a 0.5 s command timeout, real-time pacing: no other test's CPU beside it
@pytest.mark.parametrize("mode", [[], ["--realtime"]], ids=["lockstep", "realtime"])
def test_a_late_start_does_not_lose_the_crane_on_its_first_transport_tick(tmp_path, domain_id, mode):
    """integrated with ``start_time: 1.0``: the FSM leaves STANDBY at 1 s and the crane's first
    transport tick, longer than the command timeout (real time: than a period), is waited for;
    the FSM does not hold."""
    import subprocess
    import sys

    scenario = tmp_path / "late.yaml"
    scenario.write_text("base: integrated\nname: integrated_late_start\nstart_time: 1.0\n")
    run = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--scenario", str(scenario), "--no-bag",
                          "--command-timeout", str(SHORT_COMMAND_TIMEOUT), "--duration", "3", *mode,
                          "--run-dir", str(tmp_path / "run"), "--domain-id", str(domain_id)],
                         capture_output=True, text=True, timeout=240)
    print(run.stdout, run.stderr)
    assert "t = 1.00 s: fsm CRANE_TRANSPORT" in run.stdout, run.stdout
    assert "fsm HOLD" not in run.stdout and "crane commands" not in run.stdout + run.stderr, run.stdout
    assert "run ended: scenario duration reached" in run.stdout, run.stdout
