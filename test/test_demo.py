"""The demo pipeline end to end on a tiny budget: real sim_node, tuner_node, player and
recorder processes over DDS, then the report."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_demo_runs_end_to_end(tmp_path: Path, ros_domain_id: int) -> None:
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_domain_id),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    result = subprocess.run(
        [sys.executable, "-m", "vehicle_roll_sim.demo", "--out", str(tmp_path),
         "--generations", "2", "--carsim-generations", "2"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    for step in ("[1/5]", "[2/5]", "[3/5]", "[4/5]", "[5/5]"):
        assert step in result.stdout
    assert "generation 2/2" in result.stdout  # the tuner's progress reaches the console
    numbers = json.loads((tmp_path / "report.json").read_text())
    assert "% of the benchmark's RMS roll angle" in result.stdout
    for figure in numbers["figures"]:
        assert (tmp_path / figure).stat().st_size > 5000
    for test in ("handling", "ride"):
        assert (tmp_path / f"replay_{test}" / "metadata.yaml").is_file()
