"""Time that ROS tools trust, with sim_node as a real process: /clock never goes backwards
across ~/reset (or restarts with a warning under restart_clock), and a realtime node with
use_sim_time and no /clock says so in its log and on /diagnostics."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile
from ros_helpers import REPO_ROOT, RosTestNode, executable_command, ros_test_node, running_node
from rosgraph_msgs.msg import Clock

from vehicle_roll_sim.nodes.codec import ns_to_stamp, stamp_to_ns
from vehicle_roll_sim_msgs.msg import RollState
from vehicle_roll_sim_msgs.srv import ResetSimulation

CONFIG = REPO_ROOT / "config" / "sim_node.yaml"
QOS = QoSProfile(depth=1000)
PERIOD = 10_000_000  # 100 Hz


def _sim(*overrides: str) -> list[str]:
    return executable_command("sim_node", "--ros-args", "--params-file", str(CONFIG),
                              *[a for o in ("mode:=realtime", *overrides) for a in ("-p", o)])


def _reset(rt: RosTestNode, speed: float) -> None:
    client = rt.node.create_client(ResetSimulation, "/sim_node/reset")
    request = ResetSimulation.Request()
    request.initial_speed = speed
    assert rt.call(client, request).success


def _clock_over_resets(rt: RosTestNode, resets: int) -> tuple[list[int], list[int]]:
    """(/clock ns, roll_state stamps) received while the node is reset ``resets`` times,
    30 periods or more apart."""
    clock = rt.collect(Clock, "/clock", QOS)
    states = rt.collect(RollState, "roll_state", QOS)
    rt.wait_for_messages(clock, 30, timeout=20.0)
    rt.wait_for_messages(states, 30)
    for k in range(resets):
        count = len(clock)
        _reset(rt, 10.0 + k)
        rt.wait_for_messages(clock, count + 30)
    return ([stamp_to_ns(m.clock) for m in clock.messages],
            [stamp_to_ns(m.header.stamp) for m in states.messages])


def test_clock_never_goes_backwards_across_resets(ros_domain_id: int,
                                                  node_log_dir: Path) -> None:
    with running_node(_sim("publish_clock:=true", "initial_speed:=10.0"),
                      domain_id=ros_domain_id, log_dir=node_log_dir,
                      ready="sim_node ready") as proc, \
            ros_test_node(domain_id=ros_domain_id) as rt:
        clocks, stamps = _clock_over_resets(rt, 3)
        log = proc.log_text()
    steps = np.diff(clocks)
    assert np.all(steps >= 0), f"/clock went backwards: {steps[steps < 0]}"
    # whole periods: the simulation time continues from where each run ended
    assert np.all(steps % PERIOD == 0) and np.median(steps) == PERIOD
    assert np.all(np.diff(stamps) > 0), "roll_state stamps went backwards"
    assert set(stamps) <= set(range(0, clocks[-1] + 1, PERIOD))
    assert "restart_clock" not in log


def test_restart_clock_goes_back_with_a_warning(ros_domain_id: int,
                                                node_log_dir: Path) -> None:
    with running_node(_sim("publish_clock:=true", "restart_clock:=true"),
                      domain_id=ros_domain_id, log_dir=node_log_dir,
                      ready="sim_node ready") as proc, \
            ros_test_node(domain_id=ros_domain_id) as rt:
        clocks, _stamps = _clock_over_resets(rt, 1)
        log = proc.log_text()
    steps = np.diff(clocks)
    assert np.sum(steps < 0) == 1  # back to 0 at the reset, as asked
    assert clocks[int(np.argmax(steps < 0)) + 1] <= 2 * PERIOD
    assert "restart_clock: /clock restarts at 0 with every ~/reset" in log
    assert "~/reset: /clock restarts at 0 (restart_clock)" in log


def test_use_sim_time_without_clock_says_so(ros_domain_id: int, node_log_dir: Path) -> None:
    with running_node(_sim("use_sim_time:=true"), domain_id=ros_domain_id,
                      log_dir=node_log_dir, ready="sim_node ready") as proc, \
            ros_test_node(domain_id=ros_domain_id) as rt:
        diagnostics = rt.collect(DiagnosticArray, "/diagnostics", QOS)
        rt.wait_for(lambda: "no /clock has arrived" in proc.log_text(), 15.0,
                    "the log line about the missing /clock")
        rt.wait_for(lambda: any(_value(d, "waiting_for_clock") == "true"
                                for d in diagnostics.messages), 10.0,
                    "waiting_for_clock on /diagnostics")
        waiting = next(d for d in diagnostics.messages
                       if _value(d, "waiting_for_clock") == "true")
        assert "waiting for /clock" in waiting.status[0].message
        # once /clock comes, it simulates and says so
        states = rt.collect(RollState, "roll_state", QOS)
        clock_pub = rt.node.create_publisher(Clock, "/clock", QoSProfile(depth=10))
        sim_ns = 100 * 1_000_000_000
        deadline = time.monotonic() + 20.0
        while (len(states) < 10 or "/clock advances" not in proc.log_text()) \
                and time.monotonic() < deadline:
            sim_ns += PERIOD
            clock_pub.publish(Clock(clock=ns_to_stamp(sim_ns)))
            time.sleep(0.01)
        assert len(states) >= 10 and "/clock advances: simulating" in proc.log_text()


def _value(array: DiagnosticArray, key: str) -> str | None:
    values = {kv.key: kv.value for kv in array.status[0].values}
    return values.get(key)
