"""Bags recorded without a ROS graph: a synthetic run, serialized with rclpy as a raw
subscription would deliver it, fed to a :class:`bags.recording.RecordingSession`."""
from __future__ import annotations

import random
from pathlib import Path

from rclpy.serialization import serialize_message

from bags.recording import RecordingSession
from bags.synthetic import synthetic_run
from bags.writer import BagWriter
from msgs_py import topics

SAMPLES = list(synthetic_run(2.5))


def record(path: Path, seed: int | None = None, samples=SAMPLES) -> Path:
    """Record ``samples``; with ``seed``, shuffle the arrival order inside each tick (the
    /clock and /fsm/state messages stay first, as the simulator publishes them)."""
    session = RecordingSession(BagWriter(path), chunk_period_s=1.0)
    for spec in topics.TOPICS.values():
        session.add_topic(spec.name, spec.type_name, [spec.qos])
    ticks: dict[float, list] = {}
    for s in samples:
        ticks.setdefault(s.t, []).append(s)
    rng = random.Random(seed)
    for t in sorted(ticks):
        head = [s for s in ticks[t] if s.spec.name in (topics.CLOCK_TOPIC.name,
                                                      topics.FSM_STATE.name)]
        rest = [s for s in ticks[t] if s.spec.name not in {h.spec.name for h in head}]
        if seed is not None:
            rng.shuffle(rest)
        for s in head + rest:
            session.on_message(s.spec.name, serialize_message(s.msg))
    session.close()
    return path
