"""Executors and the ``main()`` of every node (ROS plumbing shared by the node packages).

rclpy's executors cost most of a lockstep tick: a message round trip is ~0.34 ms with the
SingleThreadedExecutor and ~0.05 ms with ``rclpy.experimental.EventsExecutor`` in one
process (~0.55 / 0.31 ms across processes), measured on the project's 2-core machine.
``events`` is the default; ``single`` is the conservative fallback
(``--ros-args -p executor:=single`` or ``REVOLT_EXECUTOR=single``).  The
MultiThreadedExecutor is never used: it is slower in rclpy.
"""
from __future__ import annotations

import os
import sys
import time
from typing import Callable, NoReturn

from msgs_py import ros_env
from msgs_py.version import asked_for_version

EXECUTORS = ("events", "single")


def executor_kind(default: str = "events") -> str:
    kind = os.environ.get("REVOLT_EXECUTOR", default)
    if kind not in EXECUTORS:
        raise ValueError(f"REVOLT_EXECUTOR must be one of {', '.join(EXECUTORS)}, got {kind!r}")
    return kind


def make_executor(kind: str | None = None, context=None):
    """An rclpy executor of the given kind (``events`` or ``single``)."""
    kind = executor_kind() if kind is None else kind
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)
    raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {kind!r}")


def exit_now(code: int) -> NoReturn:
    """End the process with ``code`` once its work is done, without the interpreter's teardown.

    After a run, freeing every module (numba's and llvmlite's, numpy's, rclpy's) costs a node
    process or the launcher ~1 s of wall time on a 2-core machine, for nothing: the process's
    memory goes back to the system at once anyway.  What an exit must still do is done first:
    the non-daemon threads are joined, the ``atexit`` callbacks run (logging's flush among
    them), stdout and stderr flushed, Python's and C's."""
    import atexit
    import threading
    for t in threading.enumerate():
        if t is not threading.main_thread() and not t.daemon:
            t.join()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):     # closed, or no stream at all
            pass
    try:                 # C's stdio too (what rcutils' console logging may still buffer)
        import ctypes
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass
    os._exit(code)


def _prog(argv0: str) -> str:
    """The script's name: the console script's, or the package's for ``python -m PKG.node``."""
    path = os.path.abspath(argv0) if argv0 else ""
    name = os.path.basename(path)
    return os.path.basename(os.path.dirname(path)) if name in ("node.py", "__main__.py") else (name or "node")


def node_main(make_node: Callable[..., object], args=None) -> int:
    """Entry point of a node process: init, spin until the node says it is done or the
    process is interrupted, then clean up (rclpy examples' pattern).

    ``--version`` (before any ``--ros-args``) prints the version and returns 0.
    ``make_node(context=None)`` builds the node; a node with a ``finished`` attribute that
    becomes True ends the spin (the simulator at the end of its scenario).  A node process
    started by ``loading_run`` (:data:`~msgs_py.ros_env.PARENT_PID_ENV` set) ends here, once
    cleaned up, without the interpreter's teardown (:func:`exit_now`): the launcher waits
    for every node's exit before it finalises the bag.
    """
    # phase marks (time.monotonic()) for loading_run --timing-json: "main" (the interpreter up, the
    # node's module imported), "built" (node constructed: parameters, plant, databases; stream
    # attached), "spun" (its spin ended), "closed" (cleaned up)
    marks = {"main": time.monotonic()}
    argv = sys.argv if args is None else list(args)
    if asked_for_version(argv[1:], _prog(argv[0] if argv else "")):
        return 0
    import rclpy
    from rclpy.executors import ExternalShutdownException

    ros_env.die_with_parent()          # started by loading_run: end with it
    rclpy.init(args=argv)
    node = None
    stream = None
    code = 0
    try:
        from rclpy.task import Future

        from msgs_py.stream import connect_from_env

        node = make_node()
        # a recorded multi-process run: the bytes this node publishes go straight to the bag's
        # writer (msgs_py.stream), before the first tick can be published
        stream = connect_from_env(node)
        marks["built"] = time.monotonic()
        executor = make_executor()
        executor.add_node(node)
        done = Future()
        # the node's own "finished" flag completes the future; the executor's loop runs the
        # callbacks (one Python spin_once per message costs more than the message)
        node.create_timer(0.1, lambda: getattr(node, "finished", False) and not done.done() and done.set_result(True))
        while rclpy.ok() and not done.done():
            executor.spin_until_future_complete(done, timeout_sec=1.0)
        code = int(getattr(node, "exit_code", 0))
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 130
    finally:
        marks["spun"] = time.monotonic()
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
        if stream is not None:     # after the node's last words
            stream.close()
        if node is not None:
            name = node.get_name()
            node.destroy_node()
        rclpy.try_shutdown()
        marks["closed"] = time.monotonic()
        if node is not None:
            ros_env.write_timing_marks(name, marks)
    if os.environ.get(ros_env.PARENT_PID_ENV, "").isdigit():
        exit_now(code)
    return code
