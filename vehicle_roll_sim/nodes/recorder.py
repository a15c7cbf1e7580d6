"""Recording topics to a rosbag2 directory with MCAP storage (``ros2 bag record`` is not
available from the PyPI wheels): ``vrs record`` and the ``recorder_node`` executable.

Each topic is subscribed with ``raw=True`` (the CDR bytes as they came over DDS, reliable,
keep last 1000) and written unchanged with rosbags' rosbag2 writer; the connection's
message definition comes from :func:`vehicle_roll_sim.msg_types.make_typestore` (our types plus
rosbags' built-in ROS 2 types such as ``sensor_msgs/msg/Imu``). The log time of a message
is its reception time on the node's clock. The result reads back with rosbags, the mcap
library and ``ros2 bag play``.

Stopping: SIGINT or SIGTERM stops taking new work, then takes what has already arrived
(until nothing more comes for 0.3 s, at most 3 s), closes the bag (metadata.yaml and the
MCAP summary) and exits with code 0. Topics are given by name relative to the node's
namespace (``roll_state``) or absolute (``/clock``); a topic whose type is not one of
:data:`KNOWN_TYPES` is looked up in the ROS graph (waiting at most ``type_timeout`` s).

Parameters of ``recorder_node``: ``out`` (string, the bag directory to create),
``topics`` (string array; default :data:`DEFAULT_TOPICS`), ``type_timeout`` (s).
"""

from __future__ import annotations

import importlib
import signal
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from vehicle_roll_sim.errors import BagError
from vehicle_roll_sim.msg_types import make_typestore
from vehicle_roll_sim.nodes import parameters as prm
from vehicle_roll_sim.nodes.recorder_topics import DEFAULT_TOPICS, KNOWN_TYPES
from vehicle_roll_sim.nodes.spin import ros_session, run_node
from vehicle_roll_sim.rosbag_io import BAG_VERSION

NODE_NAME = "recorder_node"
RECORD_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                        reliability=ReliabilityPolicy.RELIABLE)
DRAIN_QUIET_S = 0.3
DRAIN_MAX_S = 3.0

def message_class(type_name: str) -> Any:
    """``pkg/msg/Name`` -> the Python message class."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


class RecorderNode(Node):
    """Subscribes the topics raw and writes every message to an MCAP rosbag2 directory."""

    def __init__(self, *, out: str | None = None, topics: Sequence[str] | None = None,
                 **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.declare_parameter("out", out or "", prm.string_descriptor(
            "rosbag2 directory to write (must not exist)", read_only=True))
        self.declare_parameter("topics", list(topics or DEFAULT_TOPICS),
                               prm.string_array_descriptor("topics to record",
                                                           read_only=True))
        self.declare_parameter("type_timeout", 5.0, prm.double_descriptor(
            "wait at most this long for the type of a topic not known in advance [s]",
            0.0, 600.0, read_only=True))
        path = Path(str(self.get_parameter("out").value))
        if not str(self.get_parameter("out").value):
            raise BagError("no output bag given (parameter 'out' / vrs record --out)")
        if path.exists():
            raise BagError(f"{path}: exists already; choose a new directory")
        names = [str(t) for t in self.get_parameter("topics").value] or list(DEFAULT_TOPICS)
        store = make_typestore()
        types = self._resolve_types(names, float(self.get_parameter("type_timeout").value))
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.path = path
        self.counts: dict[str, int] = {}
        self._lock = threading.Lock()
        self._writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._closed = False
        self.last_message = time.monotonic()
        self._connections: dict[str, Any] = {}
        self._topic_of: dict[str, str] = {}
        for name in names:
            type_name = types[name]
            if type_name not in store.types:
                self._writer.close()
                raise BagError(f"topic {name}: type {type_name} is not known to rosbags' "
                               "type store; cannot write its definition")
            sub = self.create_subscription(message_class(type_name), name,
                                           self._make_callback(name), RECORD_QOS, raw=True)
            connection = self._writer.add_connection(sub.topic_name, type_name,
                                                     typestore=store)
            self._connections[name] = connection
            self.counts[sub.topic_name] = 0
            self._topic_of[name] = sub.topic_name
        self.get_logger().info(f"recording {len(names)} topics to {path}: "
                               + ", ".join(self._topic_of[n] for n in names))

    def _resolve_types(self, names: list[str], timeout: float) -> dict[str, str]:
        types: dict[str, str] = {}
        unknown = []
        for name in names:
            known = [k for k in KNOWN_TYPES if name == k or name.endswith("/" + k.lstrip("/"))]
            if known:  # e.g. roll_state, car1/roll_state, /car1/benchmark/roll_state
                types[name] = KNOWN_TYPES[max(known, key=len)]
            else:
                unknown.append(name)
        deadline = time.monotonic() + timeout
        while unknown:
            graph = dict(self.get_topic_names_and_types())
            for name in list(unknown):
                resolved = self.resolve_topic_name(name)
                if resolved in graph and graph[resolved]:
                    types[name] = graph[resolved][0]
                    unknown.remove(name)
            if unknown and time.monotonic() > deadline:
                raise BagError(f"cannot find the type of topic(s) {', '.join(unknown)} "
                               f"within {timeout:g} s (no publisher seen)")
            if unknown:
                time.sleep(0.1)
        return types

    def _make_callback(self, name: str) -> Any:
        def callback(data: bytes) -> None:
            stamp = self.get_clock().now().nanoseconds
            with self._lock:
                if self._closed:
                    return
                self._writer.write(self._connections[name], stamp, data)
                self.counts[self._topic_of[name]] += 1
                self.last_message = time.monotonic()
        return callback

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def close(self) -> None:
        with self._lock:
            if not self._closed:
                self._closed = True
                self._writer.close()
                self.get_logger().info(f"closed {self.path}: {self.total} messages")


class StopFlag:
    """SIGINT/SIGTERM handlers that only set a flag (the recorder then drains and
    closes the bag before rclpy shuts down)."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self._previous: dict[int, Any] = {}

    def install(self) -> None:
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous[signum] = signal.signal(signum, self._handle)

    def __enter__(self) -> StopFlag:
        self.install()
        return self

    def __exit__(self, *exc: object) -> None:
        self.restore()

    def _handle(self, signum: int, frame: object) -> None:
        self.event.set()

    def restore(self) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)


def _record(node: RecorderNode, stop: threading.Event, duration: float | None = None
            ) -> dict[str, int]:
    """Take messages until ``stop`` is set (or ``duration`` s), then what has arrived
    already, and close the bag; messages per topic."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        deadline = None if duration is None else time.monotonic() + duration
        while not stop.is_set():
            if deadline is not None and time.monotonic() >= deadline:
                break
            executor.spin_once(timeout_sec=0.1)
        # take what has arrived already, then close
        started = time.monotonic()
        node.last_message = started
        while (time.monotonic() - node.last_message < DRAIN_QUIET_S
               and time.monotonic() - started < DRAIN_MAX_S):
            executor.spin_once(timeout_sec=0.02)
    finally:
        node.close()
        executor.shutdown(timeout_sec=1.0)
    return dict(node.counts)


def record(out: str, topics: Sequence[str] | None = None, *, args: list[str] | None = None,
           duration: float | None = None, namespace: str | None = None) -> dict[str, int]:
    """Record until SIGINT/SIGTERM (or ``duration`` s); returns messages per topic."""
    if out and Path(out).exists():  # refused before joining the ROS graph
        raise BagError(f"{out}: exists already; choose a new directory")
    with StopFlag() as stop, ros_session(args, signal_handler_options=SignalHandlerOptions.NO):
        kwargs: dict[str, Any] = {"out": out, "topics": topics}
        if namespace:
            kwargs["namespace"] = namespace
        node = RecorderNode(**kwargs)
        try:
            return _record(node, stop.event, duration)
        finally:
            node.destroy_node()


def main(args: list[str] | None = None) -> None:
    """``recorder_node``: parameters ``out`` and ``topics`` (``--ros-args -p out:=DIR``)."""
    with StopFlag() as stop:

        def run(node: RecorderNode) -> int:
            _record(node, stop.event)
            return 0

        run_node(NODE_NAME, RecorderNode, args=args, run=run,
                 signal_handler_options=SignalHandlerOptions.NO)


if __name__ == "__main__":
    main()
