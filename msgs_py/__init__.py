"""msgs_py: the one place that knows topic names, types, QoS and message <-> numpy conversions.

Importing this package first sets ``AMENT_PREFIX_PATH`` (see :mod:`msgs_py.ros_env`); import
it before ``rclpy`` or any generated message package.

Messages layer (no rclpy, no generated message classes): :mod:`~msgs_py.topics` (topic and
service table, QoS as plain data), :mod:`~msgs_py.records` (what each topic carries as
Python/numpy records; the ``/fsm/status`` and watchdog key/value protocols),
:mod:`~msgs_py.codecs` (per-tick messages as raw CDR, ``encode_*`` / ``decode_*``),
:mod:`~msgs_py.cdr` (layouts compiled from the ``.msg`` files, canonical bytes, the compiled
writers and readers), :mod:`~msgs_py.msgdef` (``.msg`` files), :mod:`~msgs_py.timing`
(seconds <-> ns), :mod:`~msgs_py.sync` (lockstep stamp grouping), :mod:`~msgs_py.ros_env`
(environment, isolated discovery), :mod:`~msgs_py.errors`.

ROS side, :mod:`msgs_py.ros` (rclpy and generated classes): message classes and QoS
profiles of the table, builders/parsers of message objects (:mod:`~msgs_py.ros.messages`),
executors and node ``main`` (:mod:`~msgs_py.ros.runtime`), the lockstep node base class
(:mod:`~msgs_py.ros.lockstep_node`).
"""

from msgs_py import ros_env as ros_env  # noqa: F401  (must run before any ROS import)

# The CDR rule (details in msgs_py.cdr): rclpy's serializer leaves alignment padding
# uninitialised and appends 4 slack bytes after an empty trailing float64[]; bytes that are
# kept (bags, golden files) must go through ``msgs_py.cdr.normalize`` (or
# ``msgs_py.ros.messages.serialize`` for a message object).
