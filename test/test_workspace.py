"""A standard ROS workspace: what colcon's pytest step and rosdep read from the package
metadata, and a real ``colcon build`` + ``colcon test`` + ``colcon test-result`` of
vehicle_roll_sim in a scratch workspace outside the checkout."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: rosdep keys of rosdistro's rosdep/python.yaml that package.xml uses for the PyPI packages
#: (numba from apt, the other two pip keys); pymoo, mcap and dask have none.
ROSDEP_PYTHON_KEYS = ("python3-numba", "python3-rosbags-pip", "mcap-ros2-support")


def test_colcon_pytest_step_finds_the_test_extra() -> None:
    from colcon_core.task.python.test import has_test_dependency
    from colcon_python_setup_py.package_identification.python_setup_py import (
        get_setup_information,
    )

    data = get_setup_information(REPO / "setup.py")
    assert has_test_dependency(data, "pytest")  # colcon test runs pytest, not unittest
    assert not has_test_dependency(data, "pytest-cov")  # no coverage run unless asked
    # the optional Dask extra pins what make setup installs
    pin = [line.strip() for line in (REPO / "requirements-dask.txt").read_text().splitlines()
           if line.strip() and not line.startswith("#")]
    assert data["extras_require"]["dask"] == pin


def test_package_xml_declares_tests_and_rosdep_keys() -> None:
    root = ET.parse(REPO / "package.xml").getroot()
    assert root.findtext("export/build_type") == "ament_python"
    test_depends = {e.text for e in root.findall("test_depend")}
    assert {"python3-pytest", "python3-hypothesis"} <= test_depends
    exec_depends = [e.text for e in root.findall("exec_depend")]
    for key in ROSDEP_PYTHON_KEYS:
        assert exec_depends.count(key) == 1, key
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## With ROS 2 from apt"):]
    for key in ROSDEP_PYTHON_KEYS:
        assert key in section, f"README's apt section does not name {key}"
    assert re.search(r"no rosdep key", section), "README does not say which deps lack keys"


@pytest.mark.slow
def test_colcon_test_runs_the_pytest_suite_in_a_workspace(tmp_path: Path) -> None:
    """``colcon build`` then ``colcon test`` of vehicle_roll_sim as an overlay of this
    environment's install space (which holds vehicle_roll_sim_msgs), with build, install,
    log and results in a scratch workspace; one test file of the suite, selected with
    ``--pytest-args``, keeps it short."""
    colcon = shutil.which("colcon")
    if colcon is None or not os.environ.get("AMENT_PREFIX_PATH"):
        pytest.skip("needs colcon and the project environment (. ./env.sh)")
    ws = tmp_path / "ws"
    common = ["--build-base", str(ws / "build"), "--install-base", str(ws / "install")]
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env.pop("PYTEST_ADDOPTS", None)

    def run(*args: str) -> str:
        done = subprocess.run([colcon, "--log-base", str(ws / "log"), *args], env=env,
                              cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, f"colcon {args[0]}:\n{done.stdout}\n{done.stderr}"
        return done.stdout

    run("build", "--base-paths", str(REPO), "--packages-select", "vehicle_roll_sim",
        "--symlink-install", *common)
    out = run("test", "--base-paths", str(REPO), "--packages-select", "vehicle_roll_sim",
              *common, "--event-handlers", "console_direct+",
              "--pytest-args", "test/test_msg_fields.py")
    assert re.search(r"\d+ passed", out), out
    results = run("test-result", "--test-result-base", str(ws / "build"), "--all")
    assert str(ws / "build" / "vehicle_roll_sim" / "pytest.xml") in results, results
    summary = re.search(r"Summary: (\d+) tests, 0 errors, 0 failures", results)
    assert summary is not None and int(summary.group(1)) > 0, results
