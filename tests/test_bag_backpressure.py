"""What the recorder does when it cannot keep up: in lockstep the graph waits for it and nothing
is lost; in real time nothing waits and every message it could not take is counted per topic,
in the bag's ``recording_losses`` metadata and by ``bag_info --check``; a bag whose disk fills
up mid-run stops with the file and the error named, and what was written before stays readable.

The writer child is the real one (:func:`bags.recording_process.serve`) with a slowed or filling
disk injected (:mod:`helpers.writer_faults`)."""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bags.compare import topic_messages
from bags.completeness import check_bag
from bags.errors import BagWriteError
from bags.reader import BagReader
from bags.recording_process import SessionProcess
from msgs_py import stream as stream_mod
from msgs_py import topics as T
from msgs_py.codecs import encode_point_stamped
from msgs_py.stream import BagStream, new_address

from helpers.streams import FakeOutlets, wait_for

TESTS = Path(__file__).resolve().parent
DT = 0.02                 # s, a control tick
#: the writer sleeps this long per message (wall s): a recorder ~50 times slower than the sender
DELAY_S = 0.004
TICKS = 400


@pytest.fixture
def faulty_env(monkeypatch):
    """The writer child finds helpers.writer_faults (tests/ on its PYTHONPATH)."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")]))


def _tip(k: int) -> bytes:
    return encode_point_stamped(k * DT, (k * DT, 0.0, 0.0))


def _writer(path: Path, spec: str, realtime: bool = False):
    address = new_address()
    session = SessionProcess(path, listen=address, module="helpers.writer_faults", extra_args=(spec,),
                             realtime=realtime)
    for s in T.TOPICS.values():
        session.add_topic(s.name, s.type_name, [s.qos])
    assert wait_for(session.ready)
    return address, session


def _stream(address: str, realtime: bool):
    sim = FakeOutlets("revolt_sim_node", (T.CRANE_TIP, T.CLOCK_TOPIC))
    stream = BagStream(address, realtime=realtime)
    # a small kernel buffer: the writer's lag reaches the sender after a few ticks, not ~200 kB
    stream.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
    stream.attach(sim)
    return sim, stream


def _publish(sim, ticks: int) -> float:
    """Publish ``ticks`` ticks as fast as the stream takes them; the wall time it took."""
    t0 = time.monotonic()
    for k in range(ticks):
        sim.publish([(T.CRANE_TIP, _tip(k))])
    return time.monotonic() - t0


@pytest.mark.slow      # a writer process slowed on purpose (~3-8 s)
def test_lockstep_a_slow_writer_holds_the_sender_and_the_bag_has_every_tick(tmp_path, faulty_env):
    bag = tmp_path / "slow.mcap"
    address, session = _writer(bag, f"delay_s={DELAY_S},read_bytes=4096")
    sim, stream = _stream(address, realtime=False)
    took = _publish(sim, TICKS)
    stream.close()
    session.close()
    # back-pressure: the sender ran at the writer's pace, less what the buffers between hold
    # (4 kB of socket, 4 kB per read round: ~100 of these ~80-byte frames); a sender that was not
    # held would take milliseconds
    assert took > (TICKS - 150) * DELAY_S, took
    assert session.counters()[T.CRANE_TIP.name].received == TICKS
    assert session.counters()[T.CRANE_TIP.name].lost == 0
    c = check_bag(bag, DT)
    assert c.complete, c.problems()
    tip = next(t for t in c.topics if t.topic == T.CRANE_TIP.name)
    assert tip.count == tip.expected == TICKS and tip.missing == 0
    assert c.loss_mode is None                     # a lockstep bag has no losses record: bytes as before
    assert "recording_losses" not in BagReader(bag).summary().metadata


@pytest.mark.parametrize("where", ["writer", "node"])
@pytest.mark.slow      # a real-time sender against a slowed writer process (~4-10 s)
def test_real_time_a_slow_writer_never_holds_the_sender_and_every_loss_is_counted(tmp_path, faulty_env, monkeypatch,
                                                                                   where):
    """``writer``: the writer reads as fast as the node sends and its backlog (2 kB) overflows;
    ``node``: the writer does not even read (4 bytes a round), the node's queue (2 kB) overflows."""
    monkeypatch.setattr(stream_mod, "MAX_PENDING_BYTES", 2048)    # ~25 ticks wait in the node, no more
    bag = tmp_path / "realtime.mcap"
    faults = {"writer": "backlog_bytes=2048", "node": "read_bytes=4"}[where]
    address, session = _writer(bag, f"delay_s={DELAY_S},{faults}", realtime=True)
    sim, stream = _stream(address, realtime=True)
    took = _publish(sim, TICKS)
    stream.close()
    session.close()
    # not held: far below the writer's pace (TICKS * DELAY_S = 1.6 s)
    assert took < 0.25 * TICKS * DELAY_S, took
    counters = session.counters()[T.CRANE_TIP.name]
    assert counters.lost > TICKS // 2, counters                      # most of it could not be taken ...
    assert counters.received + counters.lost == TICKS                # ... and each one is counted
    if where == "node":
        assert stream.lost[T.CRANE_TIP.name] > 0
    assert len(topic_messages(bag)[T.CRANE_TIP.name]) == counters.received
    summary = BagReader(bag).summary()
    record = summary.metadata["recording_losses"]
    assert record == {"mode": "realtime", "total": str(counters.lost), T.CRANE_TIP.name: str(counters.lost)}
    c = check_bag(bag, DT)
    assert not c.complete and c.lost == ((T.CRANE_TIP.name, counters.lost),)
    out = subprocess.run([sys.executable, "-m", "bags.info", "--check", str(bag)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 1
    assert f"Recording losses:  {counters.lost} messages not recorded (realtime): {T.CRANE_TIP.name}" in out.stdout
    assert f"the recording lost {counters.lost} messages" in out.stderr and T.CRANE_TIP.name in out.stderr


def test_real_time_without_loss_says_so_in_the_bag(tmp_path, faulty_env):
    bag = tmp_path / "rt-ok.mcap"
    address, session = _writer(bag, "", realtime=True)
    sim, stream = _stream(address, realtime=True)
    for k in range(50):
        sim.publish([(T.CRANE_TIP, _tip(k))])
        time.sleep(0.002)
    stream.close()
    session.close()
    assert stream.lost == {} and session.counters()[T.CRANE_TIP.name].received == 50
    assert BagReader(bag).summary().metadata["recording_losses"] == {"mode": "realtime", "total": "0"}
    c = check_bag(bag, DT)
    assert c.complete and c.losses_line() == "Recording losses:  none (realtime recording)"


def test_real_time_the_recorders_own_pipe_counts_what_it_cannot_send(tmp_path, faulty_env, monkeypatch):
    """The in-process run's path (the run's thread hands batches to the writer's pipe)."""
    monkeypatch.setattr(SessionProcess, "MAX_PENDING_BYTES", 2048)
    monkeypatch.setattr(SessionProcess, "BATCH", 8)
    bag = tmp_path / "pipe.mcap"
    session = SessionProcess(bag, module="helpers.writer_faults", extra_args=(f"delay_s={DELAY_S},backlog_bytes=4096",),
                             realtime=True)
    session.add_topic(T.CRANE_TIP.name, T.CRANE_TIP.type_name, [T.CRANE_TIP.qos])
    assert wait_for(session.ready)
    n = 20 * TICKS        # beyond the pipe's 64 kB: some must find it full
    t0 = time.monotonic()
    for k in range(n):
        session.on_message(T.CRANE_TIP.name, _tip(k))
    took = time.monotonic() - t0
    session.close()
    assert took < 0.25 * n * DELAY_S, took
    final = session.counters()[T.CRANE_TIP.name]
    assert final.lost > 0 and final.received + final.lost == n
    assert BagReader(bag).summary().metadata["recording_losses"][T.CRANE_TIP.name] == str(final.lost)
    assert len(topic_messages(bag)[T.CRANE_TIP.name]) == final.received


@pytest.mark.slow      # a writer process on a filling disk (~2-6 s)
def test_a_full_disk_stops_the_writer_naming_the_file_and_keeps_what_was_written(tmp_path, faulty_env):
    bag = tmp_path / "full.mcap"
    # 1 s chunks of 50 ticks: the disk fills after 6 chunks' worth of messages
    address, session = _writer(bag, "fail_after=300")
    sim, stream = _stream(address, realtime=False)
    for k in range(TICKS):
        sim.publish([(T.CRANE_TIP, _tip(k))])
        if session.failure() is not None:
            break
    assert wait_for(lambda: session.failure() is not None)
    why = session.failure()
    assert why == f"{bag}: cannot write the bag: [Errno 28] No space left on device (ENOSPC)", why
    stream.close()
    with pytest.raises(BagWriteError, match="No space left on device"):
        session.close()
    summary = BagReader(bag).summary()
    assert not summary.complete
    assert 0 < summary.message_count <= 300       # the chunks before the disk filled, read back
    out = subprocess.run([sys.executable, "-m", "bags.info", "--check", str(bag)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 1 and "Traceback" not in out.stdout + out.stderr
    assert "Status:            INCOMPLETE" in out.stdout and "bag not closed cleanly" in out.stderr


def _faulty_run(tmp_path, faults: str, *args: str, duration: float = 3.0):
    """``loading_run`` of p2p (one process per node, streams to the bag writer) whose writer child
    has ``faults`` (tests/helpers/writer_faults_site/sitecustomize.py applies them there only)."""
    run_dir = tmp_path / "run"
    env = dict(os.environ, REVOLT_TEST_WRITER_FAULTS=faults, PYTHONPATH=os.pathsep.join(
        [str(TESTS / "helpers" / "writer_faults_site"), str(TESTS), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-m", "loading_runs.launcher", "--scenario", "p2p", "--duration",
                          str(duration), "--run-dir", str(run_dir), "--quiet", "--timing-json",
                          str(tmp_path / "timing.json"), *args],
                         env=env, capture_output=True, text=True, timeout=400)
    return out, run_dir / "p2p.mcap", tmp_path / "timing.json"


@pytest.mark.slow
@pytest.mark.graph
def test_lockstep_graph_waits_for_a_slow_recorder_and_its_bag_has_every_tick(tmp_path):
    delay = 0.01           # s per message: the writer needs ~18 s for the run's ~1850 messages
    # 4 kB read per round: the writer's lag reaches the nodes' sockets at once
    out, bag, _ = _faulty_run(tmp_path, f"delay_s={delay},read_bytes=4096")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "bag complete: 151 ticks on" in out.stdout and "no gap" in out.stdout, out.stdout
    assert "not recorded" not in out.stdout and "no loss" not in out.stdout    # lockstep: nothing to count
    # that the graph was held at the writer's pace is a time, so it is measured where times are
    # (the writer's bounded reads holding a sender are tested without a graph above); here, every
    # tick of a run whose writer needed ~18 s for its messages is in the bag
    check = subprocess.run([sys.executable, "-m", "bags.info", "--check", str(bag)], capture_output=True, text=True,
                           timeout=120)
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.slow
@pytest.mark.graph
def test_a_disk_that_fills_mid_run_stops_the_run_naming_the_file_and_the_bag_stays_readable(tmp_path):
    out, bag, _ = _faulty_run(tmp_path, "fail_after=1300", duration=6.0)      # ~2 of 6 simulated seconds
    assert out.returncode == 1, out.stdout + out.stderr
    reason = f"{bag}: cannot write the bag: [Errno 28] No space left on device (ENOSPC)"
    assert f"loading_run: FAILED: the bag's writer stopped at sim time" in out.stderr and reason in out.stderr, out.stderr
    assert "Traceback" not in out.stdout + out.stderr
    assert "bag not closed cleanly" in out.stdout and f"bag: {bag} (not finished: {reason})" in out.stdout
    summary = BagReader(bag).summary()
    assert not summary.complete and summary.message_count > 0        # the chunks before the disk filled
    c = check_bag(bag)
    assert c.ticks > 50 and not c.closed       # more than a simulated second of ticks read back
    info = subprocess.run([sys.executable, "-m", "bags.info", str(bag)], capture_output=True, text=True, timeout=120)
    assert info.returncode == 0 and "Status:            INCOMPLETE" in info.stdout, info.stdout + info.stderr


@pytest.mark.slow
@pytest.mark.graph
def test_real_time_graph_counts_every_message_its_slow_recorder_dropped(tmp_path):
    # a writer at 4 ms per message (the run publishes ~600 a second) holding at most 200 kB
    out, bag, _ = _faulty_run(tmp_path, "delay_s=0.004,backlog_bytes=200000", "--realtime", duration=4.0)
    assert out.returncode == 0, out.stdout + out.stderr        # real time: a loss is reported, not a failure
    line = next((ln for ln in out.stdout.splitlines() if ln.startswith("bag: ") and "not recorded" in ln), None)
    assert line is not None, out.stdout
    c = check_bag(bag)
    lost = dict(c.lost)
    assert c.loss_mode == "realtime" and sum(lost.values()) > 0
    assert line == f"bag: {sum(lost.values())} messages not recorded: " + ", ".join(f"{t} {n}" for t, n in sorted(lost.items()))
    # each tick topic's gaps are exactly the messages counted lost on it: nothing went missing uncounted
    gaps = {t.topic: t.missing for t in c.of("tick")}
    assert gaps == {t: lost.get(t, 0) for t in gaps}, (gaps, lost)
    check = subprocess.run([sys.executable, "-m", "bags.info", "--check", str(bag)], capture_output=True, text=True,
                           timeout=120)
    assert check.returncode == 1 and "Recording losses:" in check.stdout and "the recording lost" in check.stderr
