"""A node process that does not exit after rclpy shut down, for the exit watchdog's test:
``python _hanging_node.py at_exit|in_run``. ``at_exit``: ``run`` returns, but a
non-daemon thread never ends, so the interpreter cannot exit; ``in_run``: ``run`` shuts
rclpy down and then never returns."""

from __future__ import annotations

import sys
import threading
import time

import rclpy
from rclpy.node import Node

from vehicle_roll_sim.nodes.spin import run_node

GRACE_S = 1.0


def _never_ends() -> None:
    while True:
        time.sleep(0.05)


def _at_exit(node: Node) -> int:
    threading.Thread(target=_never_ends, name="never_ends").start()
    rclpy.shutdown()
    return 0


def _in_run(node: Node) -> int:
    rclpy.shutdown()
    _never_ends()
    return 0


if __name__ == "__main__":
    run = {"at_exit": _at_exit, "in_run": _in_run}[sys.argv[1]]
    print("hanging_node ready", flush=True)
    run_node("hanging_node", lambda: rclpy.create_node("hanging_node"), args=[], run=run,
             exit_grace_s=GRACE_S)
