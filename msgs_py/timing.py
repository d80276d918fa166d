"""Simulation time as seconds (float) and integer nanoseconds.

Stamps are built from integer nanoseconds (rounded to the nearest ns), so multiples of the
20 ms control period round-trip exactly.  No ROS import: the message builders
(:mod:`msgs_py.ros.messages`) and the raw codecs (:mod:`msgs_py.codecs`) both use these.
"""
from __future__ import annotations

NS_PER_S = 1_000_000_000


def seconds_to_ns(t: float) -> int:
    """Simulation time ``t`` (s) -> integer nanoseconds, rounded to the nearest ns."""
    return int(round(float(t) * NS_PER_S))


def ns_to_seconds(ns: int) -> float:
    """Integer nanoseconds -> seconds (float)."""
    return ns / NS_PER_S


def sec_nanosec(t: float) -> tuple[int, int]:
    """``(sec, nanosec)`` of a stamp at ``t`` seconds, ROS convention: ``sec`` floors,
    ``nanosec`` in [0, 1e9) (also for negative times)."""
    return divmod(seconds_to_ns(t), NS_PER_S)
