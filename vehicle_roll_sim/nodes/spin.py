"""The ``main()`` of every node executable (:func:`run_node`) and the rclpy session under it.

Only the rclpy API that Jazzy and Kilted share: plain ``rclpy.init(args=...)`` and
``rclpy.try_shutdown()`` in a ``finally`` (not Kilted's context-manager form of
``rclpy.init``).
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.logging import get_logger
from rclpy.node import Node

from vehicle_roll_sim.errors import NodeGraphError, VrsError, VrsInputError

NodeT = TypeVar("NodeT", bound=Node)
EXIT_BAD_INPUT, EXIT_FAILED = 2, 1
#: how long a starting node looks for another node of its fully qualified name, s
#: (discovery on one machine: mostly 0.1 s, up to 3 s when a first announcement is missed)
DUPLICATE_WAIT_S = 3.0


def prefer_synchronous_publishing() -> None:
    """Ask rmw_fastrtps for synchronous publication unless the user chose a mode
    (``RMW_FASTRTPS_PUBLICATION_MODE``): the sample goes out in the publishing thread
    instead of being handed to a writer thread, which halves the round trip of a
    lockstep replay. Read when the DDS participant is created, so call it before
    ``rclpy.init``; other RMWs ignore the variable."""
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")


@contextlib.contextmanager
def ros_session(args: list[str] | None = None, **init_options: Any) -> Iterator[None]:
    """``rclpy.init(args=args, **init_options)`` for the ``with`` block, shut down after."""
    rclpy.init(args=args, **init_options)
    try:
        yield
    finally:
        rclpy.try_shutdown()


def spin(node: Node, executor: Executor | None = None) -> int:
    """Spin ``node`` (on ``executor``, default rclpy's) until Ctrl-C or a shutdown; 0."""
    with contextlib.suppress(ExternalShutdownException):
        rclpy.spin(node, executor=executor)
    return 0


def duplicate_name_problem(node: Node) -> str:
    """Why ``node`` must not run ('' when it may): another node with its fully qualified
    name is on the graph (the two would interleave their topics and either would answer
    the services)."""
    me = (node.get_name(), node.get_namespace())
    if node.get_node_names_and_namespaces().count(me) > 1:
        return (f"a node named {node.get_fully_qualified_name()} is already running; "
                "start this one with another name or namespace (-r __ns:=/other)")
    return ""


def refuse_duplicate_name(node: Node, wait_s: float = DUPLICATE_WAIT_S) -> None:
    """NodeGraphError (exit code 2 from :func:`run_node`) when
    :func:`duplicate_name_problem` finds one within ``wait_s`` s (see
    :data:`DUPLICATE_WAIT_S`); called before the node creates its topics and services."""
    deadline = time.monotonic() + wait_s
    while True:
        problem = duplicate_name_problem(node)
        if problem:
            raise NodeGraphError(problem)
        if time.monotonic() >= deadline:
            return
        time.sleep(0.05)


def spin_executor(executor: Executor) -> None:
    """``executor.spin()`` until shutdown (for a spinning thread)."""
    with contextlib.suppress(ExternalShutdownException):
        executor.spin()


def _hint(err: BaseException) -> str:
    """What to write instead, for an integer given to a double parameter."""
    if isinstance(err, InvalidParameterTypeException) and "'INTEGER'" in str(err) \
            and "'DOUBLE'" in str(err):
        return (" (write it with a decimal point, e.g. 1.0; in a launch file, "
                "ParameterValue(LaunchConfiguration(...), value_type=float))")
    return ""


def run_node(name: str, make_node: Callable[[], NodeT], *, args: list[str] | None = None,
             run: Callable[[NodeT], int] = spin, synchronous_publishing: bool = False,
             **init_options: Any) -> None:
    """Start rclpy, make the node, ``run`` it (default: spin until stopped), destroy it,
    shut rclpy down and exit with ``run``'s code. Ctrl-C and an external shutdown end it
    quietly (code 0); a bad parameter, file or bag (``ParameterException``,
    :class:`~vehicle_roll_sim.errors.VrsInputError`) logs one error line and exits 2, any
    other :class:`~vehicle_roll_sim.errors.VrsError` exits 1 the same way."""
    if synchronous_publishing:
        prefer_synchronous_publishing()
    code = 0
    try:
        rclpy.init(args=args, **init_options)
        try:
            node = make_node()
            try:
                code = run(node)
            finally:
                node.destroy_node()
        except (VrsInputError, ParameterException) as err:  # logged while rclpy is up
            get_logger(name).error(str(err) + _hint(err))
            code = EXIT_BAD_INPUT
        except VrsError as err:
            get_logger(name).error(str(err))
            code = EXIT_FAILED
        finally:
            rclpy.try_shutdown()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    if code:
        raise SystemExit(code)
