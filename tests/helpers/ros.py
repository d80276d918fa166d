"""ROS test helpers (the fixtures ``ros_context`` and ``domain_id`` are in ``conftest.py``)."""
from __future__ import annotations

import time
from collections.abc import Callable


def spin_until(executor: object, done: Callable[[], bool], timeout_s: float = 5.0) -> bool:
    """Spin ``executor`` once at a time until ``done()`` or ``timeout_s`` of wall time."""
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.05)  # type: ignore[attr-defined]
    return True
