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


def message_class(spec: Union[TopicSpec, str]) -> type:
    """The generated Python class of a topic's type (or of a ``pkg/msg/Type`` name)."""
    type_name = spec.type_name if isinstance(spec, TopicSpec) else spec
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise ValueError(f"not a message type name: {type_name!r} (want pkg/msg/Type)")
    return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])


def service_class(spec: Union[ServiceSpec, str]) -> type:
    """The generated Python class of a service's type (or of a ``pkg/srv/Type`` name)."""
    type_name = spec.type_name if isinstance(spec, ServiceSpec) else spec
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "srv":
        raise ValueError(f"not a service type name: {type_name!r} (want pkg/srv/Type)")
    return getattr(importlib.import_module(f"{parts[0]}.srv"), parts[2])


def qos_profile(spec: Union[TopicSpec, Qos]) -> Any:
    """The ``rclpy.qos.QoSProfile`` of a topic (or of a :class:`~msgs_py.topics.Qos`)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    q = spec.qos if isinstance(spec, TopicSpec) else spec
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=q.depth,
        reliability=ReliabilityPolicy.RELIABLE if q.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local else DurabilityPolicy.VOLATILE)
