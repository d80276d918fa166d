"""msgs_py.ros: everything of msgs_py that needs rclpy or the generated message classes.

* this module: :func:`message_class`, :func:`service_class` (the generated classes of the
  topic and service table) and :func:`qos_profile` (an ``rclpy.qos.QoSProfile`` of a
  :class:`msgs_py.topics.Qos`);
* :mod:`~msgs_py.ros.messages`: builders and parsers of message objects, canonical
  serialization of a message object;
* :mod:`~msgs_py.ros.runtime`: executors and the ``main()`` of every node;
* :mod:`~msgs_py.ros.lockstep_node`: the base class of the lockstep controller nodes.

The layer below (:mod:`msgs_py.topics`, :mod:`~msgs_py.records`, :mod:`~msgs_py.codecs`,
:mod:`~msgs_py.cdr`, :mod:`~msgs_py.timing`) imports none of this.
"""
from __future__ import annotations

import importlib
from typing import Any, Union

from msgs_py import ros_env  # noqa: F401  (AMENT_PREFIX_PATH before any ROS import)
from msgs_py.topics import Qos, ServiceSpec, TopicSpec


def _generated_class(type_name: str, kind: str) -> type:
    """The generated class of ``pkg/<kind>/Type`` (kind ``msg`` or ``srv``)."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != kind:
        what = "message" if kind == "msg" else "service"
        raise ValueError(f"not a {what} type name: {type_name!r} (want pkg/{kind}/Type)")
    return getattr(importlib.import_module(f"{parts[0]}.{kind}"), parts[2])


def message_class(spec: Union[TopicSpec, str]) -> type:
    """The generated Python class of a topic's type (or of a ``pkg/msg/Type`` name)."""
    return _generated_class(spec.type_name if isinstance(spec, TopicSpec) else spec, "msg")


def service_class(spec: Union[ServiceSpec, str]) -> type:
    """The generated Python class of a service's type (or of a ``pkg/srv/Type`` name)."""
    return _generated_class(spec.type_name if isinstance(spec, ServiceSpec) else spec, "srv")


def qos_profile(spec: Union[TopicSpec, Qos]) -> Any:
    """The ``rclpy.qos.QoSProfile`` of a topic (or of a :class:`~msgs_py.topics.Qos`)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    q = spec.qos if isinstance(spec, TopicSpec) else spec
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=q.depth,
        reliability=ReliabilityPolicy.RELIABLE if q.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local else DurabilityPolicy.VOLATILE)
