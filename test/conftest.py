"""Shared test configuration: DDS stays on this machine, each ROS test gets its own domain.

Fixtures:
  ros_domain_id         a ROS_DOMAIN_ID (1..101) leased for one test; also set in os.environ
  ros_domain_id_module  the same, shared by the tests of one module (one node process group)
  node_log_dir          a per-test directory for node process logs
See ros_helpers.py for starting node processes and for an in-test rclpy node.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from fnmatch import fnmatch
from pathlib import Path

import pytest
from hypothesis import settings
from ros_helpers import LOCALHOST, acquire_domain_id

# Never let a test talk DDS beyond this machine, however pytest was started.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = LOCALHOST
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

# The tests that start node processes or use rclpy, marked `ros` here by file name: `make
# test` runs them on Jazzy as well (pytest -m ros in .venv-jazzy), the whole suite on Kilted.
ROS_TEST_FILES = (
    "test_sim_node*.py", "test_interfaces_dds.py", "test_player_replay.py", "test_recorder*.py",
    "test_arb_controller.py", "test_tuner_node.py", "test_lockstep.py", "test_pacer.py",
    "test_node_main.py",
)
ROS_TESTS = ("test_bench.py::test_node_benchmark*",)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        name = item.path.name
        if any(fnmatch(name, pattern) for pattern in ROS_TEST_FILES) or any(
                fnmatch(f"{name}::{item.name}", pattern) for pattern in ROS_TESTS):
            item.add_marker(pytest.mark.ros)


# numba compiles on first call: no per-example deadline.
settings.register_profile("vrs", deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "vrs"))


@pytest.fixture(scope="session", autouse=True)
def _ros_log_dir(tmp_path_factory: pytest.TempPathFactory) -> None:
    """rcl's log files of in-test nodes go to pytest's temporary directory, not ~/.ros."""
    if "ROS_LOG_DIR" not in os.environ:
        os.environ["ROS_LOG_DIR"] = str(tmp_path_factory.mktemp("ros-log"))


@pytest.fixture
def ros_domain_id(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    with acquire_domain_id() as lease:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(lease.domain_id))
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", LOCALHOST)
        yield lease.domain_id


@pytest.fixture(scope="module")
def ros_domain_id_module() -> Iterator[int]:
    with acquire_domain_id() as lease:
        yield lease.domain_id


@pytest.fixture
def node_log_dir(tmp_path: Path) -> Path:
    path = tmp_path / "node-logs"
    path.mkdir()
    return path
