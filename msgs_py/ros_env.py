"""Process environment for ROS 2: ament index location and isolated discovery.

This module must not import rclpy or any ROS package: ``msgs_py/__init__`` imports it
first so that ``AMENT_PREFIX_PATH`` is set before ``ament_index_python`` (used by rclpy's
type support loading and by :mod:`msgs_py.msgdef`) reads it.  It is the only place in the
project that sets ``AMENT_PREFIX_PATH``.

The ROS wheels from PyPI install their ``share/`` tree (``.msg`` files, ament resource index)
under ``sys.prefix``; there is no ``setup.bash`` to source.
"""

from __future__ import annotations

import os
import random
import sys
import tempfile
from collections.abc import Mapping, MutableMapping

#: Domain ids handed out by :func:`isolated_ros_env` (inclusive).  Fast DDS maps a domain id to
#: UDP ports 7400 + 250 * id + ...; ids above 101 collide with the Linux ephemeral port range
#: on a default kernel (ROS 2 docs, "The ROS_DOMAIN_ID").
DOMAIN_ID_MIN = 1
DOMAIN_ID_MAX = 101

#: Variables that decide whom a process can discover.
DISCOVERY_VARS = (
    "ROS_DOMAIN_ID",
    "ROS_AUTOMATIC_DISCOVERY_RANGE",
    "ROS_STATIC_PEERS",
    "ROS_LOCALHOST_ONLY",
)


def ensure_ament_prefix(environ: MutableMapping[str, str] | None = None) -> str:
    """Make ``sys.prefix`` part of ``AMENT_PREFIX_PATH`` (prepended once) and return it."""
    env = os.environ if environ is None else environ
    parts = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if sys.prefix not in parts:
        parts.insert(0, sys.prefix)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(parts)
    return env["AMENT_PREFIX_PATH"]


def random_domain_id(rng: random.Random | None = None) -> int:
    """Return a random ROS domain id in [DOMAIN_ID_MIN, DOMAIN_ID_MAX]."""
    return (rng or random.SystemRandom()).randint(DOMAIN_ID_MIN, DOMAIN_ID_MAX)


#: Where :func:`reserve_domain_id` keeps one lock file per domain id.
DOMAIN_LOCK_DIR = os.path.join(tempfile.gettempdir(), "revolt_ros_domains")


def reserve_domain_id(rng: random.Random | None = None, lock_dir: str | None = None):
    """Pick a random domain id that no other reserving process on this machine holds.

    Two runs started at once could otherwise draw the same id (1 in 101) and hear each
    other.  The reservation is an exclusive ``flock`` on ``<lock_dir>/<id>.lock``, held
    while the returned file object is open (the kernel drops it when the process ends, even
    on SIGKILL).  Returns ``(domain_id, lock_file)``; ``RuntimeError`` if every id is held.
    """
    import fcntl
    lock_dir = lock_dir or DOMAIN_LOCK_DIR
    os.makedirs(lock_dir, exist_ok=True)
    ids = list(range(DOMAIN_ID_MIN, DOMAIN_ID_MAX + 1))
    (rng or random.SystemRandom()).shuffle(ids)
    for d in ids:
        fh = open(os.path.join(lock_dir, f"{d}.lock"), "a")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        return d, fh
    raise RuntimeError(f"every ROS domain id {DOMAIN_ID_MIN}..{DOMAIN_ID_MAX} is reserved (locks in {lock_dir})")


def isolated_ros_env(domain_id: int | None = None,
                     base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Return a copy of ``base`` (default ``os.environ``) set up for an isolated ROS graph.

    Discovery is restricted to this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``; the
    deprecated ``ROS_LOCALHOST_ONLY`` is removed), static peers are cleared, and the domain id
    is ``domain_id`` or a random one, so that tests and runs on a shared machine neither hear
    nor disturb other graphs.  Pass the result as ``env=`` to child processes, or apply it to
    this process with :func:`apply_ros_env` before ``rclpy.init``.
    """
    env = dict(os.environ if base is None else base)
    if domain_id is None:
        domain_id = random_domain_id()
    if not 0 <= domain_id <= 232:
        raise ValueError(f"ROS domain id {domain_id} outside 0..232")
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_STATIC_PEERS"] = ""
    env["ROS_DOMAIN_ID"] = str(domain_id)
    ensure_ament_prefix(env)
    return env


def apply_ros_env(env: Mapping[str, str]) -> int:
    """Copy the discovery variables of ``env`` into ``os.environ``; return the domain id.

    Call before the first ``rclpy.init``/``Context.init`` of the process (rcl reads the
    discovery range when a context is initialised).
    """
    for key in DISCOVERY_VARS:
        if key in env:
            os.environ[key] = env[key]
        else:
            os.environ.pop(key, None)
    ensure_ament_prefix()
    return int(env.get("ROS_DOMAIN_ID", "0"))


#: Set by the launcher in its children's environment: its pid (:func:`die_with_parent`).
PARENT_PID_ENV = "REVOLT_DIE_WITH_PARENT"


#: Set by ``loading_run --timing-json`` in its children's environment: a folder where each node
#: process writes its own phase marks (:func:`write_timing_marks`).
TIMING_DIR_ENV = "REVOLT_TIMING_DIR"


def write_timing_marks(name: str, marks: Mapping[str, float], environ: Mapping[str, str] | None = None) -> bool:
    """In a child of ``loading_run --timing-json`` (:data:`TIMING_DIR_ENV` set): write this node
    process's ``time.monotonic()`` marks (one clock for every process of the machine) to
    ``<dir>/<name>.timing.json``, for the launcher's phase report.  Returns whether it wrote."""
    import json
    folder = (os.environ if environ is None else environ).get(TIMING_DIR_ENV, "")
    if not folder:
        return False
    try:
        with open(os.path.join(folder, f"{name}.timing.json"), "w") as fh:
            json.dump(dict(marks), fh)
    except OSError:          # the marks are a benchmark's; a run never fails for them
        return False
    return True


def die_with_parent(environ: Mapping[str, str] | None = None) -> bool:
    """In a child of the launcher (:data:`PARENT_PID_ENV` set): get SIGTERM when the launcher
    dies (Linux ``prctl(PR_SET_PDEATHSIG)``), so a killed launcher leaves no node behind.
    Called by the child itself at its start, not in a ``preexec_fn``: the launcher has DDS
    threads, and Python code between fork and exec in a threaded process can deadlock (a lock
    another thread held at the fork, e.g. the loader's in the ``dlopen`` of ``ctypes.CDLL``),
    hanging the child and the launcher's ``Popen`` with it.  A launcher already gone by then
    (the child was reparented) gets the signal at once.  Returns whether it was set."""
    import ctypes
    import signal
    pid = (os.environ if environ is None else environ).get(PARENT_PID_ENV, "")
    if not pid.isdigit():
        return False
    try:
        if ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM)) != 0:   # 1: PR_SET_PDEATHSIG
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != int(pid):
        os.kill(os.getpid(), signal.SIGTERM)
    return True


def domain_id_from_env(environ: Mapping[str, str] | None = None) -> int:
    """Return ``ROS_DOMAIN_ID`` of ``environ`` (default ``os.environ``) as int, 0 if unset."""
    value = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "") or "0"
    return int(value)


ensure_ament_prefix()
