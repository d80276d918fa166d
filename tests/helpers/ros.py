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


def process_gone(pid: int, within_s: float) -> bool:
    """``pid`` has exited (or is a zombie its new parent has not reaped yet) within ``within_s`` s."""
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.05)
    return False
