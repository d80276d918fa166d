"""The bag completeness check (bags.completeness, ``bag_info --check``, the end of ``loading_run``):
a bag with a tick missing, a tick recorded twice or an unclean close is reported, with the
topic and the stamps; a complete one passes.  Bags are built from the synthetic run
(bags.synthetic) through the recorder's session, as the recorder writes them."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader
from rclpy.serialization import serialize_message

from bags.completeness import PHASE_TOPICS, TICK_TOPICS, check_bag
from bags.info import main as bag_info
from bags.recording import RecordingSession
from bags.synthetic import synthetic_run
from bags.writer import BagWriter
from msgs_py import topics as T
from msgs_py.ros import messages

DT = 0.02              # s, the synthetic run's tick
DURATION = 2.0         # s: ticks 0 .. 100
TICKS = round(DURATION / DT) + 1


def _record(path: Path, samples, *, extra=()) -> Path:
    """Record ``samples`` (then ``extra`` (topic, bytes) pairs) through a RecordingSession."""
    session = RecordingSession(BagWriter(path), chunk_period_s=0.5)
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    for s in samples:
        session.on_message(s.spec.name, serialize_message(s.msg))
    for topic, data in extra:
        session.on_message(topic, data)
    session.close()
    return path


def _run(path: Path, **kw) -> Path:
    return _record(path, synthetic_run(DURATION, DT), **kw)


def _check(capsys, path: Path) -> tuple[int, str, str]:
    code = bag_info(["--check", str(path)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_a_complete_bag_passes_with_every_tick_counted(tmp_path, capsys):
    bag = _run(tmp_path / "complete.mcap")
    c = check_bag(bag)
    assert c.complete and c.closed and c.ticks == TICKS
    assert c.period_ns == 20_000_000 and c.first_ns == 0 and c.last_ns == 2_000_000_000
    ticks = c.of("tick")
    # the synthetic run's per-tick topics: /clock, the five state topics, two commands, the excitation
    assert {t.topic for t in ticks} == {T.CLOCK_TOPIC.name, T.SHIP_ODOM.name, T.CRANE_JOINT_STATES.name,
                                        T.CRANE_TIP.name, T.SPREADER_ODOM.name, T.WINCH_STATE.name,
                                        T.JOINT_RATE_CMD.name, T.WINCH_SPEED_CMD.name, T.EXCITATION.name}
    assert all(t.expected == t.count == TICKS and not t.gaps and not t.duplicates for t in ticks)
    assert {t.topic for t in c.of("phase")} <= set(PHASE_TOPICS)
    unchecked = {t.topic: t.count for t in c.of("not checked")}
    assert unchecked[T.MARKERS.name] == 21 and unchecked[T.FSM_STATE.name] == 2   # lower rate / on change
    code, out, err = _check(capsys, bag)
    assert code == 0, err
    assert f"bag complete: {TICKS} ticks on 9 tick topics, no gap" in out and err == ""


def test_a_dropped_tick_is_a_gap_naming_the_topic_and_stamps(tmp_path, capsys):
    # the recorder loses /crane/tip at t = 1.00 s and at 1.50-1.56 s (four ticks)
    dropped = {50, 75, 76, 77, 78}
    samples = [s for s in synthetic_run(DURATION, DT)
               if not (s.spec is T.CRANE_TIP and round(s.t / DT) in dropped)]
    bag = _record(tmp_path / "dropped.mcap", samples)
    c = check_bag(bag)
    tip = next(t for t in c.topics if t.topic == T.CRANE_TIP.name)
    assert tip.expected == TICKS and tip.count == TICKS - 5 and tip.missing == 5
    assert [(g.first_ns, g.last_ns, g.ticks) for g in tip.gaps] == [
        (1_000_000_000, 1_000_000_000, 1), (1_500_000_000, 1_560_000_000, 4)]
    code, _, err = _check(capsys, bag)
    assert code == 1
    assert "/crane/tip: 5 of 101 ticks missing: 1.00 s, 1.50 s-1.56 s (4 ticks)" in err
    assert err.count("\n") == 1            # one line: the one problem


def test_the_last_ticks_missing_on_every_topic_are_found_from_the_simulators_finished(tmp_path, capsys):
    # every topic's last 10 ticks lost, but the simulator's 'finished' (sim_time 2.000) recorded
    samples = [s for s in synthetic_run(DURATION, DT) if s.t <= 1.8 + 1e-9]
    finished = serialize_message(messages.diagnostic_array(
        DURATION, [("OK", T.CLOCK_TOPIC.owner, "finished", {"sim_time": f"{DURATION:.3f}"})]))
    bag = _record(tmp_path / "tail.mcap", samples, extra=[(T.DIAGNOSTICS.name, finished)])
    c = check_bag(bag)
    assert c.ticks == TICKS and c.end_source == "the simulator's 'finished'"
    code, _, err = _check(capsys, bag)
    assert code == 1 and "/revolt/odom: 10 of 101 ticks missing: 1.82 s-2.00 s (10 ticks)" in err


def test_a_duplicated_tick_is_named_with_its_stamp(tmp_path, capsys):
    # a second /revolt/odom stamped t = 0 with another state (not a re-send of the same bytes)
    other = serialize_message(messages.odometry(0.0, [1.0, 0.0, 0.0], [0, 0, 0], [0, 0, 0], [0, 0, 0]))
    samples = list(synthetic_run(DURATION, DT))
    at = next(i for i, s in enumerate(samples) if s.spec is T.SHIP_ODOM) + 1
    bag = tmp_path / "dup.mcap"
    session = RecordingSession(BagWriter(bag))
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    for i, s in enumerate(samples):
        session.on_message(s.spec.name, serialize_message(s.msg))
        if i + 1 == at:
            session.on_message(T.SHIP_ODOM.name, other)
    session.close()
    c = check_bag(bag)
    odom = next(t for t in c.topics if t.topic == T.SHIP_ODOM.name)
    assert odom.count == TICKS + 1 and odom.duplicates == ((0, 2),) and not odom.gaps
    code, _, err = _check(capsys, bag)
    assert code == 1
    assert "/revolt/odom: 1 duplicate tick (same header stamp recorded again): 0.00 s x2" in err


def test_a_re_sent_t0_state_is_recorded_once(tmp_path):
    """The simulator's start-up repeat (the same t = 0 state again until every controller has
    answered it) is a re-send: the recorder keeps the first, the bag holds tick 0 once."""
    samples = list(synthetic_run(DURATION, DT))
    state = [s for s in samples if s.t == 0.0 and s.spec.name in
             (T.SHIP_ODOM.name, T.CRANE_JOINT_STATES.name, T.CRANE_TIP.name, T.SPREADER_ODOM.name, T.WINCH_STATE.name)]
    bag = tmp_path / "repeat.mcap"
    session = RecordingSession(BagWriter(bag))
    for spec in T.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    n_state = len(state)
    for s in samples:
        session.on_message(s.spec.name, serialize_message(s.msg))
        if s is state[-1]:
            for _ in range(4):          # four half-second repeats before the controllers answered
                for r in state:
                    assert session.on_message(r.spec.name, serialize_message(r.msg)) is None
    counters = session.counters()
    session.close()
    assert sum(c.repeats for c in counters.values()) == 4 * n_state
    assert counters[T.SHIP_ODOM.name].repeats == 4 and counters[T.MARKERS.name].repeats == 0
    c = check_bag(bag)
    assert c.complete, c.problems()


def test_an_unclean_close_is_reported_not_a_traceback(tmp_path, capsys):
    data = _run(tmp_path / "full.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 6 // 10])        # a recording killed at 60 % of its bytes
    c = check_bag(cut)
    assert not c.closed and c.ticks > 1
    code, out, err = _check(capsys, cut)
    assert code == 1 and "Traceback" not in out + err
    assert "bag not closed cleanly" in err and "unreadable from offset" in err
    # a corrupted chunk (its compressed bytes overwritten): read up to it, reported the same way
    with open(tmp_path / "full.mcap", "rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[2]
    bad = bytearray(data)
    at = chunk.chunk_start_offset + chunk.chunk_length // 2
    bad[at: at + 64] = b"\xff" * 64
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(bad))
    code, out, err = _check(capsys, broken)
    assert code == 1 and "Traceback" not in out + err and "bag not closed cleanly" in err
    # not an MCAP file at all: the tool's one-line error
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not a bag")
    code, out, err = _check(capsys, junk)
    assert code == 1 and err.strip() == f"bag_info: error: {junk}: not an MCAP file (bad magic at offset 0)"


def test_a_thinned_clock_is_checked_at_its_own_stride(tmp_path):
    # clock_every = 5: /clock at every fifth tick only, as revolt_sim_node's clock_every publishes it
    samples = [s for s in synthetic_run(DURATION, DT) if s.spec is not T.CLOCK_TOPIC or round(s.t / DT) % 5 == 0]
    c = check_bag(_record(tmp_path / "clock5.mcap", samples), period_s=DT)
    clock = next(t for t in c.topics if t.topic == T.CLOCK_TOPIC.name)
    assert c.complete and clock.stride == 5 and clock.expected == clock.count == 21
    assert c.period_source == "given"


def test_the_tick_topics_are_published_by_the_table(tmp_path):
    assert set(TICK_TOPICS) <= set(T.TOPICS) and set(PHASE_TOPICS) <= set(T.TOPICS)
    assert not set(TICK_TOPICS) & set(PHASE_TOPICS)


@pytest.mark.graph
@pytest.mark.slow      # a whole in-process run through the recorder (~4-9 s)
def test_a_lockstep_in_process_run_prints_bag_complete_and_its_bag_passes(tmp_path):
    run_dir = tmp_path / "run"
    out = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--scenario", "p2p", "--duration", "3",
                          "--in-process", "--run-dir", str(run_dir), "--quiet"],
                         env=dict(os.environ), capture_output=True, text=True, timeout=400)
    assert out.returncode == 0, out.stdout + out.stderr
    # 3 s at 20 ms: ticks 0 .. 150
    assert "bag complete: 151 ticks on" in out.stdout and "no gap" in out.stdout, out.stdout
    bag = run_dir / "p2p.mcap"
    check = subprocess.run([sys.executable, "-m", "bags.info", "--check", str(bag)], capture_output=True, text=True,
                           env=dict(os.environ), timeout=120)
    assert check.returncode == 0, check.stdout + check.stderr


def test_the_run_report_is_one_line_when_complete_and_names_each_problem_otherwise(tmp_path):
    from bags.completeness import run_report
    ok, lines = run_report(_run(tmp_path / "ok.mcap"), DT)
    assert ok and lines == [f"bag complete: {TICKS} ticks on 9 tick topics, no gap"]
    samples = [s for s in synthetic_run(DURATION, DT) if not (s.spec is T.WINCH_SPEED_CMD and round(s.t / DT) == 20)]
    ok, lines = run_report(_record(tmp_path / "gap.mcap", samples), DT)
    assert not ok and lines == ["bag INCOMPLETE: 1 problem", "  /winch/speed_cmd: 1 of 101 ticks missing: 0.40 s"]
    ok, lines = run_report(tmp_path / "never-written.mcap", DT)
    assert not ok and lines == [f"bag INCOMPLETE: no such bag file: {tmp_path / 'never-written.mcap'}"]


def test_a_view_of_the_bag_kept_past_the_read_does_not_fail_the_read(tmp_path, monkeypatch):
    """The reader walks a memory map of the file; a view of it still alive when the walk ends (a
    frame kept by a traceback, a caller's slice) made closing the map raise BufferError ("cannot
    close exported pointers exist"), failing a sweep case that had completed.  The read stands and
    the map goes with its last view."""
    import bags.reader as reader
    bag = _run(tmp_path / "kept.mcap")
    expected = check_bag(bag)
    kept, walk = [], reader._walk

    def walk_keeping_a_view(buf, *args, **kw):
        kept.append(memoryview(buf)[0:8])        # alive after the walk, as a kept frame's would be
        yield from walk(buf, *args, **kw)

    monkeypatch.setattr(reader, "_walk", walk_keeping_a_view)
    c = check_bag(bag)
    assert kept and c.complete and c.closed and c.ticks == expected.ticks == TICKS
    kept.clear()
