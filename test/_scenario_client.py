"""Calls a sim_node's ``~/run_scenario`` from its own process, for test_sim_node_limits.py
(so that building, sending and receiving a large request does not share a process with
the test's roll_state subscriber): ``python test/_scenario_client.py SERVICE SAMPLES
END_TIME``. A small warm-up call first (the node's worker process starts with it), then
the request of SAMPLES samples over END_TIME s; prints one JSON line: ``started`` and
``finished`` (time.monotonic() around the large call), ``success``, ``message``,
``samples`` (outputs returned) and ``wall_time``."""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import rclpy

from vehicle_roll_sim.nodes.conversions import float_array
from vehicle_roll_sim_msgs.srv import RunScenario


def scenario_request(samples: int, end_time: float) -> RunScenario.Request:
    t = np.linspace(0.0, end_time, samples)
    request = RunScenario.Request()
    request.time = float_array(t)
    request.steering_wheel_angle = float_array(0.05 * np.sin(0.5 * t))
    request.target_speed = float_array(np.full(samples, 20.0))
    request.output_time = float_array(t)
    return request


def _call(node: rclpy.node.Node, client: rclpy.client.Client, request: RunScenario.Request,
          timeout: float) -> RunScenario.Response:
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    if not future.done():
        raise SystemExit(f"no response within {timeout} s")
    return future.result()


def main() -> int:
    service, samples, end_time = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    rclpy.init()
    node = rclpy.create_node("scenario_client")
    try:
        client = node.create_client(RunScenario, service)
        if not client.wait_for_service(timeout_sec=30.0):
            raise SystemExit(f"{service}: not available")
        if not _call(node, client, scenario_request(100, 1.0), 60.0).success:
            raise SystemExit("the warm-up call failed")
        request = scenario_request(samples, end_time)
        started = time.monotonic()
        response = _call(node, client, request, 120.0)
        finished = time.monotonic()
        print(json.dumps({"started": started, "finished": finished,
                          "success": response.success, "message": response.message,
                          "samples": len(response.roll_angle),
                          "finite": bool(np.all(np.isfinite(np.asarray(response.roll_angle)))),
                          "wall_time": response.wall_time}), flush=True)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
