"""QoS users expect, with sim_node as a real process: a reliable roll_state subscriber
stopped with SIGSTOP for 5 s stalls neither the realtime simulation (its publish period,
from the DDS source timestamps) nor its callbacks, and gets the samples again after
SIGCONT; ``output_qos: sensor_data`` offers best effort; a refused publish is retried for
a bounded time only."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from ros_helpers import (
    REPO_ROOT,
    executable_command,
    ros_test_node,
    running_node,
    script_command,
)

from vehicle_roll_sim.nodes.codec import stamp_to_ns
from vehicle_roll_sim.nodes.publishing import publish_reliably
from vehicle_roll_sim_msgs.msg import RollState
from vehicle_roll_sim_msgs.srv import ResetSimulation

CONFIG = REPO_ROOT / "config" / "sim_node.yaml"
PEER = Path(__file__).with_name("_slow_subscriber.py")
STOP_S = 5.0
PERIOD_MS = 10.0  # publish_rate 100 Hz (the parameter file's)
P99_LIMIT_MS = 5.0
#: The bar on a machine that cannot keep 5 ms itself: its own sleep-loop p99 plus this, so
#: the 5 ms holds while that p99 is at most 3 ms.
FLOOR_ALLOWANCE_MS = 2.0


def _sim(*overrides: str) -> list[str]:
    return executable_command("sim_node", "--ros-args", "--params-file", str(CONFIG),
                              *[a for o in ("mode:=realtime", *overrides) for a in ("-p", o)])


def _peer_stamps(text: str) -> list[int]:
    return [int(s) for s in re.findall(r"^got (\d+)$", text, flags=re.MULTILINE)]


def test_a_stopped_reliable_subscriber_does_not_stall_realtime(ros_domain_id: int,
                                                               node_log_dir: Path) -> None:
    """A reliable subscriber stopped with SIGSTOP for 5 s at 100 Hz: the publish period (DDS
    source timestamps) keeps its p99 error within 5 ms when the machine's own sleep-loop p99
    (a bare sleep loop in another process, measured meanwhile) is at most 3 ms; on a machine
    more loaded than that the bar is that floor + 2 ms. No gap near the stop's length, the
    reset service answered meanwhile, the samples at the peer again after SIGCONT."""
    published: list[tuple[int, int, float]] = []  # (source ns, stamp ns, speed)
    lock = threading.Lock()

    def on_state(msg: RollState, info: Any) -> None:
        with lock:
            published.append((int(info["source_timestamp"]), stamp_to_ns(msg.header.stamp),
                              float(msg.longitudinal_speed)))

    with running_node(_sim("initial_speed:=15.0"), domain_id=ros_domain_id,
                      log_dir=node_log_dir, ready="sim_node ready") as sim, \
            ros_test_node(domain_id=ros_domain_id) as rt, \
            running_node(script_command(PEER), domain_id=ros_domain_id, log_dir=node_log_dir,
                         name="slow_subscriber", ready="slow_subscriber ready") as peer:
        rt.node.create_subscription(RollState, "roll_state", on_state, QoSProfile(depth=1000))
        rt.wait_for(lambda: len(_peer_stamps(peer.log_text())) >= 50 and len(published) >= 50,
                    20.0, "roll_state at the peer and here")
        reset = rt.node.create_client(ResetSimulation, "/sim_node/reset")
        request = ResetSimulation.Request()
        request.initial_speed = 15.0
        # one call first: the client and the server have matched both ways before the
        # stop (a stopped participant slows the discovery of new endpoints, not the node)
        assert rt.call(reset, request).success
        time.sleep(0.5)
        # the machine's own scheduling noise meanwhile (a bare sleep loop, another process)
        floor = subprocess.Popen(
            [sys.executable, "-c", "from vehicle_roll_sim.bench.nodes import "
             f"sleep_loop_jitter; print(sleep_loop_jitter({STOP_S + 1.0!r}))"],
            stdout=subprocess.PIPE, text=True)
        window_start = time.time_ns()
        time.sleep(0.5)
        os.kill(peer.pid, signal.SIGSTOP)
        try:
            stopped = time.monotonic()
            time.sleep(0.5)
            # the node's callbacks go on: a reset is answered while the peer is stopped
            request.initial_speed = 12.0
            asked = time.monotonic()
            assert rt.call(reset, request, timeout=10.0).success
            reset_s = time.monotonic() - asked
            time.sleep(max(0.0, STOP_S - (time.monotonic() - stopped)))
        finally:
            os.kill(peer.pid, signal.SIGCONT)
        with lock:
            resumed_stamp = published[-1][1]
            speed_before_cont = published[-1][2]
        time.sleep(0.5)
        window_end = time.time_ns()
        # the peer gets the samples again: stamps newer than the last one before SIGCONT
        rt.wait_for(lambda: max(_peer_stamps(peer.log_text())) > resumed_stamp, 15.0,
                    "roll_state at the peer after SIGCONT")
        floor_out, _ = floor.communicate(timeout=60.0)
        log = sim.log_text()
    with lock:
        window = [p for p in published if window_start <= p[0] <= window_end]
    source = np.array([p[0] for p in window], dtype=np.int64)
    steps_ms = np.diff(source) / 1e6
    p99 = float(np.percentile(np.abs(steps_ms - PERIOD_MS), 99))
    floor_p99 = float(floor_out.split()[-1])
    # 5 ms while the machine's own p99 is at most 3 ms, its floor + 2 ms above that
    limit = max(P99_LIMIT_MS, floor_p99 + FLOOR_ALLOWANCE_MS)
    span_s = (window_end - window_start) / 1e9
    print(f"{len(window)} samples in {span_s:.2f} s; publish period p99 error {p99:.2f} ms "
          f"(bare sleep loop {floor_p99:.2f} ms); max step {steps_ms.max():.1f} ms; "
          f"reset answered in {reset_s * 1e3:.0f} ms")
    assert len(window) >= 0.95 * span_s * 1e3 / PERIOD_MS, "samples missing at the publisher"
    # a stall on the stopped peer lasts as long as the stop (5 s) or a writer's blocking
    # time; a loaded machine alone gives gaps of some 100 ms (seen: 138 ms with the bare
    # sleep loop's p99 at 9.8 ms), so the bar is well below the stop and above that noise
    assert steps_ms.max() < 500.0, "the publisher stalled"
    assert p99 <= limit, f"p99 period error {p99:.2f} ms > {limit:.2f} ms"
    assert np.all(np.diff([p[1] for p in window]) > 0)
    assert reset_s < 2.0
    assert abs(speed_before_cont - 12.0) < 0.5  # the reset took effect meanwhile
    assert "Traceback" not in log


def test_sensor_data_output_qos(ros_domain_id: int, node_log_dir: Path) -> None:
    with running_node(_sim("output_qos:=sensor_data", "initial_speed:=10.0"),
                      domain_id=ros_domain_id, log_dir=node_log_dir,
                      ready="sim_node ready") as sim, \
            ros_test_node(domain_id=ros_domain_id) as rt:
        assert "output QoS sensor_data" in sim.log_text()
        for topic in ("/roll_state", "/wheel_states", "/imu", "/odom"):
            rt.wait_for(lambda t=topic: bool(rt.node.get_publishers_info_by_topic(t)), 15.0,
                        f"a publisher of {topic}")
            (info,) = rt.node.get_publishers_info_by_topic(topic)
            assert info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT, topic
        best_effort = rt.collect(RollState, "roll_state", qos_profile_sensor_data)
        reliable = rt.collect(RollState, "roll_state", QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))
        rt.wait_for_messages(best_effort, 20)
        assert len(reliable) == 0  # a reliable reader does not match a best-effort writer


class _Publisher:
    """Refuses the first ``refusals`` samples, as a full reliable writer does."""

    topic_name = "/roll_state"

    def __init__(self, refusals: int) -> None:
        self.refusals = refusals
        self.published = 0

    def publish(self, msg: object) -> None:
        if self.refusals > 0:
            self.refusals -= 1
            raise RuntimeError("cannot publish data")
        self.published += 1


class _Node:
    class context:  # noqa: N801 - stands in for rclpy's Context
        @staticmethod
        def ok() -> bool:
            return True

    def __init__(self) -> None:
        self.warnings: list[str] = []

    def get_logger(self) -> _Node:
        return self

    def warning(self, message: str, **_options: object) -> None:
        self.warnings.append(message)


def test_a_refused_publish_is_retried_for_a_bounded_time() -> None:
    node, publisher = _Node(), _Publisher(refusals=3)
    assert publish_reliably(node, publisher, object(), max_wait=1.0)  # type: ignore[arg-type]
    assert publisher.published == 1 and node.warnings == []
    publisher = _Publisher(refusals=10**9)
    started = time.monotonic()
    assert not publish_reliably(node, publisher, object(),  # type: ignore[arg-type]
                                max_wait=0.02)
    assert time.monotonic() - started < 0.5
    assert len(node.warnings) == 1 and "dropped" in node.warnings[0]
    # unbounded (the player): it waits as long as the subscriber takes
    publisher = _Publisher(refusals=20)
    assert publish_reliably(node, publisher, object())  # type: ignore[arg-type]
    assert publisher.published == 1
