"""The newest message of each of a few topics, waited for without an rclpy executor.

rclpy's executor rebuilds its wait set — every subscription, timer and QoS event handler of the
node — on each ``spin_once``: ≈ 0.45 ms per message here, more than the control step itself. An
:class:`Inbox` waits on its own subscriptions only (rclpy's ``WaitSet``, as its executor does) and
takes their messages directly: a JointState → efforts round trip between two processes measured
243 µs median instead of 397 µs (benchmarks/ros_loop.py has the loop's figures).
"""

from __future__ import annotations

from typing import Optional

__all__ = ["Inbox"]


class Inbox:
    """Subscriptions of ``node`` ({name: (message type, topic, QoS)}) whose newest messages
    :meth:`poll` takes into ``latest`` ({name: message or None}), with the system times (ns) it
    was published (``published``) and received by the middleware (``received``): latencies that do
    not depend on when it was taken."""

    def __init__(self, node, topics: dict):
        from rclpy.event_handler import SubscriptionEventCallbacks
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

        self.node = node
        self.subs = {name: node.create_subscription(kind, topic, lambda _m: None, qos,
                                                    event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False))
                     for name, (kind, topic, qos) in topics.items()}
        self.latest: dict = {name: None for name in topics}
        self.received: dict = {name: 0 for name in topics}
        self.published: dict = {name: 0 for name in topics}
        self._wait_set = _rclpy.WaitSet(len(self.subs), 0, 0, 0, 0, 0, node.context.handle)

    def _take(self, name: str) -> bool:
        sub = self.subs[name]
        got = sub.handle.take_message(sub.msg_type, sub.raw)
        if got is None:
            return False
        self.latest[name] = got[0]
        self.received[name] = got[1]["received_timestamp"]
        self.published[name] = got[1]["source_timestamp"]
        return True

    def poll(self, timeout: Optional[float]) -> set:
        """The names with a new message, waiting up to ``timeout`` s (0: none, None: forever)
        for the first one."""
        got = {name for name in self.subs if self._take(name)}
        if got or timeout == 0:
            return got
        ws = self._wait_set
        ws.clear_entities()
        for sub in self.subs.values():
            ws.add_subscription(sub.handle)
        ws.wait(-1 if timeout is None else int(timeout * 1e9))
        return {name for name in self.subs if self._take(name)}
