"""msgs_py: the one place that knows topic names, types, QoS and message <-> numpy conversions.

Importing this package first sets ``AMENT_PREFIX_PATH`` (see :mod:`msgs_py.ros_env`); import
it before ``rclpy`` or any generated message package.

Modules: :mod:`~msgs_py.ros_env` (environment, isolated discovery), :mod:`~msgs_py.topics`
(topic table, QoS), :mod:`~msgs_py.convert` (numpy <-> messages, quaternions, stamps),
:mod:`~msgs_py.cdr` (canonical serialized bytes), :mod:`~msgs_py.wire` (per-tick messages
as bytes, raw decoders), :mod:`~msgs_py.msgdef` (``.msg`` files).
"""

from msgs_py import ros_env as ros_env  # noqa: F401  (must run before any ROS import)

# The CDR rule (details in msgs_py.cdr): rclpy's serializer leaves alignment padding
# uninitialised and appends 4 slack bytes after an empty trailing float64[]; bytes that are
# kept (bags, golden files) must go through ``msgs_py.cdr.normalize``/``serialize``.
