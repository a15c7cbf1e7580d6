"""A reliable ``roll_state`` subscriber in its own process, for test_sim_node_qos.py (which
stops it with SIGSTOP): ``python test/_slow_subscriber.py``. Prints ``slow_subscriber
ready`` once subscribed, then ``got <header stamp ns>`` for every message; exits 0 on
SIGINT."""

from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from vehicle_roll_sim_msgs.msg import RollState

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                 reliability=ReliabilityPolicy.RELIABLE)


def main() -> int:
    rclpy.init()
    node = rclpy.create_node("slow_subscriber")

    def on_state(msg: RollState) -> None:
        print(f"got {msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec}",
              flush=True)

    node.create_subscription(RollState, "roll_state", on_state, QOS)
    print("slow_subscriber ready", flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
