"""Base class of the lockstep controller nodes (crane, winch, FSM): act once per tick on a
complete set of inputs stamped t_k, and only once the loading target is known.

Waiting for the target makes the start deterministic: ``/loading/target`` is latched and
may reach a node a few ticks after the simulator's first tick; a node that answered
without it would start the operation late in one run and on time in the next.  A node
that has not answered holds the graph (the simulator waits for its commands), so nothing
is lost by waiting.

Inputs are raw subscriptions decoded by :mod:`msgs_py.codecs` (rclpy's own conversion into
nested Python message objects costs more than the rest of a delivery); publish per-tick
messages as bytes from its ``encode_*`` functions.
"""
from __future__ import annotations

import numpy as np

from rclpy.node import Node

from msgs_py import topics as T
from msgs_py.codecs import decode_stamp_ns
from msgs_py.errors import MsgsError
from msgs_py.ros import message_class, qos_profile
from msgs_py.ros.messages import point_to_numpy
from msgs_py.ros.outlets import Outlets
from msgs_py.sync import StampSync
from msgs_py.timing import ns_to_seconds


def input_callback(topic: str, name: str, decode, put, malformed):
    """The raw subscription callback of the lockstep input ``name`` on ``topic``: ``put(name,
    stamp ns, decode(data))``.  A message that cannot be read (a foreign publisher's, a damaged
    one: :class:`~msgs_py.errors.MsgsError`) is no answer: ``malformed(topic, name, error)``
    and nothing is put, so the tick waits as for a lost message (the simulator's watchdog and
    the FSM's HOLD do the rest) — the node does not die of it."""
    stamp = decode_stamp_ns

    def on_message(data):
        try:
            ns, value = stamp(data), decode(data)
        except MsgsError as exc:
            malformed(topic, name, exc)
            return
        put(name, ns, value)
    return on_message


class LockstepNode(Node):
    def __init__(self, name: str, inputs, *, context=None, parameter_overrides=None):
        super().__init__(name, context=context, parameter_overrides=parameter_overrides or [])
        self.target = None
        self.sync = StampSync(inputs)
        self._pending = None
        self._malformed_seen: set[str] = set()     # the inputs a message could not be read on (said once each)
        self._target_sub = self.subscribe(T.LOADING_TARGET, self._on_target)

    def subscribe(self, spec, callback):
        return self.create_subscription(message_class(spec), spec.name, callback, qos_profile(spec))

    def advertise(self, spec):
        return self.create_publisher(message_class(spec), spec.name, qos_profile(spec))

    def advertise_all(self, specs) -> None:
        """The node's outbound path (:class:`~msgs_py.ros.outlets.Outlets`) for every topic in
        ``specs``: what :meth:`publish_all` publishes, where an in-process recorder connects."""
        self.outlets = Outlets(self, specs)

    def live(self, spec) -> bool:
        """Someone takes ``spec`` (a tick's optional topics are built only then)."""
        return self.outlets.live(spec)

    def publish_all(self, msgs) -> None:
        """Publish a tick's ``(topic, CDR bytes)`` pairs."""
        self.outlets.publish(msgs)

    def input(self, spec, name: str, decode):
        """Subscribe ``spec`` (raw) as the lockstep input ``name``: ``decode(data)`` of the
        serialized message is stored, its Header stamp decides the tick.  A message that cannot
        be read is ignored and said once per input (:func:`input_callback`)."""
        return self.create_subscription(message_class(spec), spec.name,
                                        input_callback(spec.name, name, decode, self._put, self._malformed),
                                        qos_profile(spec), raw=True)

    def _malformed(self, topic: str, name: str, exc: Exception) -> None:
        if name not in self._malformed_seen:
            self._malformed_seen.add(name)
            self.get_logger().warning(f"{topic}: message ignored (input '{name}'): {exc}")

    def _on_target(self, msg) -> None:
        xyz = point_to_numpy(msg).xyz
        if np.all(np.isfinite(xyz)):
            self.target = xyz
            self._try_tick()

    def _put(self, name: str, ns: int, value) -> None:
        inputs = self.sync.put(name, ns, value)
        if inputs is not None:
            self._pending = (ns_to_seconds(ns), inputs)
            self._try_tick()

    def _try_tick(self) -> None:
        if self._pending is not None and self.target is not None:
            t, inputs = self._pending
            self._pending = None
            self.on_tick(t, inputs)

    def on_tick(self, t: float, inputs: dict) -> None:
        raise NotImplementedError
