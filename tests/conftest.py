"""Shared fixtures: every ROS test gets a private context on its own random domain.

The whole pytest process discovers only on localhost (set before any context exists);
each test's :func:`ros_context` picks a fresh random domain id, so tests neither hear each
other nor other ROS graphs on the machine.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator

import pytest

from msgs_py import ros_env

# tests import their shared reference helpers (physics_helpers.py) as plain modules
sys.path.insert(0, os.path.dirname(__file__))

ros_env.apply_ros_env(ros_env.isolated_ros_env())


@pytest.fixture
def domain_id() -> Iterator[int]:
    """A random ROS domain id for this test, reserved (no concurrent run draws it)."""
    d, lock = ros_env.reserve_domain_id()
    try:
        yield d
    finally:
        lock.close()


@pytest.fixture
def ros_context(domain_id: int) -> Iterator[object]:
    """A private, initialised ``rclpy.context.Context`` on this test's domain."""
    import rclpy.context
    ctx = rclpy.context.Context()
    ctx.init(domain_id=domain_id)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


def spin_until(executor: object, done: Callable[[], bool], timeout_s: float = 5.0) -> bool:
    """Spin ``executor`` once at a time until ``done()`` or ``timeout_s`` of wall time."""
    import time
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.05)  # type: ignore[attr-defined]
    return True
