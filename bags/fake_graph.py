"""A node that publishes :func:`bags.synthetic.synthetic_run` on the project topics.

Stand-in for the simulator graph in tests and in the recorder benchmark.  It publishes one
tick per :meth:`SyntheticPublisher.publish_tick` call, ``/clock`` first, with the table's QoS.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, Optional

from bags.synthetic import Sample, synthetic_run
from msgs_py import topics as tp
from msgs_py.ros import message_class, qos_profile


class SyntheticPublisher:
    """Publish a fake run on a node, tick by tick.

    Parameters
    ----------
    node : rclpy Node
        Where the publishers are created.
    samples : iterable of Sample, optional
        The run (default: 2 s of :func:`synthetic_run`).
    """

    def __init__(self, node: Any, samples: Optional[Iterable[Sample]] = None) -> None:
        self.node = node
        self.pubs = {spec.name: node.create_publisher(message_class(spec), spec.name,
                                                      qos_profile(spec))
                     for spec in tp.TOPICS.values()}
        ticks: dict[float, list[Sample]] = {}
        for s in (synthetic_run() if samples is None else samples):
            ticks.setdefault(s.t, []).append(s)
        self.ticks = [ticks[t] for t in sorted(ticks)]
        self.published: list[Sample] = []

    def subscription_counts(self) -> dict[str, int]:
        """Matched subscriptions per topic."""
        return {n: p.get_subscription_count() for n, p in self.pubs.items()}

    def publish_tick(self, k: int) -> int:
        """Publish every message of tick ``k``; return how many."""
        for s in self.ticks[k]:
            self.pubs[s.spec.name].publish(s.msg)
            self.published.append(s)
        return len(self.ticks[k])
