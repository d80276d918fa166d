"""Small rclpy helpers shared by the recorder and the replayer (process life cycle)."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, Optional

import msgs_py  # noqa: F401  (AMENT_PREFIX_PATH before rclpy)


@contextmanager
def private_context(args: Optional[list[str]] = None, domain_id: Optional[int] = None
                    ) -> Iterator[Any]:
    """An initialised private ``rclpy`` context (no global state, no rclpy signal handlers)."""
    import rclpy.context
    ctx = rclpy.context.Context()
    ctx.init(args, domain_id=domain_id)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


def make_executor(context: Any, events: bool = False) -> Any:
    """A SingleThreadedExecutor (default) or the experimental EventsExecutor on ``context``."""
    if events:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor(context=context)


class StopFlag:
    """Set by SIGINT/SIGTERM (installed by :meth:`install`); loops poll :attr:`is_set`."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self.signal: Optional[int] = None

    def install(self) -> "StopFlag":
        """Route SIGINT and SIGTERM to this flag (main thread only)."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, _frame: object) -> None:
        self.signal = signum
        self._event.set()

    def set(self) -> None:
        """Request a stop."""
        self._event.set()

    @property
    def is_set(self) -> bool:
        """True once a stop was requested."""
        return self._event.is_set()

    def wait(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` (pacing), return True if a stop was requested."""
        return self._event.wait(timeout_s)


def spin_while(executor: Any, keep_going: Callable[[], bool], timeout_s: float,
               step_s: float = 0.05) -> bool:
    """Spin once at a time while ``keep_going()``, at most ``timeout_s`` of wall time.

    Returns True if ``keep_going()`` became False (False on timeout).
    """
    import time
    deadline = time.monotonic() + timeout_s
    while keep_going():
        if time.monotonic() >= deadline:
            return False
        executor.spin_once(timeout_sec=step_s)
    return True
