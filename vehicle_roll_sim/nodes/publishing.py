"""Publishing that a slow subscriber cannot break.

A reliable writer whose history is full of samples a subscriber has not acknowledged
refuses the next one (rmw_fastrtps: "cannot publish data" after its blocking time),
and rclpy raises its RCLError (a RuntimeError). :func:`publish_reliably` waits and tries
again instead. Without ``max_wait`` (the benchmark player) a subscriber that falls behind
slows the publisher down rather than losing samples or ending the node; with ``max_wait``
(sim_node's outputs, whose pace is the simulation's) the retry is bounded: after that
long the sample is given up for that topic (a throttled warning), so a stalled subscriber
never stalls the publisher.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher

RETRY_S = 0.001  # a refused sample: try again after this long
WARN_S = 2.0  # ... and say so every this long while a subscriber holds it up


def publish_reliably(node: Node, publisher: Publisher, msg: Any,
                     stopping: Callable[[], bool] = lambda: False, *,
                     max_wait: float | None = None) -> bool:
    """Publish ``msg``, retrying while the writer refuses it. False (not published) when
    ``stopping()`` turns true or the node's context shuts down meanwhile, or when the
    writer still refuses it after ``max_wait`` s (None: no limit)."""
    waiting_since: float | None = None
    warned = 0.0
    while True:
        try:
            publisher.publish(msg)
            return True
        except RuntimeError as err:  # rclpy's RCLError; its class is not public API
            if stopping() or not node.context.ok():
                return False
            now = time.monotonic()
            if waiting_since is None:
                waiting_since = now
            if max_wait is not None and now - waiting_since >= max_wait:
                node.get_logger().warning(
                    f"{publisher.topic_name}: a reliable subscriber is not taking samples "
                    f"({err}); a sample was dropped after {max_wait * 1e3:.1f} ms of retries",
                    throttle_duration_sec=WARN_S)
                return False
            if now - waiting_since - warned > WARN_S:
                warned = now - waiting_since
                node.get_logger().warning(
                    f"{publisher.topic_name}: a subscriber has not taken samples for "
                    f"{warned:.1f} s ({err}); still trying")
            time.sleep(RETRY_S)
